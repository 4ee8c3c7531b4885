"""Metrics of a chase and its report directory: report.json, plots, an event frame, a short video."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from pymodel.app import baselines
from pymodel.app.closed_loop import top_box_records
from pymodel.app.metrics import Track, held, summarize
from pymodel.atomic import atomic_output, write_text

METHODS = ("snn", "cnn", "fused", "vibe", "authors")
# bump when evaluate() scores the same chase differently, so a resumed sweep reruns its points
# (2: a MOG2 result is held from its frame's time, not after its measured CPU time)
EVALUATION_VERSION = 2
COLORS = {"snn": "tab:orange", "cnn": "tab:blue", "fused": "tab:green", "vibe": "tab:gray", "authors": "tab:purple",
          "track": "tab:red"}


def evaluate(log, detector) -> tuple[dict[str, Any], dict[str, Track]]:
    """Per-method tracks at every epoch end and their summary figures. With the track pursuit,
    "track" is the target track's last accepted fix (what steers the predator), scored as a method:
    its valid rate is the share of in-view epochs with a track held."""
    epochs = log.result.epochs
    truth_xy, in_view = log.epoch_truth()
    t_end = epochs["t_end"].astype(np.int64)
    tracks = {
        "snn": baselines.snn_only(epochs),
        "fused": baselines.fused(epochs),
        "cnn": baselines.cnn_only(log.frames, detector, log.stats["cnn_latency_us"], t_end, log.detections,
                                  baselines.CNN_ONLY_SCORE_THRESHOLD),
    }
    tracks["vibe"], vibe_ms = baselines.background_subtraction(log.frames, t_end)
    auth = baselines.authors_config(log.snn_cfg, log.stats["cnn_latency_us"])
    compat = baselines.authors_compat(top_box_records(log), log.depth_maps, auth)
    tracks["authors"] = baselines.fused(compat[: len(epochs)]) if len(compat) >= len(epochs) else Track(
        np.zeros(len(epochs), bool), np.zeros(len(epochs)), np.zeros(len(epochs)))
    if log.settings.target_track:
        fx, fy = log.track_xy.T
        tracks["track"] = held(log.step_t_us, np.isfinite(fx), fx, fy, t_end)
    summary = {name: summarize(tr, truth_xy, in_view) for name, tr in tracks.items()}
    duration_s = (int(log.step_t_us[-1]) - int(log.step_t_us[0])) * 1e-6 if log.step_t_us.size > 1 else 0.0
    metrics: dict[str, Any] = {
        "epochs": int(len(epochs)),
        "epoch_us": log.snn_cfg.epoch_us,
        "duration_s": duration_s,
        "outputs_per_s": len(epochs) / duration_s if duration_s else float("nan"),
        "prey_in_view_fraction": float(np.mean(log.truth_in_view)) if log.truth_in_view.size else float("nan"),
        "prey_occluded_fraction": float(np.mean(log.truth_occluded)) if log.truth_occluded.size else float("nan"),
        "median_err_px": summary["fused"]["median_err_px"],
        "vibe_cpu_ms_per_frame": vibe_ms,
    }
    for name in summary:
        metrics[f"{name}_hit_rate"] = summary[name]["hit_rate"]
        metrics[f"{name}_chase_hit_rate"] = summary[name]["chase_hit_rate"]
        metrics[f"{name}_valid_rate"] = summary[name]["valid_rate"]
        metrics[f"{name}_median_err_px"] = summary[name]["median_err_px"]
    return metrics, tracks


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    write_text(path, json.dumps(data, indent=1, sort_keys=True, default=_json_default) + "\n")


def _json_default(obj):
    if isinstance(obj, np.integer | np.bool_):
        return obj.item()
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def _savefig(fig, path: Path) -> None:
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format=path.suffix.lstrip("."))


def plot_all(out: Path, log, tracks: dict[str, Track], metrics: dict[str, Any]) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    # trajectories (top view)
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(log.predator_pos[:, 0], log.predator_pos[:, 1], label="predator", color="tab:red")
    ax.plot(log.prey_pos[:, 0], log.prey_pos[:, 1], label="prey", color="tab:blue")
    ax.scatter(log.predator_pos[:1, 0], log.predator_pos[:1, 1], color="tab:red", marker="o")
    ax.scatter(log.prey_pos[:1, 0], log.prey_pos[:1, 1], color="tab:blue", marker="o")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax.set_title("Trajectories (top view; dots: start)")
    _savefig(fig, out / "trajectories.png")
    plt.close(fig)
    written.append(out / "trajectories.png")
    # per-epoch error
    truth_xy, in_view = log.epoch_truth()
    t = log.result.epochs["t_end"] * 1e-6
    fig, ax = plt.subplots(figsize=(9, 4))
    for name in ("snn", "cnn", "fused", "track"):
        tr = tracks.get(name)
        if tr is None:
            continue
        err = np.where(tr.valid, np.hypot(tr.x - truth_xy[:, 0], tr.y - truth_xy[:, 1]), np.nan)
        ax.plot(t, err, lw=0.8, label=name, color=COLORS[name], ls="--" if name == "track" else "-")
    ax.axhline(50 * np.sqrt(2), color="k", ls=":", lw=0.8, label="hit window corner")
    ax.fill_between(t, 0, 1, where=~in_view, transform=ax.get_xaxis_transform(), color="k", alpha=0.08,
                    label="prey out of view")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("error (px)")
    ax.legend(ncol=6, fontsize=8)
    ax.set_title("Per-epoch localisation error (missing = no valid output)")
    _savefig(fig, out / "errors.png")
    plt.close(fig)
    written.append(out / "errors.png")
    # accuracy table as bars
    fig, ax = plt.subplots(figsize=(6, 3.5))
    rates = [metrics[f"{m}_hit_rate"] for m in METHODS]
    ax.bar(METHODS, rates, color=[COLORS[m] for m in METHODS])
    for i, r in enumerate(rates):
        ax.text(i, (r if np.isfinite(r) else 0) + 0.01, f"{r:.2f}", ha="center")
    ax.set_ylim(0, 1.1)
    ax.set_ylabel("hit rate (100 x 100 px window)")
    ax.set_title(f"Accuracy over {metrics['epochs']} epochs of {metrics['epoch_us']} us")
    _savefig(fig, out / "accuracy.png")
    plt.close(fig)
    written.append(out / "accuracy.png")
    written.append(event_frame(out / "event_frame.png", log, tracks, truth_xy))
    return written


def event_frame(path: Path, log, tracks: dict[str, Track], truth_xy: np.ndarray) -> Path:
    """Events of a 10-epoch window around the busiest in-view epoch, with every method's output."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = log.snn_cfg
    ep = log.result.epochs
    _, in_view = log.epoch_truth()
    score = np.where(in_view & (ep["fused_valid"] == 1), ep["n_spikes_2"].astype(np.int64), -1)
    e = int(np.argmax(score)) if score.size else 0
    t1 = int(ep["t_end"][e]) if ep.size else 0
    t0 = t1 - 10 * cfg.epoch_us
    rec = log.records
    sel = (rec["kind"] == 0) & (rec["t"] >= t0) & (rec["t"] < t1)
    img = np.zeros((cfg.height, cfg.width), np.float32)
    lanes = rec["lanes"][sel]
    np.add.at(img, (lanes[:, 1], lanes[:, 0]), np.where(lanes[:, 2] == 1, 1.0, -1.0))
    fig, ax = plt.subplots(figsize=(8, 6))
    lim = max(1.0, float(np.percentile(np.abs(img), 99.5)))
    ax.imshow(img, cmap="gray", vmin=-lim, vmax=lim)
    if ep.size:
        tx, ty = truth_xy[e]
        ax.add_patch(plt.Rectangle((tx - 50, ty - 50), 100, 100, fill=False, ec="yellow", lw=1, ls="--"))
        ax.plot([tx], [ty], "y+", ms=12, label="ground truth (hit window dashed)")
        for name in ("snn", "cnn", "fused"):
            tr = tracks[name]
            if tr.valid[e]:
                ax.plot([tr.x[e]], [tr.y[e]], "o", mfc="none", mec=COLORS[name], ms=12, mew=2, label=name)
    ax.set_title(f"Events of epochs {max(e - 9, 0)}..{e} (white ON, black OFF)")
    ax.legend(loc="lower right", fontsize=8)
    _savefig(fig, path)
    plt.close(fig)
    return path


