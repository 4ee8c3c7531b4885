"""`python -m pymodel diagnose`: why the fused output misses, measured on short chases.

`record` runs a closed-loop chase (no RTL replay, no video) and keeps what the analysis needs in one
npz: the record stream the SNN saw, the depth maps, the ground truth per simulation step (centre and
segmentation box) and the CNN-only baseline track. `analyze` replays that stream through the golden
model with any SnnConfig (open loop: the CNN results and the predator's motion are those of the
recorded run) and measures, per epoch:

- the SNN position error and how often the SNN has a position at all;
- where its positions come from: on the prey (within `PREY_MARGIN_PX` of its box), at the image
  border (the bin touches the border), or background texture;
- which fusion phase (pymodel.config.Phase) produced each fused hit and miss;
- the calibration of the ego-motion inhibition: the line-neuron counts of the background (pixels
  away from the prey) against the epoch's thresholds theta_V / theta_H, and the same on the prey.

`sweep` replays a grid of SnnConfig overrides on several recordings (cheap: no rendering), the way
the closed-loop preset of pymodel/app/presets.py was chosen on DEV seeds.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from pymodel.app.pursuit import DEFAULT_PURSUIT, PURSUITS
from pymodel.config import FLOW_FRAC_BITS, Phase, RecordKind, SnnConfig

REPO = Path(__file__).resolve().parents[2]
PREY_MARGIN_PX = 10  # an SNN position this close to the prey's box counts as "on the prey"
ORACLE_HALF_PX = 100  # half side of the window centred on the true prey that `calibration` searches
PHASE_NAMES = {
    Phase.NONE: "none",
    Phase.CNN: "cnn",
    Phase.SNN_CONFIRMED: "snn_confirmed",
    Phase.SNN_GATED: "snn_gated",
    Phase.HOLD: "hold",
}


# ---- recording --------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Recording:
    """What `analyze` needs of one closed-loop chase (see the module docstring)."""

    scenario: str
    seed: int
    snn_cfg: SnnConfig
    records: np.ndarray
    depth_maps: np.ndarray  # (n, H, W) uint8 nearness codes
    step_t_us: np.ndarray  # (n_steps,)
    truth_xy: np.ndarray  # (n_steps, 2) projected prey centre
    truth_in_view: np.ndarray  # (n_steps,) bool
    truth_box: np.ndarray  # (n_steps, 4) x0, y0, x1, y1 (exclusive), NaN when not visible
    epoch_t_end: np.ndarray  # epochs of the recorded run
    cnn_track: np.ndarray  # (n_epochs, 3) CNN-only baseline: valid, x, y
    stats: dict[str, Any]

    def epoch_truth(self, t_end: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centre, in-view flag and box of the prey at each epoch end (nearest step at or after)."""
        t = t_end.astype(np.float64)
        x = np.interp(t, self.step_t_us, self.truth_xy[:, 0])
        y = np.interp(t, self.step_t_us, self.truth_xy[:, 1])
        idx = np.clip(np.searchsorted(self.step_t_us, t, side="left"), 0, len(self.step_t_us) - 1)
        return np.stack([x, y], axis=1), self.truth_in_view[idx], self.truth_box[idx]


def record(
    scenario_name: str,
    seed: int,
    duration_s: float,
    out: Path,
    snn_overrides: dict[str, Any] | None = None,
    progress: bool = False,
    pursuit: str = DEFAULT_PURSUIT,
) -> Recording:
    """Run one closed-loop chase (segmentation boxes every step) with `pursuit` (a key of
    pymodel.app.pursuit.PURSUITS) and save it to `out` (npz)."""
    from pymodel.app import baselines
    from pymodel.app.closed_loop import ChaseSettings, run_chase
    from pymodel.cnn import load_detector
    from pymodel.sim import load_scenario

    settings = ChaseSettings(
        duration_s=duration_s,
        truth_boxes=True,
        progress=progress,
        video_every=10**9,
        snn_overrides=tuple(sorted((snn_overrides or {}).items())),
        **PURSUITS[pursuit],
    )
    detector = load_detector(settings.cnn_variant)
    log = run_chase(load_scenario(scenario_name), seed, settings, detector)
    t_end = log.result.epochs["t_end"].astype(np.int64)
    cnn = baselines.cnn_only(
        log.frames,
        detector,
        log.stats["cnn_latency_us"],
        t_end,
        log.detections,
        baselines.CNN_ONLY_SCORE_THRESHOLD,
    )
    boxes = np.array([b if b is not None else (np.nan,) * 4 for b in log.truth_box], np.float64).reshape(
        -1, 4
    )
    stats = {k: v for k, v in log.stats.items() if isinstance(v, int | float)}
    rec = Recording(
        scenario_name,
        seed,
        log.snn_cfg,
        log.records,
        log.depth_maps,
        log.step_t_us,
        log.truth_xy,
        log.truth_in_view,
        boxes,
        t_end,
        np.stack([cnn.valid, cnn.x, cnn.y], axis=1),
        stats,
    )
    save(rec, out)
    return rec


