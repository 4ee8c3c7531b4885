"""``make train-cnn``: generate the simulator sets, train every variant, evaluate, write the model card.

Three sets are generated with the simulator at fixed seeds (``DATASETS``): ``train``, a held-out
``heldout`` set for the reported metrics, and a small ``check`` set that the test suite regenerates
to verify that the shipped weights still reproduce their AP50. Everything is a pure function of
these seeds and ``TrainConfig``, so a rerun on the same machine gives bit-identical weights
(``weights_match`` reports it).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import shutil
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from pymodel.atomic import atomic_output, write_text
from pymodel.cnn import kernels as cpu_kernels
from pymodel.cnn import latency
from pymodel.cnn.data import ensure_generated, load_frames, read_coco, scale_boxes
from pymodel.cnn.detector import WEIGHTS_DIR, load_detector, save_weights, weights_path
from pymodel.cnn.models import VARIANTS
from pymodel.cnn.train import Resume, TrainConfig, TrainingPaused, evaluate, train_model


@dataclass(frozen=True)
class SetSpec:
    n_frames: int
    seed: int


DATASETS: dict[str, SetSpec] = {
    "train": SetSpec(1600, 101),
    "heldout": SetSpec(300, 202),
    "check": SetSpec(32, 303),
}
FRAME_W, FRAME_H = 640, 480

# Per-variant training length: the small network gets more epochs for the same wall time. All use
# whole-box object crops, scale jitter (30 % of crops downscaled by up to 2x, and boxes too large
# for the crop always) and the GIoU term; the two larger ones also hard negatives: see train.py.
# googlenet_yolo keeps drones cut by the crop edge (keep_cut_boxes); resnet_retina does not: its
# 100-epoch run with it was not better (docs/decisions/cnn.md, cut drones kept), so its shipped
# recipe stands.
# googlenet_yolo, the fusion's detector, centres 80 % of its background crops on mined false alarms
# (HN8): fewer strong false alarms for the closed loop's track, chosen by closed-loop A/B runs.
_RECIPE = {"whole_box": True, "scale_p": 0.3, "scale_min": 0.5, "giou_weight": 1.0}
TRAIN_CONFIGS: dict[str, TrainConfig] = {
    "squeezenet_yolo": TrainConfig(epochs=60, kernels="portable", **_RECIPE),
    "googlenet_yolo": TrainConfig(epochs=60, hard_negative_p=0.8, keep_cut_boxes=True, **_RECIPE),
    "resnet_retina": TrainConfig(epochs=80, hard_negative_p=0.5, **_RECIPE),
}
CHECK_AP50_TOLERANCE = 0.03  # the test's tolerance on the check-set AP50 (rendering may differ slightly)


def machine_info() -> str:
    """The CPU, its generation and the kernels torch runs on it (bit-identical retraining with the
    machine's own kernels needs all three to match: a brand name such as "AMD EPYC" covers several
    generations, and the kernels change the bits from the first step: docs/cnn.md, reproducibility;
    the portable kernels of kernels.py need only the same torch build)."""
    cpu = platform.processor() or platform.machine()
    fields: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    cpu = fields.get("model name", cpu)
    if "cpu family" in fields and "model" in fields:
        cpu += f" (family {fields['cpu family']} model {fields['model']})"
    return (f"{cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, torch {torch.__version__}"
            f" ({cpu_kernels.describe()})")


def generate_sets(data_dir: Path, sets: dict[str, SetSpec] | None = None, progress: bool = True) -> dict[str, Path]:
    return {name: ensure_generated(data_dir / name, s.n_frames, s.seed, FRAME_W, FRAME_H, progress=progress)
            for name, s in (sets if sets is not None else DATASETS).items()}


def load_set(path: Path, input_hw: tuple[int, int], progress: bool = True) -> tuple[np.ndarray, list[np.ndarray],
                                                                                  dict[str, int]]:
    """Frames at ``input_hw`` and their boxes in input pixels, plus the dropped-annotation counts."""
    ds = read_coco(path)
    frames = load_frames(ds, input_hw, progress)
    boxes = scale_boxes(ds.boxes, input_hw[1] / ds.width, input_hw[0] / ds.height)
    return frames, boxes, ds.dropped


def set_fingerprint(frames: np.ndarray, boxes: list[np.ndarray]) -> str:
    """SHA-256 of what a network reads from a set: its decoded frames at the input size and the boxes.

    Recorded per set in each training record, so a retraining that differs can be told apart from
    one fed other data (a renderer or image decoder of another version or CPU).
    """
    h = hashlib.sha256()
    h.update(repr(frames.shape).encode())
    h.update(np.ascontiguousarray(frames, np.uint8).tobytes())
    for b in boxes:
        h.update(len(b).to_bytes(4, "little"))
        h.update(np.ascontiguousarray(b, "<f8").tobytes())
    return h.hexdigest()


def data_verdict(rec: dict[str, Any], shipped: dict[str, Any] | None) -> str:
    """Whether a run's sets are the ones the shipped weights were trained and measured on."""
    ours, theirs = rec.get("data_sha256", {}), (shipped or {}).get("data_sha256")
    if not theirs:
        return "not recorded for the shipped weights"
    differ = [k for k in ours if theirs.get(k) != ours[k]]
    return "identical" if not differ else "differ (" + ", ".join(differ) + ")"


