"""The one inference API for every variant: RGB frame -> scored drone boxes.

``load_detector(variant)`` reads the shipped weights (``pymodel/cnn/weights/<variant>.pt``) or a
given file; ``Detector.detect(frame)`` returns every box above a small floor (what AP needs),
``Detector.top1(frame, 0.15)`` the one box the fusion uses (the authors accept the top box when
its score is strictly above 0.15).

The frame is downscaled to the variant's internal input size with OpenCV's area filter (the same
function the training data went through), so boxes come back in the caller's frame pixels.

Inference runs on one torch thread (``INFERENCE_THREADS``) whatever the machine: the order of
torch's float reductions follows its thread count, and a score that moves in its seventh digit can
change a closed-loop chase from that frame on. With one thread `sim` in the main process, a sweep
point on a Dask worker and a run on a bigger machine give the same boxes.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NamedTuple

import cv2
import numpy as np
import torch

from pymodel.atomic import atomic_output
from pymodel.cnn.boxes import decode
from pymodel.cnn.models import STRIDE, VARIANTS, build_model
from pymodel.errors import InputError

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
DEFAULT_SCORE_THRESHOLD = 0.15  # the authors' acceptance score for the top box
DEFAULT_MIN_SCORE = 0.01  # floor for `detect`: low enough for a full precision-recall curve
ASPECT_TOLERANCE = 0.02  # frames must have the training aspect ratio (4:3) within 2 %
MEAN, STD = 0.5, 0.25  # input normalisation: (x / 255 - MEAN) / STD
INFERENCE_THREADS = 1  # torch threads of every inference: the boxes then do not depend on the machine


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """Run the block with ``n`` torch intra-op threads, then restore the previous count."""
    old = torch.get_num_threads()
    if old != n:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        if old != n:
            torch.set_num_threads(old)


class Detection(NamedTuple):
    """One drone box in frame pixels: centre, size and the objectness score in [0, 1]."""

    cx: float
    cy: float
    w: float
    h: float
    score: float

    @property
    def area(self) -> float:
        """Box area in px^2: the fusion's distance proxy (near if >= 9,000 px^2)."""
        return self.w * self.h


def check_frame(frame: Any, source: str = "frame") -> np.ndarray:
    """Validate an RGB uint8 ``H x W x 3`` frame; raise ``InputError`` naming the problem."""
    if not isinstance(frame, np.ndarray):
        raise InputError(source, "frame", f"expected a numpy array, got {type(frame).__name__}")
    if frame.ndim != 3 or frame.shape[2] != 3:
        raise InputError(source, "frame.shape", f"expected (H, W, 3) RGB, got {frame.shape}")
    if frame.dtype != np.uint8:
        raise InputError(source, "frame.dtype", f"expected uint8, got {frame.dtype}")
    h, w = frame.shape[:2]
    if h < 16 or w < 16:
        raise InputError(source, "frame.shape", f"frame {w} x {h} is smaller than 16 x 16")
    return frame


def preprocess(frames: np.ndarray, input_hw: tuple[int, int]) -> torch.Tensor:
    """``(N, H, W, 3)`` uint8 RGB -> normalised ``(N, 3, h, w)`` float32 at the network input size."""
    ih, iw = input_hw
    out = np.empty((len(frames), ih, iw, 3), np.uint8)
    for k, f in enumerate(frames):
        if f.shape[:2] == (ih, iw):
            out[k] = f
        else:
            out[k] = cv2.resize(f, (iw, ih), interpolation=cv2.INTER_AREA)
    x = torch.from_numpy(out).permute(0, 3, 1, 2).float()
    return (x / 255.0 - MEAN) / STD


