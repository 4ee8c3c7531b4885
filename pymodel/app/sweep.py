"""`python -m pymodel sweep`: the design-space sweep of the paper's Figure 11 on Dask.

Grid: epoch duration x CNN variant x scenario x seed; every point is one closed-loop chase. Points
run on a `distributed.LocalCluster` (one single-threaded worker per core) unless `--scheduler` or
the DASK_SCHEDULER_ADDRESS environment variable names an existing scheduler. Each finished point
is written to <out>/points/<key>.json at once, so an interrupted sweep resumes where it stopped
(finished points are not recomputed). Outputs: sweep.csv, sweep.md (the table the README shows),
and three plots: SNN accuracy vs epoch duration, CNN accuracy vs latency, fused accuracy per CNN
variant.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import itertools
import json
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from pymodel.app.pursuit import DEFAULT_PURSUIT, PURSUITS

REPO = Path(__file__).resolve().parents[2]
COLUMNS = ("scenario", "seed", "preset", "pursuit", "epoch_us", "cnn_variant", "cnn_latency_ms", "snn_hit_rate", "cnn_hit_rate",
           "fused_hit_rate", "fused_chase_hit_rate", "vibe_hit_rate", "median_err_px", "outputs_per_s",
           "prey_in_view_fraction")


def add_parser(sub) -> None:
    p = sub.add_parser("sweep", help="design-space sweep (epoch x CNN x scenario x seed) on Dask")
    p.add_argument("--out", default=str(REPO / "build" / "sweep"))
    p.add_argument("--epoch-us", default="500,1000,2000,5000", help="comma-separated epoch durations")
    p.add_argument("--variants", default="all", help="comma-separated CNN variants, or 'all'")
    p.add_argument("--scenarios", default="default,near-fast,evasive",
                   help="comma-separated scenario names, or 'all' (the shipped ones)")
    p.add_argument("--seeds", default="0", help="comma-separated seeds")
    p.add_argument("--duration", type=float, default=4.0, help="seconds per chase")
    p.add_argument("--preset", default="chase", help="closed-loop SnnConfig preset (pymodel/app/presets.py)")
    p.add_argument("--pursuit", default=DEFAULT_PURSUIT, choices=list(PURSUITS),
                   help="pursuit of every point (pursuit.PURSUITS, as `sim --pursuit`; default %(default)s)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--scheduler", default=os.environ.get("DASK_SCHEDULER_ADDRESS"),
                   help="address of an existing Dask scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="LocalCluster workers")
    p.set_defaults(func=main)


def point_key(p: dict[str, Any]) -> str:
    key = f"{p['scenario']}_s{p['seed']}_e{p['epoch_us']}_{p['cnn_variant']}_d{p['duration']}_{p['width']}x{p['height']}"
    key += f"_{p['preset']}" if p.get("preset", "authors") != "authors" else ""
    return key + f"_{p['pursuit']}" if p.get("pursuit", "authors") != "authors" else key


def point_inputs(p: dict[str, Any]) -> str:
    """What a point's result depends on beyond its key: the CNN weights, the preset's values, the
    fusion hold the closed loop derives from the CNN latency (`closed_loop.fusion_hold_for`), the
    version of the evaluation (`report.EVALUATION_VERSION`), the scenario's loaded fields (a changed
    file or simulator default, such as the camera mount) with `pymodel.sim.SIMULATOR_VERSION`, and
    the pursuit's settings (with the target track's gains and rules version and the pass turn's
    constants).

    A finished point whose recorded inputs differ (retrained weights, a changed preset, another
    scoring) is stale and runs again, so a resumed sweep never mixes results of two models.
    """
    from pymodel.app import pass_turn, report, target_track
    from pymodel.app import pursuit as pursuit_module
    from pymodel.app.closed_loop import fusion_hold_for
    from pymodel.app.presets import preset_overrides
    from pymodel.cnn.detector import weights_digest, weights_path
    from pymodel.cnn.latency import fpga_latency_ms
    from pymodel.config import SnnConfig

    weights = weights_digest(weights_path(p["cnn_variant"]))  # the tensors: re-shipping keeps points
    preset = preset_overrides(p.get("preset", "authors"))
    cfg = SnnConfig(epoch_us=p["epoch_us"], **dict(preset))
    hold = fusion_hold_for(cfg, int(round(fpga_latency_ms(p["cnn_variant"]) * 1000)))
    inputs = f"weights:{weights} preset:{json.dumps(preset)} hold:{hold} evaluation:{report.EVALUATION_VERSION}"
    inputs += f" scenario:{scenario_digest(p['scenario'])}"
    pursuit = p.get("pursuit", "authors")  # the authors' pursuit (no overrides) adds no "pursuit:" part
    if pursuit != "authors":
        inputs += f" pursuit:{json.dumps(PURSUITS[pursuit], sort_keys=True)}"
    # the controller's own constants (gains, limits), which every pursuit uses
    inputs += f" pursuit_gains:{json.dumps(asdict(pursuit_module.PursuitGains()), sort_keys=True)}"
    if PURSUITS[pursuit].get("target_track"):
        inputs += f" track:{json.dumps(asdict(target_track.TrackGains()), sort_keys=True)}"
        inputs += f" track_rules:{target_track.RULES_VERSION}"
        inputs += f" pass:{json.dumps(asdict(pass_turn.PassGains()), sort_keys=True)}"
    return inputs


def scenario_digest(name: str) -> str:
    """A short hash of every field of the loaded scenario (its file path left out) and of the
    simulator's version."""
    from pymodel.sim import SIMULATOR_VERSION
    from pymodel.sim.scenario import load_scenario

    fields = {k: v for k, v in asdict(load_scenario(name)).items() if k != "source"}
    fields["simulator_version"] = SIMULATOR_VERSION
    return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]