def state_path(out_dir: Path, variant: str) -> Path:
    """Where a training of ``variant`` into ``out_dir`` keeps its state between epochs."""
    return out_dir / f"{variant}.train-state.pt"


def resume_key(variant: str, cfg: TrainConfig, train_sha256: str) -> str:
    """What a training state must have been trained on to be continued: the same variant, config and
    training set, and on the native kernels the same machine (they choose other sums elsewhere)."""
    kernels = machine_info() if cfg.kernels == "native" else f"torch {torch.__version__} ({cpu_kernels.describe()})"
    return json.dumps({"variant": variant, "config": asdict(cfg), "train": train_sha256, "kernels": kernels},
                      sort_keys=True)


def train_variant(variant: str, paths: dict[str, Path], out_dir: Path, cfg: TrainConfig,
                  progress: bool = True, resume: bool = False, deadline: float | None = None) -> dict[str, Any]:
    """Train, evaluate and save one variant; returns its metrics record.

    The training keeps its state in ``state_path`` at every epoch end. With ``resume`` a state left
    there by an interrupted or paused run of the same settings is continued (to the same weights);
    without it the training starts over. At the first epoch end after ``deadline`` (``time.time()``)
    it pauses: ``TrainingPaused``.
    """
    hw = VARIANTS[variant].input_hw
    tr_x, tr_b, tr_drop = load_set(paths["train"], hw, progress)
    sha = {"train": set_fingerprint(tr_x, tr_b)}
    state = state_path(out_dir, variant)
    if not resume:
        state.unlink(missing_ok=True)
    stop = None if deadline is None else (lambda _epochs_done: time.time() >= deadline)
    model, hist = train_model(variant, tr_x, tr_b, cfg, progress, Resume(state, resume_key(variant, cfg, sha["train"])),
                              stop)
    del tr_x
    rec: dict[str, Any] = {"variant": variant, "family": VARIANTS[variant].family, "input_hw": list(hw)}
    for name in ("heldout", "check"):
        x, b, drop = load_set(paths[name], hw, progress)
        sha[name] = set_fingerprint(x, b)
        rec[name] = evaluate(model, x, b)
        rec[name]["dropped_annotations"] = drop
    rec["train"] = {"n_frames": len(tr_b), "dropped_annotations": tr_drop,
                    "seconds": round(hist["train_seconds"], 1), "epoch_loss": hist["epoch_loss"],
                    "steps": hist["steps"], "config": hist["config"]}
    rec["params"] = latency.n_params(variant)
    rec["macs"] = latency.macs(variant)
    rec["fpga_ms_est"] = latency.fpga_latency_ms(variant)
    rec["fpga_epochs_est"] = latency.fpga_latency_epochs(variant)
    rec["datasets"] = {k: asdict(v) for k, v in DATASETS.items()}
    rec["data_sha256"] = sha
    rec["machine"] = machine_info()
    save_weights(out_dir / f"{variant}.pt", variant, model, rec)
    state.unlink(missing_ok=True)  # the weights are kept: nothing left to resume
    return rec


