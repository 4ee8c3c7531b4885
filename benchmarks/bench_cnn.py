"""Frame-pipeline benchmark: AP50, its reachable recall and hit rate of the shipped weights on the
held-out simulator set, CPU latency per 640 x 480 frame with one thread, MACs and the FPGA latency
estimate, per variant.

The held-out set is regenerated with the simulator under build/cnn/data/heldout when absent
(same seed as in training), so the AP50 figures are measured, not copied from the model card.
``_cpu_ms`` is the median of 30 runs, ``_cpu_ms_min`` the fastest (the uncontended estimate when
other jobs share the machine); the load average is recorded with them.
"""

from __future__ import annotations

import json
import os
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run() -> dict[str, float | int | str]:
    from pymodel.cnn import latency
    from pymodel.cnn.data import ensure_generated
    from pymodel.cnn.detector import load_detector
    from pymodel.cnn.models import VARIANTS
    from pymodel.cnn.pipeline import DATASETS, FRAME_H, FRAME_W, load_set
    from pymodel.cnn.train import evaluate

    spec = DATASETS["heldout"]
    heldout = ensure_generated(ROOT / "build" / "cnn" / "data" / "heldout", spec.n_frames, spec.seed,
                               FRAME_W, FRAME_H)
    out: dict[str, float | int | str] = {"cnn_heldout_frames": spec.n_frames,
                                         "cnn_load_avg_1min": round(os.getloadavg()[0], 2)}
    for v in VARIANTS:
        det = load_detector(v)
        frames, boxes, _ = load_set(heldout, det.input_hw, progress=False)
        res = evaluate(det.model, frames, boxes)
        out[f"cnn_{v}_ap50"] = round(res["ap50"], 4)
        out[f"cnn_{v}_recall50"] = round(res["recall50"], 4)  # AP50's ceiling (docs/cnn.md, Metrics)
        out[f"cnn_{v}_hit_rate"] = round(res["hit_rate"], 4)
        out[f"cnn_{v}_false_alarm_rate"] = round(res["false_alarm_rate"], 4)
        times = latency.measure_cpu_times_ms(det, repeats=30)
        out[f"cnn_{v}_cpu_ms"] = round(statistics.median(times), 3)
        out[f"cnn_{v}_cpu_ms_min"] = round(min(times), 3)
        out[f"cnn_{v}_mmac"] = round(latency.macs(v) / 1e6, 2)
        out[f"cnn_{v}_fpga_ms_est"] = round(latency.fpga_latency_ms(v), 3)
        out[f"cnn_{v}_fpga_epochs_est"] = latency.fpga_latency_epochs(v)
    return out


if __name__ == "__main__":
    print(json.dumps(run(), indent=1))
