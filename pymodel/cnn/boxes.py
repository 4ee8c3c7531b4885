"""Box encoding (training targets) and decoding (head map -> scored boxes), IoU and NMS.

Head layout (see ``models.py``): per stride-8 cell, ``[obj, ox, oy, lw, lh]``. The centre of a box
is at ``((i + offset(ox)) * s, (j + offset(oy)) * s)`` for cell column i, row j and stride s, with
``offset(o) = (2 r + 1) sigmoid(o) - r`` for the regression radius r; its size is
``(exp(lw) * s, exp(lh) * s)``. The objectness is a CenterNet-style heat map: the cell that holds the
centre is the positive, its neighbours are down-weighted negatives (a Gaussian whose radius follows
the box size), which tolerates the one-cell ambiguity of small boxes.

The regression radius r says which cells learn the box: r = 0 (all shipped weights) the centre
cell only, as CenterNet does, so the offset stays inside its cell; r = 1 the 3 x 3 cells around
it, each with an offset that reaches the centre from there (-1 to 2 cells), as FCOS and YOLOv5
train several cells per box. When the score peaks on a neighbour of the centre cell, which
happens for drones cut by the frame edge, r = 0 decodes that neighbour's untrained box. A
checkpoint records its r (``TrainConfig.reg_radius``); decoding must use the same.

Boxes here are ``(cx, cy, w, h)`` in pixels of the network input unless a function says otherwise.
"""

from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F

LOG_SIZE_CLAMP = (-4.0, 6.0)  # exp(6) * 8 = 3227 px: wider than any frame; keeps exp() finite


def cell_offset(o: torch.Tensor, reg_radius: int) -> torch.Tensor:
    """Head offset logits -> the box centre's offset from its cell's corner, in cells."""
    return (2 * reg_radius + 1) * torch.sigmoid(o) - reg_radius


