"""``python -m pymodel cnn ...``: train, evaluate and time the drone detectors."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pymodel.errors import InputError

EXIT_PAUSED = 75  # sysexits' EX_TEMPFAIL: not done yet, the same command (with --reuse) continues


def _train_all(args: argparse.Namespace) -> int:
    from pymodel.cnn.pipeline import NotTheRecipe, train_all
    from pymodel.cnn.train import TrainingPaused

    try:
        records = train_all(args.out, args.variant or None, ship=args.ship, progress=not args.quiet,
                            epochs_scale=args.epochs_scale, jobs=args.jobs, reuse=args.reuse, seed=args.seed,
                            kernels=args.kernels, time_limit_min=args.time_limit)
    except NotTheRecipe as exc:  # refused before any work
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except TrainingPaused:  # train_all printed each paused variant
        print("paused: run the same command with --reuse to continue", file=sys.stderr)
        return EXIT_PAUSED
    print(f"wrote {Path(args.out) / 'metrics.json'} and {Path(args.out) / 'MODEL_CARD.md'}")
    return 0 if records else 1


def _eval(args: argparse.Namespace) -> int:
    from pymodel.cnn.detector import load_detector
    from pymodel.cnn.pipeline import FRAME_W, load_set
    from pymodel.cnn.train import evaluate

    det = load_detector(args.variant, args.weights)
    frames, boxes, dropped = load_set(Path(args.data), det.input_hw, progress=not args.quiet)
    res = evaluate(det.model, frames, boxes, args.score_threshold, by_size=args.by_size,
                   px_scale=FRAME_W / frames.shape[2], by_edge=args.by_edge, by_score=args.by_score)
    res["dropped_annotations"] = dropped
    print(json.dumps(res, indent=1))
    return 0


def _latency(args: argparse.Namespace) -> int:
    import statistics

    from pymodel.cnn import latency
    from pymodel.cnn.detector import load_detector, weights_path
    from pymodel.cnn.models import VARIANTS

    for v in args.variant or list(VARIANTS):
        if not weights_path(v).is_file():
            raise InputError(str(weights_path(v)), "", "weights file not found (run `make train-cnn`)")
        times = latency.measure_cpu_times_ms(load_detector(v), repeats=30)
        print(json.dumps({"variant": v, "macs": latency.macs(v), "params": latency.n_params(v),
                          "cpu_ms_1thread": round(statistics.median(times), 2),
                          "cpu_ms_1thread_min": round(min(times), 2),
                          "fpga_ms_est": round(latency.fpga_latency_ms(v), 3),
                          "fpga_epochs_est": latency.fpga_latency_epochs(v)}))
    return 0


def _detect(args: argparse.Namespace) -> int:
    import cv2

    from pymodel.cnn.detector import load_detector

    det = load_detector(args.variant, args.weights)
    for f in args.images:
        bgr = cv2.imread(f, cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(f, "", "cannot be read as an image")
        top = det.top1(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), args.score_threshold)
        print(json.dumps({"image": f, "top1": None if top is None else top._asdict()}))
    return 0


def _run(handler):
    def run(args: argparse.Namespace) -> int:
        try:
            return handler(args)
        except InputError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    return run


def add_parser(subparsers) -> None:
    from pymodel.cnn.kernels import KERNELS
    from pymodel.cnn.models import VARIANTS

    p = subparsers.add_parser("cnn", help="train, evaluate and time the CNN drone detectors")
    sub = p.add_subparsers(dest="cnn_command", metavar="ACTION", required=True)

    t = sub.add_parser("train-all", help="generate simulator sets, train and evaluate every variant")
    t.add_argument("--out", default="build/cnn", help="output folder (data/, <variant>.pt, MODEL_CARD.md)")
    t.add_argument("--variant", action="append", choices=list(VARIANTS), help="only this variant (repeatable)")
    t.add_argument("--ship", action="store_true", help="also copy weights and model card to pymodel/cnn/weights/")
    t.add_argument("--epochs-scale", type=float, default=1.0, help="scale the epochs (quick experiments only)")
    t.add_argument("--seed", type=int, help="train with this seed instead of the recipe's (spread over seeds; "
                                            "not shippable)")
    t.add_argument("--kernels", choices=KERNELS,
                   help="train on these CPU kernels instead of the recipe's (portable: the same weights on any "
                        "x86-64 CPU, 2-4x slower; not shippable unless the recipe's)")
    t.add_argument("--jobs", type=int, default=1, help="variants trained at once (separate 1-thread processes)")
    t.add_argument("--reuse", action="store_true",
                   help="keep checkpoints in --out trained with the same settings, and continue trainings there "
                        "that were interrupted or paused (to the same weights)")
    t.add_argument("--time-limit", type=float, metavar="MIN",
                   help="pause each training still running MIN minutes after the start at its next epoch end "
                        f"(exit {EXIT_PAUSED}; continue with --reuse)")
    t.add_argument("--quiet", action="store_true", help="no progress bars")
    t.set_defaults(func=_run(_train_all))

    e = sub.add_parser("eval", help="AP50 / hit rate of a detector on a COCO folder")
    e.add_argument("--variant", required=True, choices=list(VARIANTS))
    e.add_argument("--data", required=True, help="folder with annotations.json and images/")
    e.add_argument("--weights", help="checkpoint (default: the shipped weights)")
    e.add_argument("--score-threshold", type=float, default=0.15)
    e.add_argument("--by-size", action="store_true", help="also AP50 / hit rate per prey-size bin")
    e.add_argument("--by-edge", action="store_true",
                   help="also AP50 / hit rate of prey cut by the frame edge and of prey inside it")
    e.add_argument("--by-score", action="store_true",
                   help="also how often the top box is right (centre in a true box) per bin of its score")
    e.add_argument("--quiet", action="store_true")
    e.set_defaults(func=_run(_eval))

    la = sub.add_parser("latency", help="MACs, CPU latency (1 thread) and FPGA estimate per variant")
    la.add_argument("--variant", action="append", choices=list(VARIANTS))
    la.set_defaults(func=_run(_latency))

    d = sub.add_parser("detect", help="top-1 drone box of image files (JSON lines)")
    d.add_argument("--variant", required=True, choices=list(VARIANTS))
    d.add_argument("--weights")
    d.add_argument("--score-threshold", type=float, default=0.15)
    d.add_argument("images", nargs="+")
    d.set_defaults(func=_run(_detect))
