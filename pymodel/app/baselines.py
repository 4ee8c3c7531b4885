"""Baselines evaluated on the same chase (algorithm.md section 5, paper Table 1).

- SNN only: the layer-4 output of every epoch.
- CNN only: the detector run back to back on the frame camera (each inference starts on the latest
  frame when the previous one finishes, its result arrives after the CNN latency), the latest
  result held in between. It accepts boxes at the authors' score threshold (0.15) whatever the
  fused run's preset says: on the DEV chases that is the CNN-only baseline's best operating point
  (a no-detection result is not held over), so the comparison with the fused output is not made
  easier by a stricter threshold.
- Frame background subtraction (non-selective, the ViBe family the paper compares with): OpenCV's
  MOG2 subtractor on the frame camera, the centroid of the largest foreground blob, available at the
  frame's own time: no latency, a bound in the baseline's favour that repeats run to run (its
  measured CPU time per frame is reported, but depends on the machine's load).
- authors_compat: the authors' configuration of layers 1-4 and the fusion (SnnConfig's defaults on
  the run's sensor: `sensor_config`, with the fused run's CNN-latency hold: the hold is ours, not
  the authors') replayed on the same record stream, with each CNN result holding the detector's
  top box (`closed_loop.top_box_records`: the target track may have sent the fused run another).
"""

from __future__ import annotations

import time

import numpy as np

from pymodel.app.metrics import Track, held
from pymodel.config import SnnConfig
from pymodel.snn.event_model import EventModel

CNN_ONLY_SCORE_THRESHOLD = SnnConfig.cnn_score_threshold  # the authors' 0.15 (see the docstring)
# fields that describe the sensor and the epoch, not a choice of the algorithm's constants
SENSOR_FIELDS = ("width", "height", "epoch_mode", "epoch_us", "epoch_events", "nominal_epoch_us", "hfov_deg",
                 "gyro_lsb_per_dps", "speed_lsb_per_mps", "depth_near_m", "depth_far_m", "fifo_depth")


def sensor_config(cfg: SnnConfig) -> SnnConfig:
    """SnnConfig's defaults (the authors' constants) on the sensor and epoch of `cfg`."""
    return SnnConfig(**{name: getattr(cfg, name) for name in SENSOR_FIELDS})


def authors_config(cfg: SnnConfig, cnn_latency_us: int) -> SnnConfig:
    """The authors' baseline config for a run: `sensor_config` with the run's CNN-latency hold
    (`closed_loop.fusion_hold_for`; the expiry of a held position is ours, not the authors')."""
    from pymodel.app.closed_loop import fusion_hold_for

    auth = sensor_config(cfg)
    return auth.replace(fusion_hold_max_epochs=fusion_hold_for(auth, cnn_latency_us))


def snn_only(epochs: np.ndarray) -> Track:
    return Track(epochs["snn_valid"].astype(bool), epochs["snn_x"].astype(float), epochs["snn_y"].astype(float))


def fused(epochs: np.ndarray) -> Track:
    return Track(epochs["fused_valid"].astype(bool), epochs["fused_x"].astype(float), epochs["fused_y"].astype(float))


def cnn_only(frames, detector, latency_us: int, t_query: np.ndarray, cache: dict, score_threshold: float) -> Track:
    """Back-to-back CNN on the latest frame, results held until the next one arrives."""
    if not frames:
        return held(np.zeros(0), np.zeros(0, bool), np.zeros(0), np.zeros(0), t_query)
    frame_t = np.array([t for t, _ in frames])
    t_start = int(frame_t[0])
    end = int(t_query.max()) if t_query.size else t_start
    out_t, out_v, out_x, out_y = [], [], [], []
    while t_start <= end:
        fi = int(np.searchsorted(frame_t, t_start, side="right") - 1)
        if fi not in cache:
            cache[fi] = detector.top1(frames[fi][1], score_threshold=score_threshold)
        det = cache[fi]
        if det is not None and not det.score > score_threshold:
            det = None  # the cache may hold boxes of a lower threshold (closed_loop.ChaseLog.detections)
        t_res = t_start + max(latency_us, 1)
        out_t.append(t_res)
        out_v.append(det is not None)
        out_x.append(det.cx if det is not None else 0.0)
        out_y.append(det.cy if det is not None else 0.0)
        t_start = t_res
    return held(np.asarray(out_t), np.asarray(out_v), np.asarray(out_x, float), np.asarray(out_y, float), t_query)


def background_subtraction(frames, t_query: np.ndarray, min_area_px: int = 4) -> tuple[Track, float]:
    """MOG2 foreground, largest blob centroid at each frame's time; returns the track and the CPU ms
    per frame (measured, reported only: using it as the latency made the track vary with the load)."""
    import cv2

    sub = cv2.createBackgroundSubtractorMOG2(history=30, varThreshold=16, detectShadows=False)
    kernel = np.ones((3, 3), np.uint8)
    out_t, out_v, out_x, out_y, cpu = [], [], [], [], []
    for t, rgb in frames:
        c0 = time.perf_counter()
        mask = sub.apply(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
        n, _, stats, centroids = cv2.connectedComponentsWithStats((mask > 0).astype(np.uint8))
        dt = time.perf_counter() - c0
        cpu.append(dt)
        if n > 1:
            j = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
            ok = stats[j, cv2.CC_STAT_AREA] >= min_area_px
            out_v.append(bool(ok))
            out_x.append(float(centroids[j, 0]))
            out_y.append(float(centroids[j, 1]))
        else:
            out_v.append(False)
            out_x.append(0.0)
            out_y.append(0.0)
        out_t.append(t)
    track = held(np.asarray(out_t), np.asarray(out_v), np.asarray(out_x), np.asarray(out_y), t_query)
    return track, 1e3 * float(np.mean(cpu)) if cpu else float("nan")


def authors_compat(records: np.ndarray, depth_maps: np.ndarray, cfg) -> np.ndarray:
    """Epochs of the authors' configuration on the same stream (binary ON/OFF map, their bugs)."""
    compat = cfg.replace(authors_compat=True, binary_map=True, polarity="both")
    return EventModel(compat).feed(records, depth_maps).epochs