def encode_targets(
    boxes: list[np.ndarray], grid_hw: tuple[int, int], stride: int, reg_radius: int = 0
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Training targets for a batch.

    ``boxes[b]`` is a ``(k, 4)`` float array of ``(cx, cy, w, h)`` in input pixels (k may be 0).
    Returns ``heat (N, 1, gh, gw)`` (1 at centre cells, Gaussian falloff around them),
    ``reg (N, 4, gh, gw)`` (the offset as the sigmoid's target in [0, 1), and the log size in stride
    units, at the cells within ``reg_radius`` of a centre cell) and ``mask (N, 1, gh, gw)`` (1 where
    ``reg`` is defined). A cell near two boxes learns the one whose centre cell it is, else the one
    whose centre is nearer.
    """
    gh, gw = grid_hw
    n = len(boxes)
    heat = np.zeros((n, 1, gh, gw), np.float32)
    reg = np.zeros((n, 4, gh, gw), np.float32)
    mask = np.zeros((n, 1, gh, gw), np.float32)
    jj, ii = np.mgrid[0:gh, 0:gw]
    for b, bx in enumerate(boxes):
        claim = np.full((gh, gw), np.inf)  # per cell: the rank of the box it learns (lower wins)
        for cx, cy, w, h in np.asarray(bx, np.float64).reshape(-1, 4):
            gx, gy = cx / stride, cy / stride
            i, j = min(max(int(gx), 0), gw - 1), min(max(int(gy), 0), gh - 1)
            # Gaussian radius in cells: about a third of the box, at least 0.5 cell.
            sigma = max(0.5, 0.15 * min(w, h) / stride)
            g = np.exp(-((ii - i) ** 2 + (jj - j) ** 2) / (2 * sigma * sigma)).astype(np.float32)
            heat[b, 0] = np.maximum(heat[b, 0], g)
            heat[b, 0, j, i] = 1.0
            span = 2 * reg_radius + 1
            for jc in range(max(j - reg_radius, 0), min(j + reg_radius + 1, gh)):
                for ic in range(max(i - reg_radius, 0), min(i + reg_radius + 1, gw)):
                    # distance to the box centre, plus 3 (more than any in the 3 x 3) off the centre cell
                    rank = np.hypot(gx - ic - 0.5, gy - jc - 0.5) + (0.0 if (ic, jc) == (i, j) else 3.0)
                    if rank >= claim[jc, ic]:
                        continue
                    claim[jc, ic] = rank
                    reg[b, :, jc, ic] = (
                        (gx - ic + reg_radius) / span,
                        (gy - jc + reg_radius) / span,
                        np.log(max(w, 1.0) / stride),
                        np.log(max(h, 1.0) / stride),
                    )
                    mask[b, 0, jc, ic] = 1.0
    return torch.from_numpy(heat), torch.from_numpy(reg), torch.from_numpy(mask)


def giou_loss(out: torch.Tensor, reg: torch.Tensor, mask: torch.Tensor, reg_radius: int = 0) -> torch.Tensor:
    """Sum over regression cells of ``1 - GIoU`` between the decoded and the target box (stride units).

    The L1 on log size treats a 10 % error alike on every box; AP50 counts IoU, which this term
    optimises directly (offset and size errors together).
    """
    m = mask[:, 0] > 0
    if not bool(m.any()):
        return out.sum() * 0.0
    span = 2 * reg_radius + 1
    po = cell_offset(out[:, 1:3], reg_radius).permute(0, 2, 3, 1)[m]
    ps = torch.exp(out[:, 3:5].clamp(*LOG_SIZE_CLAMP)).permute(0, 2, 3, 1)[m]
    to = (span * reg[:, 0:2] - reg_radius).permute(0, 2, 3, 1)[m]
    ts = torch.exp(reg[:, 2:4]).permute(0, 2, 3, 1)[m]
    p0, p1 = po - ps / 2, po + ps / 2
    t0, t1 = to - ts / 2, to + ts / 2
    inter = (torch.minimum(p1, t1) - torch.maximum(p0, t0)).clamp(min=0).prod(1)
    union = ps.prod(1) + ts.prod(1) - inter
    hull = (torch.maximum(p1, t1) - torch.minimum(p0, t0)).prod(1)
    giou = inter / union - (hull - union) / hull
    return (1 - giou).sum()


def detection_loss(
    out: torch.Tensor, heat: torch.Tensor, reg: torch.Tensor, mask: torch.Tensor, giou_weight: float = 0.0,
    reg_radius: int = 0,
) -> tuple[torch.Tensor, dict[str, float]]:
    """CenterNet loss: penalty-reduced focal loss on the heat map, L1 on offset (in cells) and log
    size, and (``giou_weight`` > 0) a GIoU term on the decoded box.

    The focal term is normalised by the number of objects (at least 1, so frames without a drone
    still teach the negatives), the box terms by the number of regression cells (the same with
    ``reg_radius`` 0).
    """
    logit = out[:, :1]
    p = torch.sigmoid(logit).clamp(1e-4, 1 - 1e-4)
    pos = heat.eq(1.0).float()
    neg_w = (1 - heat) ** 4
    pos_loss = -(torch.log(p) * (1 - p) ** 2 * pos).sum()
    neg_loss = -(torch.log(1 - p) * p**2 * neg_w * (1 - pos)).sum()
    focal = (pos_loss + neg_loss) / pos.sum().clamp(min=1.0)
    n_cells = mask.sum().clamp(min=1.0)
    off = torch.sigmoid(out[:, 1:3])
    l_off = (F.l1_loss(off, reg[:, 0:2], reduction="none") * mask).sum() * (2 * reg_radius + 1) / n_cells
    l_size = (F.l1_loss(out[:, 3:5], reg[:, 2:4], reduction="none") * mask).sum() / n_cells
    total = focal + l_off + l_size
    parts = {"focal": float(focal.detach()), "offset": float(l_off.detach()), "size": float(l_size.detach())}
    if giou_weight > 0:
        l_giou = giou_loss(out, reg, mask, reg_radius) / n_cells
        total = total + giou_weight * l_giou
        parts["giou"] = float(l_giou.detach())
    return total, parts


def decode(
    out: torch.Tensor, stride: int, min_score: float, top_k: int = 20, reg_radius: int = 0
) -> list[np.ndarray]:
    """Head map ``(N, 5, gh, gw)`` -> per image a ``(k, 5)`` array ``(cx, cy, w, h, score)``.

    Peaks are local maxima of the score (3 x 3 max-pool, the CenterNet "NMS"); at most ``top_k`` of
    them with score >= ``min_score`` are kept, then overlapping boxes are removed by IoU NMS.
    Rows are sorted by descending score (ties: lower cell index first, from the stable sort).
    """
    score = torch.sigmoid(out[:, 0])
    peak = F.max_pool2d(score[:, None], 3, 1, 1)[:, 0]
    score = torch.where(score == peak, score, torch.zeros_like(score))
    n, gh, gw = score.shape
    flat = score.reshape(n, -1)
    k = min(top_k, flat.shape[1])
    results = []
    for b in range(n):
        s, idx = torch.sort(flat[b], descending=True, stable=True)
        s, idx = s[:k], idx[:k]
        keep = s >= min_score
        s, idx = s[keep], idx[keep]
        j, i = idx // gw, idx % gw
        cell = out[b, :, j, i]  # (5, k)
        cx = (i.to(out.dtype) + cell_offset(cell[1], reg_radius)) * stride
        cy = (j.to(out.dtype) + cell_offset(cell[2], reg_radius)) * stride
        w = torch.exp(cell[3].clamp(*LOG_SIZE_CLAMP)) * stride
        h = torch.exp(cell[4].clamp(*LOG_SIZE_CLAMP)) * stride
        det = torch.stack([cx, cy, w, h, s], 1).numpy().astype(np.float64)
        results.append(nms(det, 0.5))
    return results


def iou_cxcywh(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU matrix between ``(n, >=4)`` and ``(m, >=4)`` arrays of ``(cx, cy, w, h)`` boxes."""
    a = np.atleast_2d(np.asarray(a, np.float64))[:, :4]
    b = np.atleast_2d(np.asarray(b, np.float64))[:, :4]
    ax0, ay0, ax1, ay1 = a[:, 0] - a[:, 2] / 2, a[:, 1] - a[:, 3] / 2, a[:, 0] + a[:, 2] / 2, a[:, 1] + a[:, 3] / 2
    bx0, by0, bx1, by1 = b[:, 0] - b[:, 2] / 2, b[:, 1] - b[:, 3] / 2, b[:, 0] + b[:, 2] / 2, b[:, 1] + b[:, 3] / 2
    iw = np.clip(np.minimum(ax1[:, None], bx1[None]) - np.maximum(ax0[:, None], bx0[None]), 0, None)
    ih = np.clip(np.minimum(ay1[:, None], by1[None]) - np.maximum(ay0[:, None], by0[None]), 0, None)
    inter = iw * ih
    union = (a[:, 2] * a[:, 3])[:, None] + (b[:, 2] * b[:, 3])[None] - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def nms(det: np.ndarray, iou_threshold: float) -> np.ndarray:
    """Greedy IoU non-maximum suppression of score-sorted ``(k, 5)`` detections."""
    if len(det) < 2:
        return det
    iou = iou_cxcywh(det, det)
    keep: list[int] = []
    suppressed = np.zeros(len(det), bool)
    for r in range(len(det)):
        if suppressed[r]:
            continue
        keep.append(r)
        suppressed |= iou[r] > iou_threshold
    return det[keep]