def save(rec: Recording, path: Path) -> None:
    from pymodel.atomic import atomic_output

    meta = {"scenario": rec.scenario, "seed": rec.seed, "snn_cfg": rec.snn_cfg.to_dict(), "stats": rec.stats}
    arrays = {
        f.name: getattr(rec, f.name)
        for f in dataclasses.fields(rec)
        if isinstance(getattr(rec, f.name), np.ndarray)
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, meta=np.array(json.dumps(meta)), **arrays)


def load(path: Path) -> Recording:
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        arrays = {k: z[k] for k in z.files if k != "meta"}
    return Recording(
        meta["scenario"],
        meta["seed"],
        SnnConfig.from_dict(meta["snn_cfg"], str(path)),
        stats=meta["stats"],
        **arrays,
    )


# ---- analysis ---------------------------------------------------------------------------------
def replay(rec: Recording, cfg: SnnConfig) -> np.ndarray:
    """The recorded stream through the golden model with `cfg` (open loop): EPOCH_DTYPE epochs."""
    from pymodel.snn.event_model import EventModel

    return EventModel(cfg).feed(rec.records, rec.depth_maps).epochs


def _rate(mask: np.ndarray) -> float:
    return float(np.mean(mask)) if mask.size else float("nan")


def _near_box(x: np.ndarray, y: np.ndarray, box: np.ndarray, margin: float) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return (
            (x >= box[:, 0] - margin)
            & (x < box[:, 2] + margin)
            & (y >= box[:, 1] - margin)
            & (y < box[:, 3] + margin)
        )


def position_sources(
    cfg: SnnConfig, valid: np.ndarray, x: np.ndarray, y: np.ndarray, box: np.ndarray, hit: np.ndarray
) -> dict[str, float]:
    """Fractions of the valid positions that are hits, on the prey's box, in a border bin, or elsewhere."""
    n = int(valid.sum())
    if n == 0:
        return {"n": 0}
    on_prey = valid & _near_box(x, y, box, PREY_MARGIN_PX)
    border = (
        valid
        & ~on_prey
        & ((x < cfg.pool) | (x >= cfg.width - cfg.pool) | (y < cfg.pool) | (y >= cfg.height - cfg.pool))
    )
    return {
        "n": n,
        "hit": float((valid & hit).sum() / n),
        "on_prey": float(on_prey.sum() / n),
        "border": float(border.sum() / n),
        "background": float((valid & ~on_prey & ~border).sum() / n),
    }