def mp4_writer(path: Path, fps: int, macro_block_size: int = 8):
    """An H.264 MP4 writer (imageio-ffmpeg)."""
    import imageio.v2 as imageio

    return imageio.get_writer(path, format="FFMPEG", fps=fps, codec="libx264", quality=6,
                              macro_block_size=macro_block_size)


def write_video(path: Path, log, tracks: dict[str, Track], fps: int = 25) -> Path:
    """The chase as seen by the event camera (half size) with the outputs drawn on it."""

    ep = log.result.epochs
    t_end = ep["t_end"].astype(np.int64)
    truth_xy, _ = log.epoch_truth()
    bgr = {"snn": (255, 140, 0), "cnn": (30, 120, 255), "fused": (40, 200, 40)}
    if "track" in tracks:
        bgr["track"] = (220, 30, 30)
    with atomic_output(path) as tmp:
        _write_frames(tmp, log, tracks, t_end, truth_xy, bgr, fps)
    return path


def _write_frames(tmp: Path, log, tracks, t_end, truth_xy, bgr, fps: int) -> None:
    import cv2

    writer = mp4_writer(tmp, fps)
    try:
        for t, img in log.video:
            frame = img.copy()
            e = int(np.searchsorted(t_end, t, side="right") - 1)
            if e >= 0:
                tx, ty = truth_xy[e] / 2
                cv2.rectangle(frame, (int(tx - 25), int(ty - 25)), (int(tx + 25), int(ty + 25)), (255, 255, 0), 1)
                for name, color in bgr.items():
                    tr = tracks[name]
                    if tr.valid[e]:
                        # the track's fix is mostly the fused position: a smaller ring inside it
                        cv2.circle(frame, (int(tr.x[e] / 2), int(tr.y[e] / 2)), 4 if name == "track" else 7,
                                   color, 2)
            cv2.putText(frame, f"t={t / 1e6:5.2f}s  snn(orange) cnn(blue) fused(green) truth(yellow)", (4, 12),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.33, (255, 255, 255), 1, cv2.LINE_AA)
            if "track" in bgr:  # a second line: the first fills a 320 px wide frame
                cv2.putText(frame, "track(red)", (4, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.33, (255, 255, 255), 1,
                            cv2.LINE_AA)
            writer.append_data(frame)
    finally:
        writer.close()