def trained_alike(meta: dict[str, Any], variant: str, cfg: TrainConfig) -> bool:
    """Whether a checkpoint's metadata records the same recipe, data and input size as ``cfg`` now."""
    stored = meta.get("train", {}).get("config")
    # a field added to TrainConfig since the checkpoint was trained had its default then
    stored = {**asdict(TrainConfig()), **stored} if isinstance(stored, dict) else stored
    return (stored == asdict(cfg)
            and meta.get("datasets") == {k: asdict(v) for k, v in DATASETS.items()}
            and meta.get("input_hw") == list(VARIANTS[variant].input_hw))


def _train_job(args: tuple[str, dict[str, Path], Path, TrainConfig, bool, bool, float | None]) -> dict[str, Any]:
    variant, paths, out_dir, cfg, progress, reuse, deadline = args
    cpu_kernels.use(cfg.kernels)  # before this process's first torch operation (the checkpoint load below)
    ckpt = out_dir / f"{variant}.pt"
    if reuse and ckpt.is_file():
        meta = torch.load(ckpt, map_location="cpu", weights_only=True).get("meta", {})
        if trained_alike(meta, variant, cfg):
            return meta  # keep the trained checkpoint
    try:
        return train_variant(variant, paths, out_dir, cfg, progress, resume=reuse, deadline=deadline)
    except TrainingPaused as paused:  # returned, not raised: a pool would drop the other jobs' records
        return {"paused": paused}


def _cost(variant: str, cfg: TrainConfig) -> float:
    """Relative training cost, to schedule the longest run first."""
    return latency.macs(variant) / (VARIANTS[variant].input_hw[0] * VARIANTS[variant].input_hw[1]) * cfg.epochs


def finish_record(variant: str, out_dir: Path, rec: dict[str, Any]) -> dict[str, Any]:
    """Measure the CPU latency of the saved checkpoint (after training, so runs do not disturb it)."""
    det = load_detector(variant, out_dir / f"{variant}.pt")
    rec = {**rec, "cpu_ms": latency.measure_cpu_ms(det, repeats=30),
           "load_avg_1min": round(os.getloadavg()[0], 2)}
    rec["weights_bytes"] = (out_dir / f"{variant}.pt").stat().st_size
    save_weights(out_dir / f"{variant}.pt", variant, det.model, rec)
    return rec


def weights_match(a: Path, b: Path) -> bool:
    """True when two checkpoints hold bit-identical tensors (metadata such as timings may differ)."""
    sa = torch.load(a, map_location="cpu", weights_only=True)["state_dict"]
    sb = torch.load(b, map_location="cpu", weights_only=True)["state_dict"]
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)


def _fmt(v: float, nd: int = 3) -> str:
    return "n/a" if v is None or (isinstance(v, float) and np.isnan(v)) else f"{v:.{nd}f}"