def oracle_window_hit(cfg: SnnConfig, s2: np.ndarray, tx: float, ty: float) -> tuple[bool, float]:
    """Layer 3 restricted to the layer-2 spikes within ORACLE_HALF_PX of the true prey centre.

    Returns whether that windowed argmax is a hit, and the chance level: the share of the window's
    (row bin, column bin) centres that are hits. If the hit rate over many epochs is near the
    chance level, layer 2 holds no position information about the prey even where to look is
    known (no tracking window, gate or layer-4 rule could then make the SNN find it).
    """
    from pymodel.app.metrics import HIT_HALF_WINDOW_PX

    ys, xs = np.nonzero(s2)
    keep = (np.abs(xs - tx) <= ORACLE_HALF_PX) & (np.abs(ys - ty) <= ORACLE_HALF_PX)
    centres_x = np.arange(cfg.col_bins) * cfg.pool + cfg.pool // 2
    centres_y = np.arange(cfg.row_bins) * cfg.pool + cfg.pool // 2
    in_x = np.abs(centres_x - tx) <= ORACLE_HALF_PX
    in_y = np.abs(centres_y - ty) <= ORACLE_HALF_PX
    chance = float(np.mean(np.abs(centres_x[in_x] - tx) <= HIT_HALF_WINDOW_PX) *
                   np.mean(np.abs(centres_y[in_y] - ty) <= HIT_HALF_WINDOW_PX)) if in_x.any() and in_y.any() else 0.0
    if not keep.any():
        return False, chance
    col = int(np.argmax(np.bincount(xs[keep] // cfg.pool, minlength=cfg.col_bins)))
    row = int(np.argmax(np.bincount(ys[keep] // cfg.pool, minlength=cfg.row_bins)))
    hit = abs(centres_x[col] - tx) <= HIT_HALF_WINDOW_PX and abs(centres_y[row] - ty) <= HIT_HALF_WINDOW_PX
    return bool(hit), chance


def calibration(rec: Recording, cfg: SnnConfig, epochs: np.ndarray, every: int = 10) -> dict[str, Any]:
    """Line-neuron counts of the background and of the prey against the thresholds, on every
    `every`-th epoch (numpy per epoch with the reference layer functions), and the oracle-window
    test of layer 2 (`oracle_window_hit`)."""
    from pymodel.snn import reference as ref

    rc = rec.records
    l1 = ref.classify_events(rc, cfg).layer1
    part = ref.partition_epochs(rc, l1, cfg)
    depth_pos = np.flatnonzero(rc["kind"] == RecordKind.DEPTH)
    truth, in_view, box = rec.epoch_truth(epochs["t_end"].astype(np.int64))
    ev_idx = np.flatnonzero(l1)
    ev_epoch = part.epoch_of[ev_idx]
    starts = np.searchsorted(ev_epoch, np.arange(len(epochs) + 1))
    yy, xx = np.mgrid[0 : cfg.height, 0 : cfg.width]
    rows: list[dict[str, float]] = []
    pad = cfg.span + PREY_MARGIN_PX  # a line neuron this far from the box can still see prey events
    for k in range(0, len(epochs), every):
        sel = ev_idx[starts[k] : starts[k + 1]]
        if sel.size == 0:
            continue
        lanes = rc["lanes"][sel]
        n_map = ref.input_map(lanes[:, 0], lanes[:, 1], lanes[:, 2] & 1, cfg)
        v, h = ref.line_sums(n_map, cfg.span, cfg.counter_max)
        d = depth_pos[part.epoch_of[depth_pos] <= k]
        dmap = (
            rec.depth_maps[int(rc["lanes"][d[-1], 0])]
            if d.size
            else np.zeros((cfg.height, cfg.width), np.uint8)
        )
        f_v, f_h = int(epochs["f_v"][k]), int(epochs["f_h"][k])
        th_v = ref.pixel_thresholds(cfg, dmap, f_v)
        th_h = ref.pixel_thresholds(cfg, dmap, f_h)
        s_v, s_h = v > th_v, h > th_h
        s2 = s_v & s_h
        b = box[k]
        oracle: dict[str, float] = {}
        if in_view[k] and np.all(np.isfinite(b)):
            prey = (xx >= b[0] - pad) & (xx < b[2] + pad) & (yy >= b[1] - pad) & (yy < b[3] + pad)
            core = (xx >= b[0]) & (xx < b[2]) & (yy >= b[1]) & (yy < b[3])
            hit, chance = oracle_window_hit(cfg, s2, *truth[k])
            oracle = {"oracle_window_hit": float(hit), "oracle_window_chance": chance}
        else:
            prey = core = np.zeros_like(s2)
        bg = ~prey
        act_v, act_h = bg & (v > 0), bg & (h > 0)
        rows.append(
            {
                "epoch": k,
                "theta_v": float(np.median(th_v)),
                "theta_h": float(np.median(th_h)),
                "events_bg_per_px": float(n_map[bg].sum() / max(1, bg.sum())),
                "events_prey_per_px": float(n_map[core].sum() / core.sum()) if core.any() else float("nan"),
                "bg_v_p50": float(np.median(v[act_v])) if act_v.any() else 0.0,
                "bg_v_p99": float(np.percentile(v[act_v], 99)) if act_v.any() else 0.0,
                "bg_h_p50": float(np.median(h[act_h])) if act_h.any() else 0.0,
                "bg_h_p99": float(np.percentile(h[act_h], 99)) if act_h.any() else 0.0,
                "bg_spike_v": float(s_v[act_v].mean()) if act_v.any() else 0.0,
                "bg_spike_h": float(s_h[act_h].mean()) if act_h.any() else 0.0,
                "s2_bg": float(s2[bg].sum()),
                "s2_prey": float(s2[prey].sum()),
                "prey_v_max": float(v[core].max()) if core.any() else float("nan"),
                "prey_h_max": float(h[core].max()) if core.any() else float("nan"),
                "oracle_window_hit": float("nan"),
                "oracle_window_chance": float("nan"),
            }
            | oracle
        )
    if not rows:
        return {"epochs_sampled": 0}
    keys = [k for k in rows[0] if k != "epoch"]
    summary: dict[str, Any] = {"epochs_sampled": len(rows)}
    for key in keys:
        vals = np.array([r[key] for r in rows], np.float64)
        summary[key] = float(np.nanmedian(vals)) if np.isfinite(vals).any() else float("nan")
    s2b = np.array([r["s2_bg"] for r in rows])
    s2p = np.array([r["s2_prey"] for r in rows])
    summary["epochs_prey_s2_exceeds_bg"] = float(np.mean(s2p > s2b))
    summary["epochs_with_prey_s2"] = float(np.mean(s2p > 0))
    for key in ("oracle_window_hit", "oracle_window_chance"):  # rates: means, not medians
        vals = np.array([r[key] for r in rows], np.float64)
        summary[key] = float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")
    return summary


def analyze(rec: Recording, cfg: SnnConfig | None = None, calib_every: int = 10) -> dict[str, Any]:
    """The figures of the module docstring for one recording replayed with `cfg` (default: as recorded)."""
    from pymodel.app.metrics import HIT_HALF_WINDOW_PX

    cfg = cfg or rec.snn_cfg
    ep = replay(rec, cfg)
    n = min(len(ep), len(rec.cnn_track))
    ep = ep[:n]
    t_end = ep["t_end"].astype(np.int64)
    truth, in_view, box = rec.epoch_truth(t_end)

    def track(valid, x, y):
        valid = np.asarray(valid, bool)
        x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
        hit = (
            valid
            & (np.abs(x - truth[:, 0]) <= HIT_HALF_WINDOW_PX)
            & (np.abs(y - truth[:, 1]) <= HIT_HALF_WINDOW_PX)
        )
        return valid, x, y, hit

    out: dict[str, Any] = {
        "scenario": rec.scenario,
        "seed": rec.seed,
        "epochs": int(n),
        "in_view": _rate(in_view),
    }
    iv = in_view
    for name, (valid, x, y) in {
        "snn": (ep["snn_valid"], ep["snn_x"], ep["snn_y"]),
        "l3": (ep["l3_valid"], ep["l3_x"], ep["l3_y"]),
        "fused": (ep["fused_valid"], ep["fused_x"], ep["fused_y"]),
        "cnn": (rec.cnn_track[:n, 0], rec.cnn_track[:n, 1], rec.cnn_track[:n, 2]),
    }.items():
        valid, x, y, hit = track(valid, x, y)
        err = np.hypot(x - truth[:, 0], y - truth[:, 1])[valid & iv]
        out[name] = {
            "hit_rate": _rate(hit[iv]),
            "valid_rate": _rate(valid[iv]),
            "err_px": {f"p{q}": float(np.percentile(err, q)) for q in (10, 50, 90)} if err.size else {},
            "sources": position_sources(cfg, valid[iv], x[iv], y[iv], box[iv], hit[iv]),
        }
        if name == "fused":
            phases = {}
            for code, pname in PHASE_NAMES.items():
                m = iv & (ep["phase"] == code)
                if m.any():
                    phases[pname] = {
                        "epochs": float(m.sum() / iv.sum()),
                        "hit": float(hit[m].mean()),
                        "share_of_misses": float((m & ~hit).sum() / max(1, (iv & ~hit).sum())),
                    }
            out["fused"]["phases"] = phases
            # a HOLD / gated miss often continues a bad SNN position: which source set the held value
            src = np.zeros(n, np.int64)
            last = Phase.NONE
            for e in range(n):
                p = int(ep["phase"][e])
                if p in (Phase.CNN, Phase.SNN_CONFIRMED, Phase.SNN_GATED):
                    last = p
                src[e] = last if p == Phase.HOLD else p
            out["fused"]["miss_by_origin"] = {
                PHASE_NAMES[c]: float((iv & ~hit & (src == c)).sum() / max(1, (iv & ~hit).sum()))
                for c in PHASE_NAMES
                if (iv & ~hit & (src == c)).any()
            }
    out["cnn_applied_per_s"] = (
        float(ep["cnn_applied"].sum() / max(1e-9, (t_end[-1] - t_end[0]) * 1e-6)) if n > 1 else 0.0
    )
    out["events_per_epoch"] = float(np.median(ep["n_events"]))
    out["f_v_px"] = float(np.median(ep["f_v"]) / (1 << FLOW_FRAC_BITS))
    out["f_h_px"] = float(np.median(ep["f_h"]) / (1 << FLOW_FRAC_BITS))
    out["spikes2_per_epoch"] = float(np.median(ep["n_spikes_2"]))
    out |= prey_image_flow(truth, iv, ep["f_v"], ep["f_h"])
    if calib_every > 0:
        out["calibration"] = calibration(rec, cfg, ep, calib_every)
    return out


def prey_image_flow(
    truth: np.ndarray, in_view: np.ndarray, f_v: np.ndarray, f_h: np.ndarray
) -> dict[str, float]:
    """How far the prey's centre moves in the image per epoch against the ego-motion flow that sets
    the thresholds (F_V, F_H: pixels per epoch, fixed point). Layer 1 lets a line neuron spike only
    above the flow the predator's own motion explains, so it can favour the prey only in the epochs
    where the prey moves faster than that; a pursuit that keeps the prey centred holds it still.
    Medians over the pairs of consecutive epochs with the prey in view (NaN without any)."""
    both = in_view[1:] & in_view[:-1]
    if not both.any():
        nan = float("nan")
        return {"prey_flow_h_px": nan, "prey_flow_v_px": nan, "prey_faster_than_ego": nan}
    dx = np.abs(np.diff(truth[:, 0]))[both]
    dy = np.abs(np.diff(truth[:, 1]))[both]
    scale = 1 << FLOW_FRAC_BITS
    fh, fv = f_h[1:][both] / scale, f_v[1:][both] / scale
    return {
        "prey_flow_h_px": float(np.median(dx)),
        "prey_flow_v_px": float(np.median(dy)),
        "prey_faster_than_ego": float(np.mean((dx > fh) | (dy > fv))),
    }


# ---- open-loop sweep --------------------------------------------------------------------------
SNN_FIELDS = (
    "polarity",
    "binary_map",
    "flow_margin",
    "depth_gain",
    "assumed_depth_m",
    "span",
    "counter_bits",
    "epoch_us",
    "jump_bins_sq",
    "hold_count",
)  # fields that change layers 1-3 (or layer 4)


def parse_grid(items: list[str], option: str = "--grid") -> dict[str, list[Any]]:
    """`field=v1,v2,...` items -> {field: [values]} typed like the SnnConfig defaults."""
    from pymodel.errors import InputError

    grid: dict[str, list[Any]] = {}
    fields = {f.name for f in dataclasses.fields(SnnConfig)}
    for item in items:
        name, _, values = item.partition("=")
        if name not in fields or not values:
            raise InputError(option, item, "expected <SnnConfig field>=v1,v2,...")
        default = getattr(SnnConfig, name)
        conv = {bool: lambda s: s.lower() in ("1", "true", "yes"), int: int, float: float, str: str}[
            type(default)
        ]
        try:
            grid[name] = [conv(v) for v in values.split(",")]
        except ValueError:
            raise InputError(option, item, f"values must be {type(default).__name__}") from None
    return grid


def parse_overrides(items: list[str], option: str = "--set") -> dict[str, Any]:
    """`field=value` items -> {field: value}, typed like parse_grid and checked as an SnnConfig."""
    from pymodel.errors import InputError

    grid = parse_grid(items, option)
    if any(len(v) != 1 for v in grid.values()):
        raise InputError(option, " ".join(items), "one value per field")
    over = {k: v[0] for k, v in grid.items()}
    try:
        SnnConfig(**over)
    except ValueError as exc:
        raise InputError(option, " ".join(items), str(exc)) from None
    return over


def sweep(
    recs: list[Recording], grid: dict[str, list[Any]], base: dict[str, Any] | None = None
) -> list[dict[str, Any]]:
    """Every combination of `grid` on every recording: hit rates of SNN, fused and CNN-only (open loop).

    Layers 1-3 run once per combination of the fields in SNN_FIELDS; layer 4 and the fusion per point."""
    from pymodel.app.metrics import HIT_HALF_WINDOW_PX
    from pymodel.snn.event_model import EventModel
    from pymodel.snn.pipeline import finish_epochs

    names = list(grid)
    l123_names = [n for n in names if n in SNN_FIELDS and n not in ("jump_bins_sq", "hold_count")]
    rows: list[dict[str, Any]] = []
    for rec in recs:
        cache: dict[tuple, Any] = {}
        for combo in itertools.product(*(grid[n] for n in names)):
            point = dict(zip(names, combo))
            cfg = rec.snn_cfg.replace(**{**(base or {}), **point})
            key = tuple(point[n] for n in l123_names)
            if key not in cache:
                cache[key] = EventModel(cfg).feed_layers123(rec.records, rec.depth_maps)
            ep = finish_epochs(cfg, cache[key]).epochs
            n = min(len(ep), len(rec.cnn_track))
            ep = ep[:n]
            truth, in_view, _ = rec.epoch_truth(ep["t_end"].astype(np.int64))

            def hit_rate(valid, x, y, truth=truth, in_view=in_view):
                h = (
                    np.asarray(valid, bool)
                    & (np.abs(np.asarray(x, float) - truth[:, 0]) <= HIT_HALF_WINDOW_PX)
                    & (np.abs(np.asarray(y, float) - truth[:, 1]) <= HIT_HALF_WINDOW_PX)
                )
                return _rate(h[in_view])

            rows.append(
                {
                    "scenario": rec.scenario,
                    "seed": rec.seed,
                    **point,
                    "snn": hit_rate(ep["snn_valid"], ep["snn_x"], ep["snn_y"]),
                    "fused": hit_rate(ep["fused_valid"], ep["fused_x"], ep["fused_y"]),
                    "cnn": hit_rate(*rec.cnn_track[:n].T),
                    "cnn_stream": hit_rate(*cnn_stream_track(rec.records, cfg, ep["t_end"])),
                    "fused_valid": _rate(ep["fused_valid"][in_view].astype(bool)),
                }
            )
    return rows


def cnn_stream_track(records: np.ndarray, cfg: SnnConfig, t_end: np.ndarray) -> tuple[np.ndarray, ...]:
    """The CNN results of the stream as a held track, valid when the score passes cfg's threshold."""
    from pymodel.app.metrics import held

    r = records[records["kind"] == RecordKind.CNN]
    lanes = r["lanes"].astype(np.int64)
    tr = held(
        r["t"].astype(np.int64),
        lanes[:, 3] > cfg.cnn_score_q,
        lanes[:, 0].astype(float),
        lanes[:, 1].astype(float),
        np.asarray(t_end, np.int64) - 1,
    )
    return tr.valid, tr.x, tr.y


def mean_table(rows: list[dict[str, Any]], names: list[str]) -> list[dict[str, Any]]:
    """Rows averaged over the recordings, per grid point, best fused first."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(tuple(r[n] for n in names), []).append(r)
    out = []
    for key, rs in groups.items():
        out.append(
            {
                **dict(zip(names, key)),
                "n": len(rs),
                **{
                    m: float(np.nanmean([r[m] for r in rs]))
                    for m in ("snn", "fused", "cnn", "cnn_stream", "fused_valid")
                },
                "fused_min": float(np.nanmin([r["fused"] - r["cnn"] for r in rs])),
            }
        )
    return sorted(out, key=lambda r: -r["fused"])


def cnn_scores(
    recs: list[Recording],
    edges: tuple[float, ...] = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 1.0),
) -> list[dict[str, Any]]:
    """Share of the stream's CNN boxes within the hit window, per score bin, pooled over `recs`
    (how the preset's cnn_score_threshold was chosen: where a box becomes more likely right than wrong)."""
    from pymodel.app.metrics import HIT_HALF_WINDOW_PX

    score, hit = [], []
    for rec in recs:
        r = rec.records[rec.records["kind"] == RecordKind.CNN]
        lanes = r["lanes"].astype(np.int64)
        truth, in_view, _ = rec.epoch_truth(r["t"].astype(np.int64))
        score.append(lanes[:, 3] / 65536.0)
        hit.append(
            in_view
            & (np.abs(lanes[:, 0] - truth[:, 0]) <= HIT_HALF_WINDOW_PX)
            & (np.abs(lanes[:, 1] - truth[:, 1]) <= HIT_HALF_WINDOW_PX)
        )
    s, h = np.concatenate(score), np.concatenate(hit)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (s > lo) & (s <= hi)
        above = s > lo
        rows.append(
            {
                "score_lo": lo,
                "score_hi": hi,
                "boxes": int(m.sum()),
                "precision": _rate(h[m]),
                "precision_above_lo": _rate(h[above]),
                "recall_above_lo": float(h[above].sum() / max(1, h.sum())),
            }
        )
    return rows


# ---- CLI --------------------------------------------------------------------------------------
def add_parser(sub) -> None:
    p = sub.add_parser("diagnose", help="short chases: why the SNN / fused output misses, open-loop sweeps")
    cmd = p.add_subparsers(dest="diag_command", required=True)
    r = cmd.add_parser("record", help="run short closed-loop chases (no RTL, no video) into npz recordings")
    r.add_argument("--scenarios", default="default,near-fast,evasive,forest,far,urban,hall")
    r.add_argument("--seeds", default="100", help="comma-separated DEV seeds (seed 0 is the report seed)")
    r.add_argument("--duration", type=float, default=2.5)
    r.add_argument("--preset", default="authors", help="closed-loop preset of pymodel/app/presets.py")
    r.add_argument("--pursuit", default=DEFAULT_PURSUIT, choices=list(PURSUITS),
                   help="pursuit of the chase, as `sim --pursuit` (default: %(default)s)")
    r.add_argument("--out", default=str(REPO / "build" / "diag"))
    for name, text in (
        ("analyze", "SNN errors and sources, fused misses by phase, threshold calibration"),
        ("scores", "CNN box precision per score bin"),
        ("sweep", "open-loop grid of SnnConfig overrides on the recordings"),
    ):
        q = cmd.add_parser(name, help=text)
        q.add_argument("recordings", nargs="+", help="npz files written by `diagnose record`")
        q.add_argument("--preset", default=None, help="preset applied before the grid / analysis")
        if name == "analyze":
            q.add_argument(
                "--calib-every", type=int, default=10, help="calibration on every n-th epoch (0: off)"
            )
            q.add_argument("--set", nargs="+", default=[], metavar="FIELD=VALUE",
                           help="SnnConfig overrides after the preset (e.g. epoch_us=5000)")
        if name == "sweep":
            q.add_argument("--grid", nargs="+", required=True, help="field=v1,v2,... (SnnConfig fields)")
            q.add_argument("--top", type=int, default=20)
    p.set_defaults(func=main)


def _preset(name: str | None) -> dict[str, Any]:
    from pymodel.app.presets import PRESETS, preset_overrides

    return dict(preset_overrides(name)) if name else dict(PRESETS["authors"])


def main(args: argparse.Namespace) -> int:
    from pymodel.errors import InputError

    try:
        if args.diag_command == "record":
            over = _preset(args.preset)
            for sc, seed in itertools.product(args.scenarios.split(","), args.seeds.split(",")):
                path = Path(args.out) / f"{sc}-{int(seed)}-{args.duration:g}.npz"
                record(sc, int(seed), args.duration, path, over, pursuit=args.pursuit)
                print(f"wrote {path}", flush=True)
            return 0
        recs = [load(Path(f)) for f in args.recordings]
        over = _preset(args.preset)
        if args.diag_command == "analyze":
            over |= parse_overrides(args.set)
            for rec, path in zip(recs, args.recordings, strict=True):
                try:
                    cfg = rec.snn_cfg.replace(**over)
                except ValueError as exc:
                    raise InputError("--set", " ".join(args.set), f"{exc} (recording {path})") from None
                print(json.dumps(analyze(rec, cfg, args.calib_every), indent=1, default=float))
        elif args.diag_command == "scores":
            print(_markdown(cnn_scores(recs)))
        else:
            grid = parse_grid(args.grid)
            rows = sweep(recs, grid, over)
            print(_markdown(mean_table(rows, list(grid))[: args.top]))
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def _markdown(rows: list[dict[str, Any]]) -> str:
    if not rows:
        return "(no rows)"
    cols = list(rows[0])
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append(
            "| " + " | ".join(f"{r[c]:.3f}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |"
        )
    return "\n".join(lines)
