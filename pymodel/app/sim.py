"""`python -m pymodel sim`: the main job (README).

1. a closed-loop chase (simulator -> emulator -> SNN -> fusion -> pursuit), 2. the recorded record
stream replayed through the RTL under Verilator and compared with the golden model epoch by epoch,
3. metrics of SNN, CNN, fused and the baselines, 4. build/sim/<scenario>-<seed>/: report.json,
plots, an event frame and a video. Exit code 0 when everything ran and the RTL matched, 1 when the
RTL disagreed (the first mismatch is printed), 2 on bad input.
`--scenario real:<name>` runs the event pipeline on a real DAVIS346 recording instead.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from pymodel.app.pursuit import DEFAULT_PURSUIT, PURSUITS, PursuitGains
from pymodel.sim import SIMULATOR_VERSION
from pymodel.sim.scenario import CAMERA_MOUNTS

REPO = Path(__file__).resolve().parents[2]


def add_parser(sub) -> None:
    p = sub.add_parser("sim", help="closed-loop chase + RTL replay + metrics + report (the main job)")
    p.add_argument("--scenario", default="default", help="shipped name, a YAML file, or real:<recording>")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="output directory (default build/sim/<scenario>-<seed>)")
    p.add_argument("--duration", type=float, help="override the scenario duration (s)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--epoch-us", type=int, default=1000)
    p.add_argument("--cnn", default=None, help="CNN variant (default: googlenet_yolo)")
    p.add_argument("--preset", default=None,
                   help="closed-loop SnnConfig preset of pymodel/app/presets.py (default: chase; authors: "
                        "SnnConfig's defaults)")
    p.add_argument("--rtl-epochs", type=int, default=200,
                   help="epochs of the recorded stream replayed through the RTL (0: skip, -1: all)")
    p.add_argument("--rtl-sim", default="verilator", choices=["verilator", "icarus"])
    p.add_argument("--set", nargs="+", default=[], metavar="FIELD=VALUE",
                   help="SnnConfig overrides applied after the preset (e.g. cnn_score_threshold=0.4)")
    p.add_argument("--cruise-speed", type=float, default=None, metavar="MPS",
                   help=f"pursuit forward speed toward a far target (default: {PursuitGains.v_far_mps:g} m/s)")
    p.add_argument("--camera-mount", default=None, choices=list(CAMERA_MOUNTS),
                   help="override the scenario's predator.camera_mount (rigid: the camera tilts with the "
                        "airframe; level: a gimbal holds it level)")
    p.add_argument("--pursuit", default=DEFAULT_PURSUIT, choices=list(PURSUITS),
                   help="track: steer by the target track, hold a standoff range, slew the speed; "
                        "authors: every fused position steers, the authors' speed law (default: %(default)s)")
    p.add_argument("--no-video", action="store_true")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=main)


def _table(rows: list[tuple[str, ...]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "nan" if v != v else f"{v:.3f}"
    return str(v)


def _sets(args: argparse.Namespace) -> dict[str, Any]:
    """The --set overrides, typed and checked (an InputError names the bad item)."""
    from pymodel.app.diagnose import parse_overrides

    return parse_overrides(getattr(args, "set", []))


def main(args: argparse.Namespace) -> int:
    from pymodel.errors import InputError

    if args.scenario.startswith("real:"):
        from pymodel.app.real import main_real

        return main_real(args)
    try:
        from pymodel.app.presets import DEFAULT_PRESET, preset_overrides
        from pymodel.sim import load_scenario

        scenario = load_scenario(args.scenario)
        if getattr(args, "camera_mount", None):
            scenario = replace(scenario, predator=replace(scenario.predator, camera_mount=args.camera_mount))
        preset_overrides(args.preset or DEFAULT_PRESET)
        _sets(args)
        if args.cruise_speed is not None and not 0 < args.cruise_speed <= 20:
            raise InputError("--cruise-speed", str(args.cruise_speed), "must be in (0, 20] m/s")
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    name = getattr(scenario, "name", Path(args.scenario).stem)
    out = Path(args.out) if args.out else REPO / "build" / "sim" / f"{name}-{args.seed}"
    out.mkdir(parents=True, exist_ok=True)
    return run_and_report(scenario, name, args, out)


def run_and_report(scenario, name: str, args: argparse.Namespace, out: Path) -> int:
    from pymodel.app.closed_loop import DEFAULT_CNN_VARIANT, ChaseSettings, run_chase
    from pymodel.app.pass_turn import PassGains
    from pymodel.app.presets import DEFAULT_PRESET, preset_overrides
    from pymodel.app.report import evaluate, plot_all, write_json_atomic, write_video
    from pymodel.app.rtl_check import check_against_rtl, fifo_drops
    from pymodel.app.target_track import TrackGains
    from pymodel.cnn import load_detector

    t0 = time.perf_counter()
    variant = args.cnn or DEFAULT_CNN_VARIANT
    preset = getattr(args, "preset", None) or DEFAULT_PRESET
    cruise = getattr(args, "cruise_speed", None)
    pursuit = getattr(args, "pursuit", DEFAULT_PURSUIT)
    sets = _sets(args)
    overrides = tuple(sorted({**dict(preset_overrides(preset)), **sets}.items()))
    settings = ChaseSettings(width=args.width, height=args.height, epoch_us=args.epoch_us, cnn_variant=variant,
                             duration_s=args.duration, progress=not args.quiet, snn_overrides=overrides,
                             **{**PURSUITS[pursuit],
                                **({} if cruise is None else {"cruise_speed_mps": cruise})})
    detector = load_detector(variant)
    print(f"[1/4] closed-loop chase: scenario {name}, seed {args.seed}, CNN {detector.variant}, preset {preset}",
          flush=True)
    log = run_chase(scenario, args.seed, settings, detector)
    t_chase = time.perf_counter() - t0
    print("[2/4] RTL replay of the recorded stream", flush=True)
    rtl = check_against_rtl(log, out / "vectors", args.rtl_epochs, args.rtl_sim)
    print("[3/4] metrics and baselines", flush=True)
    metrics, tracks = evaluate(log, detector)
    drops = fifo_drops(log)
    report: dict[str, Any] = {
        "scenario": name,
        "seed": args.seed,
        "preset": preset,
        "snn_set": sets,
        "cruise_speed_mps": settings.cruise_speed_mps,
        "camera_mount": scenario.predator.camera_mount,
        "simulator_version": SIMULATOR_VERSION,
        "pursuit": {"mode": pursuit, "standoff_m": settings.standoff_m,
                    "speed_slew_mps2": settings.speed_slew_mps2, "target_track": settings.target_track,
                    "track_gains": asdict(TrackGains()) if settings.target_track else None,
                    "pass_gains": asdict(PassGains(range_m=settings.pass_range_m)) if settings.target_track else None,
                    "track": log.stats["track"] if settings.target_track else None},
        "snn_config": log.snn_cfg.to_dict(),
        **metrics,
        **rtl,
        **drops,
        "cnn_variant": log.stats["cnn_variant"],
        "cnn_latency_ms": log.stats["cnn_latency_us"] / 1000,
        "cnn_requests": log.stats["cnn_requests"],
        "cnn_requests_dropped_busy": log.stats["cnn_requests_dropped_busy"],
        "cnn_inferences": log.stats["cnn_inferences"],
        "events_in": log.stats["events_in"],
        "snn_stats": {k: v for k, v in log.stats.items() if isinstance(v, int)},
        "sim_stats": log.stats["sim"],  # the simulator's counters: geofence, reflections, obstacles, occlusion
        "chase_wall_s": t_chase,
    }
    print("[4/4] report", flush=True)
    plot_all(out, log, tracks, metrics)
    if not args.no_video and log.video:
        write_video(out / "chase.mp4", log, tracks)
    report["wall_s"] = time.perf_counter() - t0
    write_json_atomic(out / "report.json", report)
    rows = [("method", "hit rate (in view)", "chase hit rate", "valid rate", "median err (px)")]
    for m in ("fused", "snn", "cnn", "vibe", "authors") + (("track",) if settings.target_track else ()):
        rows.append((m, _fmt(metrics[f"{m}_hit_rate"]), _fmt(metrics[f"{m}_chase_hit_rate"]),
                     _fmt(metrics[f"{m}_valid_rate"]), _fmt(metrics[f"{m}_median_err_px"])))
    print(_table(rows))
    facts = [("quantity", "value")] + [(k, _fmt(report[k])) for k in (
        "epochs", "epoch_us", "outputs_per_s", "prey_in_view_fraction", "prey_occluded_fraction", "events_in",
        "events_dropped",
        "rtl_bit_exact", "rtl_epochs_compared", "rtl_cycles_per_event", "rtl_epoch_end_cycles", "wall_s")]
    print(_table(facts))
    print(f"wrote {out}/ (report.json, trajectories.png, errors.png, accuracy.png, event_frame.png"
          f"{'' if args.no_video else ', chase.mp4'})")
    if rtl.get("rtl_bit_exact") is False:
        print(f"RTL MISMATCH: {rtl.get('rtl_first_mismatch')}", file=sys.stderr)
        return 1
    return 0