def finished_row(p: dict[str, Any], out: Path, inputs: str) -> dict[str, Any] | None:
    """The stored result of point p if it exists and was made from the same inputs, else None."""
    f = out / "points" / f"{point_key(p)}.json"
    try:
        row = json.loads(f.read_text())
    except (OSError, json.JSONDecodeError):  # missing, or cut short by a crash: run it again
        return None
    return row if row.get("inputs") == inputs else None


def run_point(p: dict[str, Any], out_dir: str) -> dict[str, Any]:
    """One closed-loop chase; runs on a Dask worker and writes its own result file."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from pymodel.app.closed_loop import ChaseSettings, run_chase
    from pymodel.app.presets import preset_overrides
    from pymodel.app.report import evaluate, write_json_atomic
    from pymodel.cnn import load_detector
    from pymodel.sim import load_scenario

    t0 = time.perf_counter()
    detector = load_detector(p["cnn_variant"])
    settings = ChaseSettings(width=p["width"], height=p["height"], epoch_us=p["epoch_us"],
                             cnn_variant=p["cnn_variant"], duration_s=p["duration"], progress=False,
                             snn_overrides=preset_overrides(p.get("preset", "authors")),
                             **PURSUITS[p.get("pursuit", "authors")])
    log = run_chase(load_scenario(p["scenario"]), p["seed"], settings, detector)
    metrics, _ = evaluate(log, detector)
    row = {**p, **metrics, "cnn_latency_ms": log.stats["cnn_latency_us"] / 1000, "wall_s": time.perf_counter() - t0,
           "track": log.stats["track"] if settings.target_track else None,  # acquisitions, switches, losses, ...
           "inputs": point_inputs(p)}
    write_json_atomic(Path(out_dir) / "points" / f"{point_key(p)}.json", row)
    return row


def grid(args: argparse.Namespace) -> list[dict[str, Any]]:
    from pymodel.cnn.models import VARIANTS
    from pymodel.sim.scenario import shipped_scenarios

    variants = sorted(VARIANTS) if args.variants == "all" else args.variants.split(",")
    scenarios = shipped_scenarios() if args.scenarios == "all" else args.scenarios.split(",")
    return [
        {"scenario": sc, "seed": int(seed), "epoch_us": int(ep), "cnn_variant": v, "duration": args.duration,
         "width": args.width, "height": args.height, "preset": args.preset, "pursuit": args.pursuit}
        for sc, seed, ep, v in itertools.product(scenarios, args.seeds.split(","),
                                                args.epoch_us.split(","), variants)
    ]


def main(args: argparse.Namespace) -> int:
    out = Path(args.out)
    (out / "points").mkdir(parents=True, exist_ok=True)
    points = grid(args)
    inputs = {point_key(p): point_inputs(p) for p in points}
    todo = [p for p in points if finished_row(p, out, inputs[point_key(p)]) is None]
    stale = sum((out / "points" / f"{point_key(p)}.json").exists() for p in todo)
    print(f"sweep: {len(points)} points, {len(points) - len(todo)} already done, {len(todo)} to run"
          + (f" ({stale} stale or unreadable: made with other CNN weights, preset values, pursuit or track"
             " settings, scenario fields or simulator version, or cut short)" if stale else ""))
    if todo:
        from dask.distributed import Client, LocalCluster, as_completed
        from tqdm import tqdm

        cluster = None
        if args.scheduler:
            client = Client(args.scheduler)
        else:
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        failed = 0
        try:
            futures = [client.submit(run_point, p, str(out), key=point_key(p), pure=False) for p in todo]
            for fut in tqdm(as_completed(futures), total=len(futures), desc="sweep", unit="point"):
                if fut.status == "error":
                    failed += 1
                    print(f"point {fut.key} failed: {fut.exception()}", file=sys.stderr)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        if failed:
            print(f"{failed} points failed; rerun to retry them", file=sys.stderr)
    found = (finished_row(p, out, inputs[point_key(p)]) for p in sorted(points, key=point_key))
    rows = [r for r in found if r is not None]
    write_tables(out, rows, sweep_command(sys.argv[2:]))
    plot_sweep(out, rows)
    print((out / "sweep.md").read_text())
    return 0 if len(rows) == len(points) else 1


def sweep_command(argv: list[str]) -> str:
    """How this sweep was started, for the table's header (``make sweep`` when run without options)."""
    return " ".join(["python -m pymodel sweep", *argv]) if argv else "make sweep"


