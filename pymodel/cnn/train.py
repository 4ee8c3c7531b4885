"""Deterministic CPU training and evaluation of one detector variant.

Determinism: one seed drives ``torch.manual_seed`` (initial weights) and a numpy ``Generator``
(shuffling and augmentation); ``torch.use_deterministic_algorithms(True)`` and a fixed thread count
make the float reductions repeat, so the same data, config and machine give bit-identical weights.
A different thread count or CPU changes the bits: the kernels then sum in another order. With
``kernels="portable"`` (kernels.py) the CPU no longer chooses the kernels, and the same data and
config give the same weights on any x86-64 CPU.

Crops: the networks are fully convolutional, so they train on ``crop_hw`` crops of the frame at
network size and run on the whole frame. A crop costs a fraction of a frame, which buys the larger
input sizes that far (few-pixel) drones need within the CPU budget. ``object_crop_p`` of the crops
of frames with a drone are placed so that a drone centre lies inside; the rest are uniform (they
supply the background negatives). Boxes are clipped to the crop; a box whose centre falls outside
is dropped from that crop, unless ``keep_cut_boxes``: then a drone cut by the crop edge stays a
clipped box, as the data annotate prey cut by the frame edge.
With ``whole_box`` an object crop holds the drone's whole box when it fits, and with scale jitter
(``scale_p``, ``scale_min``) a crop may be cut larger and downscaled with the inference's area
filter; a box too large for the crop is always shrunk that way, so no size target is learnt from a
box that the crop clipped. Both default to off (the old behaviour and random draws).

Hard negatives (``hard_negative_p`` > 0): every ``mine_every`` epochs from epoch ``mine_every``, the
model in eval mode scans every whole training frame and keeps, per frame, the centres of up to
``mine_per_frame`` detections with score >= ``mine_min_score`` that overlap no drone box (IoU < 0.1):
its current false alarms. A crop that is not an object crop is then centred (with jitter) on one of
its frame's mined spots with probability ``hard_negative_p``. The detector's weakness is background
texture that looks like a drone at one fixed spot of a frame; uniform crops meet such a spot
rarely, mined crops every time. Off by default (the random draws of the other recipes unchanged).

Resuming (``resume``): at every epoch end the whole training state (weights, optimizer moments,
both random generators, the mined spots, the history) is written atomically to a state file, so an
interrupted or paused run (``stop``) continues from its last finished epoch to the same weights,
bit for bit, as a run without a break. The state is resumed only under the same key (variant,
config, data fingerprint and, on the native kernels, the machine), otherwise the run starts over.

Augmentation, drawn per sample from the seeded generator: horizontal flip (p = 0.5) and a
brightness / contrast jitter (x' = c (x - m) + m + b, c in [0.75, 1.25], b in [-20, 20] levels),
which widens the simulator's lighting range. Scale variety comes from the simulator's varied prey
distances (log-uniform 1.5-40 m) and the optional scale jitter.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from tqdm import tqdm

from pymodel.atomic import atomic_output
from pymodel.cnn.boxes import decode, detection_loss, encode_targets, iou_cxcywh
from pymodel.cnn.detector import MEAN, STD
from pymodel.cnn.kernels import use as use_kernels
from pymodel.cnn.metrics import (
    average_precision,
    by_frame_edge,
    by_prey_size,
    by_top1_score,
    reachable_recall,
    top1_stats,
)
from pymodel.cnn.models import STRIDE, VARIANTS, build_model
from pymodel.errors import InputError


@dataclass(frozen=True)
class TrainConfig:
    """Training settings; every field is recorded in the checkpoint and the model card."""

    epochs: int = 12
    batch_size: int = 16
    lr: float = 3e-3
    weight_decay: float = 1e-4
    warmup_frac: float = 0.05
    seed: int = 0
    threads: int = 1  # one thread: reproducible sums, and no OpenMP spin-waits on a shared machine
    flip_p: float = 0.5
    contrast: float = 0.25
    brightness: float = 20.0
    crop_hw: tuple[int, int] | None = (128, 160)  # train on crops of the network-size frame (None: whole)
    object_crop_p: float = 0.7  # share of crops placed to contain a drone centre (when the frame has one)
    whole_box: bool = False  # object crops hold the whole box when it fits (no clipped size targets)
    scale_p: float = 0.0  # share of crops cut larger and downscaled (scale jitter) ...
    scale_min: float = 1.0  # ... by a factor log-uniform in [scale_min, 1]; also shrinks boxes too big to fit
    giou_weight: float = 0.0  # weight of the GIoU term of the loss (0: CenterNet L1 terms only)
    keep_cut_boxes: bool = False  # a drone cut by the crop edge stays a (clipped) box even if centred outside
    hard_negative_p: float = 0.0  # share of background crops centred on a mined false alarm (0: off)
    mine_every: int = 10  # epochs between two mining scans of the training frames
    mine_per_frame: int = 3  # false alarms kept per frame
    mine_min_score: float = 0.05  # a detection below this score is not worth a crop
    # cells around a box's centre cell that learn its box (boxes.py): 0 the centre cell only, 1 the 3 x 3
    reg_radius: int = 0
    # the CPU kernels (kernels.py): "native" the machine's own; "portable" the same sums on any x86-64
    # CPU, 2-4x slower, and only in a process that has run no torch operation before
    kernels: str = "native"


@dataclass(frozen=True)
class Resume:
    """Where ``train_model`` keeps its state at every epoch end, and the key that state must carry
    to be resumed (what it was trained on: a state of other settings is not continued)."""

    path: Path
    key: str


class TrainingPaused(Exception):
    """``stop`` ended a training at an epoch end; its state is in the ``Resume`` file."""

    def __init__(self, variant: str, epochs_done: int, epochs: int, path: Path):
        self.variant, self.epochs_done, self.epochs, self.path = variant, epochs_done, epochs, path
        super().__init__(f"{variant} paused after epoch {epochs_done} of {epochs} (state in {path})")

    def __reduce__(self):  # to cross the process pool of train_all
        return TrainingPaused, (self.variant, self.epochs_done, self.epochs, self.path)


def _save_state(resume: Resume, epoch: int, step: int, model: torch.nn.Module, opt: torch.optim.Optimizer,
                rng: np.random.Generator, spots: list[np.ndarray] | None, history: dict[str, Any],
                seconds: float) -> None:
    with atomic_output(resume.path) as tmp:
        torch.save({"format": 1, "key": resume.key, "epoch": epoch, "step": step,
                    "model": model.state_dict(), "opt": opt.state_dict(), "rng": rng.bit_generator.state,
                    "torch_rng": torch.get_rng_state(),
                    "spots": None if spots is None else [torch.from_numpy(p) for p in spots],
                    "history": history, "seconds": seconds}, tmp)


def _load_state(resume: Resume) -> dict[str, Any] | None:
    """The saved state if it exists and carries ``resume.key``; None (start over) otherwise."""
    if not resume.path.is_file():
        return None
    try:
        st = torch.load(resume.path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a corrupt or foreign file
        raise InputError(str(resume.path), "", f"not a readable training state ({exc}); delete it to start "
                                               "the training over") from exc
    if not isinstance(st, dict) or st.get("format") != 1 or "key" not in st:
        raise InputError(str(resume.path), "format", "not a training state of pymodel.cnn.train; delete it to "
                                                     "start the training over")
    if st["key"] != resume.key:
        print(f"{resume.path}: a training state of other settings, data or machine; training starts over",
              flush=True)
        return None
    return st


def seed_everything(seed: int, threads: int, kernels: str = "native") -> None:
    use_kernels(kernels)  # first: the portable kernels must be set before any torch operation
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)
    torch.set_num_threads(threads)


def crop_offset(hw: tuple[int, int], crop: tuple[int, int], boxes: np.ndarray, rng: np.random.Generator,
                object_p: float, whole_box: bool = False, spots: np.ndarray | None = None,
                spot_p: float = 0.0) -> tuple[int, int]:
    """Top-left ``(y0, x0)`` of a crop: around a random drone centre with probability ``object_p``.

    With ``whole_box`` the crop holds that drone's whole box when it fits (else its centre only).
    A crop that is not an object crop holds one of ``spots`` (``(k, 2)`` mined false-alarm centres
    ``(x, y)``) with probability ``spot_p``, at least 8 px inside its border.
    """
    (h, w), (ch, cw) = hw, crop
    if len(boxes) and rng.random() < object_p:
        cx, cy, bw, bh = boxes[int(rng.integers(len(boxes)))][:4]
        if whole_box:
            x_lo, x_hi = max(0.0, cx + bw / 2 - cw), min(float(w - cw), cx - bw / 2)
            y_lo, y_hi = max(0.0, cy + bh / 2 - ch), min(float(h - ch), cy - bh / 2)
            if x_lo <= x_hi and y_lo <= y_hi:
                return int(rng.uniform(y_lo, y_hi)), int(rng.uniform(x_lo, x_hi))
        m = 4.0  # keep the centre at least 4 px inside the crop
        x_lo, x_hi = max(0.0, cx - cw + m), min(float(w - cw), cx - m)
        y_lo, y_hi = max(0.0, cy - ch + m), min(float(h - ch), cy - m)
        if x_lo <= x_hi and y_lo <= y_hi:
            return int(rng.uniform(y_lo, y_hi)), int(rng.uniform(x_lo, x_hi))
    if spots is not None and len(spots) and rng.random() < spot_p:
        sx, sy = spots[int(rng.integers(len(spots)))]
        m = 8.0
        x0 = min(max(rng.uniform(sx - cw + m, sx - m), 0.0), float(w - cw))
        y0 = min(max(rng.uniform(sy - ch + m, sy - m), 0.0), float(h - ch))
        return int(y0), int(x0)
    return int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))


def crop_boxes(boxes: np.ndarray, y0: int, x0: int, crop: tuple[int, int], keep_cut: bool = False) -> np.ndarray:
    """Boxes ``(cx, cy, w, h)`` moved into a crop and clipped to it.

    A box centred outside the crop is dropped, unless ``keep_cut``: then every box with at least one
    pixel inside the crop is kept, clipped. That is how the data annotate a drone cut by the frame
    edge (the box of its visible pixels); dropping it would teach that a cut drone is background.
    """
    ch, cw = crop
    if not len(boxes):
        return boxes.reshape(0, 4)
    b = boxes.copy()
    b[:, 0] -= x0
    b[:, 1] -= y0
    xa = np.clip(b[:, 0] - b[:, 2] / 2, 0, cw)
    xb = np.clip(b[:, 0] + b[:, 2] / 2, 0, cw)
    ya = np.clip(b[:, 1] - b[:, 3] / 2, 0, ch)
    yb = np.clip(b[:, 1] + b[:, 3] / 2, 0, ch)
    if keep_cut:
        keep = (xb - xa >= 1) & (yb - ya >= 1)
    else:
        keep = (b[:, 0] >= 0) & (b[:, 0] < cw) & (b[:, 1] >= 0) & (b[:, 1] < ch)
    xa, xb, ya, yb = xa[keep], xb[keep], ya[keep], yb[keep]
    return np.stack([(xa + xb) / 2, (ya + yb) / 2, xb - xa, yb - ya], 1)


def source_size(hw: tuple[int, int], crop: tuple[int, int], boxes: np.ndarray, rng: np.random.Generator,
                cfg: TrainConfig) -> tuple[int, int]:
    """Size of the frame region cut for a crop: ``crop`` itself, or larger (downscaled to ``crop``
    afterwards) with probability ``scale_p``, or when a drone box is too big to fit the crop."""
    if cfg.scale_min >= 1.0:
        return crop
    s = math.exp(rng.uniform(math.log(cfg.scale_min), 0.0)) if rng.random() < cfg.scale_p else 1.0
    if len(boxes):
        need = max(float(boxes[:, 2].max()) / crop[1], float(boxes[:, 3].max()) / crop[0])
        s = min(s, 0.9 / need) if need > 0.9 else s
    s = max(s, cfg.scale_min, crop[0] / hw[0], crop[1] / hw[1])
    return min(hw[0], round(crop[0] / s)), min(hw[1], round(crop[1] / s))


def augment(batch: np.ndarray, boxes: list[np.ndarray], rng: np.random.Generator,
            cfg: TrainConfig, spots: list[np.ndarray] | None = None) -> tuple[np.ndarray, list[np.ndarray]]:
    """Crop, flip and photometric jitter of a uint8 ``(B, H, W, 3)`` batch; float32 images 0-255.

    ``spots[k]``: mined false-alarm centres of sample k, in the frame's pixels (hard negatives).
    """
    hw = batch.shape[1:3]
    crop = cfg.crop_hw or hw
    out = np.empty((len(batch), crop[0], crop[1], 3), np.float32)
    new_boxes = []
    for k in range(len(batch)):
        src = source_size(hw, crop, boxes[k], rng, cfg) if cfg.crop_hw else crop
        spot = None if spots is None else spots[k]
        y0, x0 = (crop_offset(hw, src, boxes[k], rng, cfg.object_crop_p, cfg.whole_box, spot, cfg.hard_negative_p)
                  if cfg.crop_hw else (0, 0))
        img = batch[k, y0:y0 + src[0], x0:x0 + src[1]]
        b = crop_boxes(boxes[k], y0, x0, src, cfg.keep_cut_boxes) if cfg.crop_hw else boxes[k].copy()
        if src != crop:  # scale jitter: the same area filter as inference's downscale
            img = cv2.resize(img, (crop[1], crop[0]), interpolation=cv2.INTER_AREA)
            b = b * np.array([crop[1] / src[1], crop[0] / src[0]] * 2)
        img = img.astype(np.float32)
        if rng.random() < cfg.flip_p:
            img = img[:, ::-1]
            b[:, 0] = crop[1] - b[:, 0]
        c = 1.0 + rng.uniform(-cfg.contrast, cfg.contrast)
        br = rng.uniform(-cfg.brightness, cfg.brightness)
        m = img.mean()
        out[k] = np.clip(c * (img - m) + m + br, 0.0, 255.0)
        new_boxes.append(b)
    return out, new_boxes


def to_tensor(images: np.ndarray) -> torch.Tensor:
    """Float or uint8 ``(B, H, W, 3)`` in 0-255 -> normalised ``(B, 3, H, W)`` (as ``detector.preprocess``)."""
    x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2).float()
    return (x / 255.0 - MEAN) / STD


def lr_at(step: int, total: int, cfg: TrainConfig) -> float:
    """Linear warm-up then cosine decay to zero."""
    warm = max(1, int(cfg.warmup_frac * total))
    if step < warm:
        return cfg.lr * (step + 1) / warm
    return cfg.lr * 0.5 * (1 + math.cos(math.pi * (step - warm) / max(1, total - warm)))


def mine_false_alarms(model: torch.nn.Module, images: np.ndarray, boxes: list[np.ndarray],
                      cfg: TrainConfig) -> list[np.ndarray]:
    """Per frame, the ``(k, 2)`` centres of the model's strongest detections that hit no drone box.

    Runs the model in eval mode and leaves it in train mode (it is called between training epochs).
    """
    spots = []
    for d, g in zip(predict(model, images, cfg.mine_min_score), boxes, strict=True):
        if len(d) and len(g):
            d = d[iou_cxcywh(d, g).max(1) < 0.1]
        spots.append(d[:cfg.mine_per_frame, :2].copy())
    model.train()
    return spots


def train_model(variant: str, images: np.ndarray, boxes: list[np.ndarray], cfg: TrainConfig,
                progress: bool = True, resume: Resume | None = None,
                stop: Callable[[int], bool] | None = None) -> tuple[torch.nn.Module, dict[str, Any]]:
    """Train ``variant`` on images already at its input size with boxes in input pixels.

    Returns the model (in eval mode) and a history (loss per epoch, wall time, steps). With
    ``resume`` the state is saved at every epoch end and a saved state of the same key is continued;
    ``stop(epochs_done)``, asked after each saved epoch but the last, raises ``TrainingPaused`` when
    it returns True. The caller removes the state file once it has kept the weights.
    """
    spec = VARIANTS[variant]
    if images.shape[1:3] != spec.input_hw:
        raise ValueError(f"images are {images.shape[1:3]}, {variant} expects {spec.input_hw}")
    seed_everything(cfg.seed, cfg.threads, cfg.kernels)
    rng = np.random.default_rng(cfg.seed)
    model = build_model(variant, cfg.reg_radius)
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    n = len(images)
    per_epoch = n // cfg.batch_size  # the last partial batch is left out (BN dislikes tiny batches)
    if per_epoch == 0:
        raise ValueError(f"{n} images are fewer than one batch of {cfg.batch_size}")
    total = per_epoch * cfg.epochs
    crop = cfg.crop_hw or spec.input_hw
    if crop[0] > spec.input_hw[0] or crop[1] > spec.input_hw[1] or crop[0] % 16 or crop[1] % 16:
        raise ValueError(f"crop {crop} must be multiples of 16 within the input {spec.input_hw}")
    grid = (crop[0] // STRIDE, crop[1] // STRIDE)
    history: dict[str, Any] = {"epoch_loss": [], "steps": total, "images_seen": total * cfg.batch_size}
    t0 = time.perf_counter()
    step, first_epoch, seconds_before = 0, 0, 0.0
    spots: list[np.ndarray] | None = None
    saved = _load_state(resume) if resume is not None else None
    if saved is not None:
        model.load_state_dict(saved["model"])
        opt.load_state_dict(saved["opt"])
        rng.bit_generator.state = saved["rng"]
        torch.set_rng_state(saved["torch_rng"])
        spots = None if saved["spots"] is None else [t.numpy() for t in saved["spots"]]
        history, step, first_epoch, seconds_before = saved["history"], saved["step"], saved["epoch"], saved["seconds"]
        print(f"train {variant}: resuming after epoch {first_epoch} of {cfg.epochs} ({resume.path})", flush=True)
    bar = tqdm(total=total, initial=step, desc=f"train {variant}", unit="step", disable=not progress)
    for epoch in range(first_epoch, cfg.epochs):
        if cfg.hard_negative_p > 0 and epoch > 0 and epoch % cfg.mine_every == 0:
            bar.set_description(f"train {variant} (mining)")
            spots = mine_false_alarms(model, images, boxes, cfg)
            history.setdefault("mined_per_frame", []).append(float(np.mean([len(p) for p in spots])))
            bar.set_description(f"train {variant}")
        order = rng.permutation(n)
        losses = []
        for bi in range(per_epoch):
            idx = order[bi * cfg.batch_size:(bi + 1) * cfg.batch_size]
            imgs, bxs = augment(images[idx], [boxes[i] for i in idx], rng, cfg,
                                None if spots is None else [spots[i] for i in idx])
            heat, reg, mask = encode_targets(bxs, grid, STRIDE, cfg.reg_radius)
            for g in opt.param_groups:
                g["lr"] = lr_at(step, total, cfg)
            out = model(to_tensor(imgs))
            loss, parts = detection_loss(out, heat, reg, mask, cfg.giou_weight, cfg.reg_radius)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            losses.append(float(loss.detach()))
            step += 1
            bar.update(1)
            bar.set_postfix(loss=f"{np.mean(losses[-20:]):.3f}", **{k: f"{v:.2f}" for k, v in parts.items()})
        history["epoch_loss"].append(float(np.mean(losses)))
        if resume is not None:
            _save_state(resume, epoch + 1, step, model, opt, rng, spots, history,
                        seconds_before + time.perf_counter() - t0)
            if stop is not None and epoch + 1 < cfg.epochs and stop(epoch + 1):
                bar.close()
                raise TrainingPaused(variant, epoch + 1, cfg.epochs, resume.path)
    bar.close()
    history["train_seconds"] = seconds_before + time.perf_counter() - t0
    history["config"] = asdict(cfg)
    return model.eval(), history


@torch.inference_mode()
def predict(model: torch.nn.Module, images: np.ndarray, min_score: float = 0.01,
            batch_size: int = 16) -> list[np.ndarray]:
    """Detections ``(k, 5)`` in input pixels for images already at the network input size (a model
    of ``build_model``, which carries its ``reg_radius``)."""
    model.eval()
    dets: list[np.ndarray] = []
    for s in range(0, len(images), batch_size):
        dets.extend(decode(model(to_tensor(images[s:s + batch_size])), STRIDE, min_score, reg_radius=model.reg_radius))
    return dets


def evaluate(model: torch.nn.Module, images: np.ndarray, boxes: list[np.ndarray],
             score_threshold: float = 0.15, by_size: bool = False, px_scale: float = 1.0,
             by_edge: bool = False, by_score: bool = False) -> dict[str, Any]:
    """AP50, its reachable recall, top-1 hit / miss / false-alarm rates on a set (boxes in input pixels).

    ``by_size`` adds the same per prey-size bin (``metrics.by_prey_size``; ``px_scale`` turns input
    pixels into the camera frame's, where the bins are defined) under ``"by_size"``; ``by_edge``
    adds them for prey cut by the frame edge and prey inside it (``metrics.by_frame_edge``);
    ``by_score`` adds how often the top box is right per score bin (``metrics.by_top1_score``).
    """
    dets = predict(model, images)
    st = top1_stats(boxes, dets, score_threshold)
    extra: dict[str, Any] = {"by_size": by_prey_size(boxes, dets, score_threshold, px_scale)} if by_size else {}
    if by_edge:
        extra["by_edge"] = by_frame_edge(boxes, dets, score_threshold, (images.shape[2], images.shape[1]), 1.0 / px_scale)
    if by_score:
        extra["by_score"] = by_top1_score(boxes, dets)
    return {
        "ap50": average_precision(boxes, dets, 0.5),
        "recall50": reachable_recall(boxes, dets, 0.5),  # AP50's ceiling (prey boxed at any score)
        "hit_rate": st.hit_rate,
        "miss_rate": st.miss_rate,
        "false_alarm_rate": st.false_alarm_rate,
        "n_frames": len(images),
        "n_with_prey": st.n_with_prey,
        **extra,
    }