def model_card(records: list[dict[str, Any]]) -> str:
    """The model card, written from the metric records (no hand-typed figures)."""
    r0 = records[0]
    lines = [
        "# Model card: drone detectors of the frame pipeline (pymodel.cnn)",
        "",
        "Generated by `python -m pymodel cnn train-all --ship` (`make train-cnn` writes the same files to",
        "`build/cnn/`); do not edit by hand. Design and evaluation protocol: `docs/cnn.md`.",
        "",
        "## Task and data",
        "- One class (drone): boxes of the prey drone in 640 x 480 RGB frames of the predator's camera.",
        "- All data are simulated (`pymodel.sim.dataset.export_dataset`, MuJoCo, varied distances,",
        "  environments, lighting and prey attitudes); there is no real imagery in training or evaluation.",
        "  Sets (frames, seed): " + ", ".join(f"{k} ({v['n_frames']}, {v['seed']})"
                                               for k, v in r0["datasets"].items()) + ".",
        "  `heldout` is disjoint from training by seed; `check` is regenerated by `tests/cnn` to verify",
        "  that these weights reproduce their AP50 (tolerance "
        f"{CHECK_AP50_TOLERANCE}).",
        "- Not evaluated on real drones: expect a domain gap on real cameras.",
        "",
        "## Metrics",
        "AP50: all-point interpolated average precision at IoU 0.5. Hit rate: frames with the prey whose",
        "top-1 box (score > 0.15) has its centre inside the ground-truth box. Miss: no box above 0.15.",
        "False alarm: frames without the prey that still give a box above 0.15. CPU: median of",
        "`Detector.detect` on a 640 x 480 frame, 1 thread. FPGA: estimate from MACs (900 DSP48E1,",
        "83.3 MHz, efficiency 0.5; `pymodel/cnn/latency.py`), not a measurement.",
        "",
        "| variant | input | params | MMAC | AP50 held-out | hit | miss | false alarm | AP50 check | "
        "CPU ms | FPGA ms est | epochs of 3.78 ms |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        h = r["heldout"]
        lines.append(
            f"| {r['variant']} | {r['input_hw'][1]}x{r['input_hw'][0]} | {r['params'] / 1e6:.2f} M | "
            f"{r['macs'] / 1e6:.0f} | {_fmt(h['ap50'])} | {_fmt(h['hit_rate'])} | {_fmt(h['miss_rate'])} | "
            f"{_fmt(h['false_alarm_rate'])} | {_fmt(r['check']['ap50'])} | {_fmt(r['cpu_ms'], 1)} | "
            f"{_fmt(r['fpga_ms_est'], 2)} | {r['fpga_epochs_est']} |")
    best = max(records, key=lambda r: r["heldout"]["ap50"])
    fast = min(records, key=lambda r: r["cpu_ms"])
    ok = {True: "met", False: "NOT met"}
    lines += ["", "## Goals of issue 7",
              f"- Most accurate variant AP50 >= 0.9 on the held-out set: {best['variant']} reaches "
              f"{best['heldout']['ap50']:.3f}: {ok[best['heldout']['ap50'] >= 0.9]}.",
              f"- Fastest variant under 10 ms per 640 x 480 frame on one CPU thread: {fast['variant']} "
              f"{fast['cpu_ms']:.1f} ms in the measurement above: {ok[fast['cpu_ms'] < 10.0]} "
              "(see the load average below; `make bench` re-measures)."]
    lines += ["", "## Training", ""]
    for r in records:
        t = r["train"]
        c = t["config"]
        lines.append(
            f"- `{r['variant']}` ({r['family']}): {t['n_frames']} frames, {c['epochs']} epochs, batch "
            f"{c['batch_size']}, AdamW lr {c['lr']} (warm-up + cosine), weight decay {c['weight_decay']}, "
            f"seed {c['seed']}, {c['threads']} threads, {c.get('kernels', 'native')} kernels; {_recipe(c)}; {t['seconds'] / 60:.1f} min; final epoch loss "
            f"{t['epoch_loss'][-1]:.3f}; weights {r['weights_bytes'] / 1e6:.2f} MB." + _fingerprints(r))
    loads = ", ".join(f"{r['variant']} {r.get('load_avg_1min', float('nan')):.1f}" for r in records)
    machines = {r["machine"] for r in records}
    machine = (f"Machine: {r0['machine']}" if len(machines) == 1 else  # variants retrained on another machine kind
               "Machines: " + "; ".join(f"{r['variant']} on {r['machine']}" for r in records))
    lines += ["", f"{machine}. The machine was shared with other jobs: 1-minute load average",
              f"when the CPU latency was measured: {loads} (on 2 cores a load above 2 inflates the CPU figures;",
              "`make bench` measures them again).", "",
              "## Limits",
              "- Single-shot grid detectors in all three families; no two-stage Faster R-CNN was trained.",
              "- Trained from scratch on simulated frames only; no pretraining.",
              *_retraining_limits(records),
              ""]
    return "\n".join(lines)


def _retraining_limits(records: list[dict[str, Any]]) -> list[str]:
    """What bit-identical retraining needs, per kind of kernels the records were trained on."""
    def trained_on(kind: str) -> list[dict[str, Any]]:
        return [r for r in records if r["train"]["config"].get("kernels", "native") == kind]

    lines = []
    if portable := trained_on("portable"):
        lines += [f"- {', '.join(r['variant'] for r in portable)}: trained on the portable kernels "
                  "(`pymodel/cnn/kernels.py`), so `make train-cnn`",
                  f"  is meant to repeat {'it' if len(portable) == 1 else 'them'} bit for bit on any x86-64 CPU "
                  "with the torch build of its machine line;",
                  "  verified on one machine with its ISA capped, and on each machine that runs",
                  "  `tests/cnn/test_kernels.py` (a short training against a recorded hash)."]
    if native := trained_on("native"):
        lines += [f"- {', '.join(r['variant'] for r in native)}: trained on the machine's own kernels; "
                  "bit-identical retraining needs the same",
                  "  thread count and kernels: CPU generation, torch CPU capability and oneDNN ISA (the machine line",
                  "  names them since 2026-12-25; older lines name only the CPU's brand). On another CPU",
                  "  `make train-cnn` trains another draw of the recipe; docs/cnn.md (reproducibility) has the spread",
                  "  of AP50 over seeds and machines."]
    return lines


def _fingerprints(r: dict[str, Any]) -> str:
    """The data fingerprints of a record, shortened to 16 hex digits (older records have none)."""
    sha = r.get("data_sha256")
    if not sha:
        return " Data fingerprints: not recorded (trained before 2026-12-25)."
    return " Data sha256 (`set_fingerprint`): " + ", ".join(f"{k} {v[:16]}" for k, v in sha.items()) + "."


def _recipe(c: dict[str, Any]) -> str:
    """The crop and augmentation settings of a training config, in words (older records lack some)."""
    crop = c.get("crop_hw")
    parts = [f"crops {crop[1]}x{crop[0]} of the input" if crop else "whole frames",
             f"{c.get('object_crop_p', 0.7):.0%} around a drone" + (" (whole box)" if c.get("whole_box") else "")]
    if c.get("scale_min", 1.0) < 1.0:
        parts.append(f"scale jitter {c['scale_min']}-1 on {c.get('scale_p', 0.0):.0%} of crops")
    parts.append(f"flip p {c.get('flip_p', 0.5)}, contrast +-{c.get('contrast', 0.25)}, "
                 f"brightness +-{c.get('brightness', 20.0)}")
    if c.get("giou_weight", 0.0) > 0:
        parts.append(f"GIoU loss weight {c['giou_weight']}")
    if c.get("keep_cut_boxes"):
        parts.append("drones cut by the crop edge kept as clipped boxes")
    if c.get("reg_radius", 0) > 0:
        parts.append(f"box regressed at the {2 * c['reg_radius'] + 1} x {2 * c['reg_radius'] + 1} cells around its centre")
    if c.get("hard_negative_p", 0.0) > 0:
        parts.append(f"hard negatives: {c['hard_negative_p']:.0%} of background crops on mined false alarms "
                     f"(top {c['mine_per_frame']} per frame, score >= {c['mine_min_score']}, "
                     f"mined every {c['mine_every']} epochs)")
    return ", ".join(parts)


class NotTheRecipe(ValueError):
    """Weights asked to be shipped that the recipe (``TRAIN_CONFIGS``) would not train."""


def train_all(out_dir: str | os.PathLike, variants: list[str] | None = None, ship: bool = False,
              progress: bool = True, epochs_scale: float = 1.0, jobs: int = 1,
              reuse: bool = False, seed: int | None = None, kernels: str | None = None,
              time_limit_min: float | None = None) -> list[dict[str, Any]]:
    """Generate the sets, train and evaluate ``variants`` (default all) into ``out_dir``.

    ``jobs`` > 1 trains that many variants at once in separate single-threaded processes (each run
    stays deterministic: it depends on its own seed and data only). With ``ship`` the weights,
    ``metrics.json`` and ``MODEL_CARD.md`` are also copied into ``pymodel/cnn/weights/``; in any
    case each new checkpoint is compared with the shipped one. ``reuse`` keeps a checkpoint in
    ``out_dir`` that was trained with the same settings and sets instead of training again.
    ``seed`` replaces the recipe's seed (initial weights, crop and augmentation draws), to measure
    the spread of a recipe over seeds, and ``kernels`` its CPU kernels (kernels.py); such weights
    are not the recipe's and cannot be shipped. A run on the portable kernels, and each run when
    ``jobs`` > 1, trains in a new process of its own (the kernels are chosen once per process).
    ``reuse`` also continues trainings that were interrupted or paused. ``time_limit_min`` pauses
    every training still running that many minutes after the start at its next epoch end, and then
    raises ``TrainingPaused`` (the first paused variant): the same command with ``reuse`` continues.
    """
    names = variants or list(VARIANTS)
    cfgs = {}
    for v in names:
        cfg = TRAIN_CONFIGS[v]
        if epochs_scale != 1.0:
            cfg = replace(cfg, epochs=max(1, round(cfg.epochs * epochs_scale)))
        cfg = replace(cfg, seed=cfg.seed if seed is None else seed, kernels=kernels or cfg.kernels)
        if ship and cfg != TRAIN_CONFIGS[v]:
            raise NotTheRecipe(f"--ship ships the recipe's weights: {v} would train with other settings "
                               "(--seed, --epochs-scale or --kernels)")
        cfgs[v] = cfg
    import multiprocessing as mp

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = generate_sets(out / "data", progress=progress)
    deadline = None if time_limit_min is None else time.time() + 60.0 * time_limit_min
    job_args = [(v, paths, out, cfgs[v], progress, reuse, deadline) for v in names]
    if jobs > 1 or any(c.kernels != "native" for c in cfgs.values()):
        # longest job first (input pixels x epochs), so the short ones fill the other process
        order = sorted(range(len(job_args)), key=lambda k: -_cost(job_args[k][0], job_args[k][3]))
        with mp.get_context("spawn").Pool(min(jobs, len(job_args)), maxtasksperchild=1) as pool:
            done = pool.map(_train_job, [job_args[k] for k in order], chunksize=1)
            pool.close()  # and join: the exit's terminate() alone can leave a semaphore to the resource tracker
            pool.join()
        trained = [done[order.index(k)] for k in range(len(job_args))]
    else:
        trained = [_train_job(a) for a in job_args]
    paused = [r["paused"] for r in trained if "paused" in r]
    for p in paused:
        print(p, flush=True)
    if paused:
        raise paused[0]
    records = []
    shipped_recs = shipped_metrics()
    for v, rec in zip(names, trained, strict=True):
        rec = finish_record(v, out, rec)
        shipped = weights_path(v)
        rec["matches_shipped"] = bool(shipped.is_file() and weights_match(out / f"{v}.pt", shipped))
        records.append(rec)
        print(f"{v}: AP50 {rec['heldout']['ap50']:.3f} hit {rec['heldout']['hit_rate']:.3f} "
              f"check AP50 {rec['check']['ap50']:.3f} cpu {rec['cpu_ms']:.1f} ms fpga~{rec['fpga_ms_est']:.2f} ms "
              f"train {rec['train']['seconds'] / 60:.1f} min; identical to shipped weights: {rec['matches_shipped']}; "
              f"data against the shipped record: {data_verdict(rec, shipped_recs.get(v))}", flush=True)
    write_text(out / "metrics.json", json.dumps(records, indent=1))
    write_text(out / "MODEL_CARD.md", model_card(records))
    if ship:
        WEIGHTS_DIR.mkdir(exist_ok=True)
        for r in records:
            with atomic_output(WEIGHTS_DIR / f"{r['variant']}.pt") as tmp:
                shutil.copyfile(out / f"{r['variant']}.pt", tmp)
        merged = {r["variant"]: r for r in records}
        old = WEIGHTS_DIR / "metrics.json"
        if old.is_file():  # keep the records of variants not retrained this time
            prev = {r["variant"]: r for r in json.loads(old.read_text())}
            merged = {**prev, **merged}
        # matches_shipped compares with the weights this run replaced: not a property of the shipped ones
        recs = [{k: x for k, x in merged[v].items() if k != "matches_shipped"}
                for v in VARIANTS if v in merged]
        write_text(WEIGHTS_DIR / "metrics.json", json.dumps(recs, indent=1))
        write_text(WEIGHTS_DIR / "MODEL_CARD.md", model_card(recs))
    return records


def shipped_metrics() -> dict[str, dict[str, Any]]:
    """The metric records of the shipped weights (``pymodel/cnn/weights/metrics.json``)."""
    p = WEIGHTS_DIR / "metrics.json"
    return {r["variant"]: r for r in json.loads(p.read_text())} if p.is_file() else {}