def write_tables(out: Path, rows: list[dict[str, Any]], command: str) -> None:
    """``sweep.csv`` and ``sweep.md`` (headed by ``command``) of ``rows``, sorted by grid axes."""
    rows = sorted(rows, key=lambda r: (r["scenario"], r["seed"], r["epoch_us"], r["cnn_variant"]))
    with open(out / "sweep.csv.tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(out / "sweep.csv.tmp", out / "sweep.csv")
    from pymodel.app.reports import markdown_table

    cells = [[r.get(c) for c in COLUMNS] for r in rows]
    (out / "sweep.md.tmp").write_text(f"Command: `{command}`\n\n{markdown_table(cells, list(COLUMNS))}\n")
    os.replace(out / "sweep.md.tmp", out / "sweep.md")


def plot_sweep(out: Path, rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from pymodel.app.report import _savefig

    if not rows:
        return
    epochs = sorted({r["epoch_us"] for r in rows})
    variants = sorted({r["cnn_variant"] for r in rows})
    # A: SNN accuracy vs epoch duration (averaged over scenarios, seeds and variants)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    snn = [np.nanmean([r["snn_hit_rate"] for r in rows if r["epoch_us"] == e]) for e in epochs]
    ax.plot([e / 1000 for e in epochs], snn, "o-", color="tab:orange")
    ax.set_xscale("log")
    ax.set_xlabel("epoch duration (ms)")
    ax.set_ylabel("SNN hit rate")
    ax.set_title("(A) SNN accuracy vs epoch duration")
    _savefig(fig, out / "snn_vs_epoch.png")
    plt.close(fig)
    # B: CNN accuracy vs latency
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for v in variants:
        rs = [r for r in rows if r["cnn_variant"] == v]
        ax.scatter([np.mean([r["cnn_latency_ms"] for r in rs])], [np.nanmean([r["cnn_hit_rate"] for r in rs])],
                   s=60, label=v)
    ax.set_xlabel("CNN latency, FPGA estimate (ms)")
    ax.set_ylabel("CNN-only hit rate")
    ax.legend(fontsize=7)
    ax.set_title("(B) CNN accuracy vs latency")
    _savefig(fig, out / "cnn_vs_latency.png")
    plt.close(fig)
    # C: fused accuracy per CNN variant
    fig, ax = plt.subplots(figsize=(5, 3.5))
    fused = [np.nanmean([r["fused_hit_rate"] for r in rows if r["cnn_variant"] == v]) for v in variants]
    ax.bar(variants, fused, color="tab:green")
    ax.set_ylabel("fused hit rate")
    ax.set_ylim(0, 1)
    ax.set_title("(C) fused accuracy per CNN variant")
    plt.setp(ax.get_xticklabels(), rotation=20, ha="right")
    _savefig(fig, out / "fused_per_variant.png")
    plt.close(fig)