class Detector:
    """A trained network of one variant with its decoding; stateless between frames."""

    def __init__(self, variant: str, model: torch.nn.Module, meta: dict[str, Any] | None = None,
                 min_score: float = DEFAULT_MIN_SCORE):
        self.variant = variant
        self.spec = VARIANTS[variant]
        self.model = model.eval()
        self.meta = dict(meta or {})
        self.min_score = float(min_score)

    @property
    def input_hw(self) -> tuple[int, int]:
        return self.spec.input_hw

    def _check_aspect(self, frame: np.ndarray, source: str) -> None:
        h, w = frame.shape[:2]
        ih, iw = self.input_hw
        if abs((w / h) / (iw / ih) - 1) > ASPECT_TOLERANCE:
            raise InputError(source, "frame.shape",
                             f"aspect ratio {w}:{h} differs from the trained {iw}:{ih} (4:3); crop or pad first")

    @torch.inference_mode()
    def detect_batch(self, frames: list[np.ndarray] | np.ndarray, min_score: float | None = None,
                     source: str = "frame") -> list[list[Detection]]:
        """Detections for each frame (all the same size), sorted by descending score."""
        if len(frames) == 0:
            return []
        for f in frames:
            check_frame(f, source)
            self._check_aspect(f, source)
        shapes = {f.shape for f in frames}
        if len(shapes) != 1:
            raise InputError(source, "frames", f"a batch needs frames of one size, got {sorted(shapes)}")
        h, w = frames[0].shape[:2]
        ih, iw = self.input_hw
        with torch_threads(INFERENCE_THREADS):
            out = self.model(preprocess(np.asarray(frames), self.input_hw))
        floor = self.min_score if min_score is None else float(min_score)
        sx, sy = w / iw, h / ih
        results = []
        for det in decode(out, STRIDE, floor, reg_radius=self.model.reg_radius):
            results.append([Detection(float(cx * sx), float(cy * sy), float(bw * sx), float(bh * sy), float(s))
                            for cx, cy, bw, bh, s in det])
        return results

    def detect(self, frame: np.ndarray, min_score: float | None = None) -> list[Detection]:
        """All drone boxes in ``frame`` with score >= ``min_score`` (default 0.01), best first."""
        return self.detect_batch([frame], min_score)[0]

    def boxes_above(self, frame: np.ndarray, score_threshold: float = DEFAULT_SCORE_THRESHOLD) -> list[Detection]:
        """The boxes scored strictly above ``score_threshold`` (the fusion's rule), best first."""
        dets = self.detect(frame, min_score=min(score_threshold, self.min_score))
        return [d for d in dets if d.score > score_threshold]

    def top1(self, frame: np.ndarray, score_threshold: float = DEFAULT_SCORE_THRESHOLD) -> Detection | None:
        """The best of `boxes_above`, or None."""
        boxes = self.boxes_above(frame, score_threshold)
        return boxes[0] if boxes else None


def weights_path(variant: str) -> Path:
    return WEIGHTS_DIR / f"{variant}.pt"


def weights_digest(path: str | os.PathLike) -> str:
    """A hash of a checkpoint's tensors only (names, dtypes, shapes, values), so that re-measured
    metadata (the CPU latency, the machine) leaves it unchanged while any retraining changes it."""
    state = torch.load(Path(path), map_location="cpu", weights_only=True)["state_dict"]
    h = hashlib.sha256()
    for name in sorted(state):
        t = state[name].contiguous()
        h.update(f"{name}:{t.dtype}:{tuple(t.shape)}:".encode())
        h.update(t.numpy().tobytes())
    return h.hexdigest()[:16]


def save_weights(path: str | os.PathLike, variant: str, model: torch.nn.Module, meta: dict[str, Any]) -> None:
    """Write a checkpoint atomically (temp name, then rename): never a half-written weights file."""
    state = {k: v.detach().clone() for k, v in model.state_dict().items()}
    with atomic_output(path) as tmp:
        torch.save({"format": 1, "variant": variant, "state_dict": state, "meta": meta}, tmp)


def load_detector(variant: str, path: str | os.PathLike | None = None,
                  min_score: float = DEFAULT_MIN_SCORE) -> Detector:
    """The detector of ``variant`` with the shipped weights, or with the checkpoint at ``path``."""
    if variant not in VARIANTS:
        raise InputError("load_detector", "variant", f"unknown variant {variant!r}; known: {', '.join(VARIANTS)}")
    p = Path(path) if path is not None else weights_path(variant)
    if not p.is_file():
        raise InputError(str(p), "", "weights file not found (run `make train-cnn` to train them)")
    try:
        ckpt = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a corrupt or foreign file
        raise InputError(str(p), "", f"not a readable torch checkpoint ({exc})") from exc
    if not isinstance(ckpt, dict) or "state_dict" not in ckpt or "variant" not in ckpt:
        raise InputError(str(p), "", "not a pymodel.cnn checkpoint (no 'variant' / 'state_dict')")
    if ckpt["variant"] != variant:
        raise InputError(str(p), "variant", f"checkpoint holds {ckpt['variant']!r}, not {variant!r}")
    # A fully convolutional network loads at any input size, but it was trained for one scale.
    meta = ckpt.get("meta", {})
    trained_hw = meta.get("input_hw")
    if trained_hw is not None and tuple(trained_hw) != VARIANTS[variant].input_hw:
        raise InputError(str(p), "meta.input_hw", f"trained at {trained_hw[0]} x {trained_hw[1]} (H x W), but "
                         f"{variant} runs at {VARIANTS[variant].input_hw[0]} x {VARIANTS[variant].input_hw[1]}")
    # checkpoints from before the regression radius learnt the centre cell only (radius 0)
    try:
        model = build_model(variant, meta.get("train", {}).get("config", {}).get("reg_radius", 0))
    except ValueError as exc:
        raise InputError(str(p), "meta.train.config.reg_radius", str(exc)) from exc
    try:
        model.load_state_dict(ckpt["state_dict"])
    except RuntimeError as exc:
        raise InputError(str(p), "state_dict", f"does not fit the {variant} network: {exc}") from exc
    return Detector(variant, model, meta, min_score)
