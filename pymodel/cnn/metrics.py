"""Detection metrics on a set of frames: AP50 and the recall it can reach, top-1 hit rate,
false-alarm rate, and these by prey size, frame edge and score.

All functions take per-frame lists: ``gts[f]`` a ``(g, 4)`` array of ground-truth ``(cx, cy, w, h)``
(g may be 0: no prey in view) and ``dets[f]`` a ``(k, 5)`` array ``(cx, cy, w, h, score)`` sorted by
descending score, both in the same pixel frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pymodel.cnn.boxes import iou_cxcywh

# Box sizes and edges are compared after this rounding: boxes scaled to a downscaled input and back
# pick up float noise (a 6 px side becomes 5.999..., a box 1 px from the border 0.7000000000000002
# px against a 0.7 px margin) that would move them across a bin edge or the border margin.
PX_DECIMALS = 6


def _ranked_matches(gts: list[np.ndarray], dets: list[np.ndarray],
                    iou_threshold: float) -> tuple[np.ndarray, int]:
    """Whether each detection is a true positive, all frames' detections ranked by score, and the
    number of ground-truth boxes. Within a frame, detections in score order each take the not yet
    matched ground-truth box they overlap best, if by IoU >= ``iou_threshold``."""
    n_gt = sum(len(g) for g in gts)
    scores, tp = [], []
    for g, d in zip(gts, dets, strict=True):
        d = np.asarray(d, np.float64).reshape(-1, 5)
        g = np.asarray(g, np.float64).reshape(-1, 4)
        matched = np.zeros(len(g), bool)
        iou = iou_cxcywh(d, g) if len(g) and len(d) else np.zeros((len(d), len(g)))
        for r in np.argsort(-d[:, 4], kind="stable"):
            hit = False
            if len(g):
                cand = np.where(~matched, iou[r], -1.0)
                best = int(np.argmax(cand))
                if cand[best] >= iou_threshold:
                    matched[best] = True
                    hit = True
            scores.append(d[r, 4])
            tp.append(hit)
    order = np.argsort(-np.asarray(scores, np.float64), kind="stable")
    return np.asarray(tp, bool)[order], n_gt


def average_precision(gts: list[np.ndarray], dets: list[np.ndarray], iou_threshold: float = 0.5) -> float:
    """Average precision (PASCAL VOC 2010+ / COCO-style all-point interpolation) at one IoU.

    Detections of all frames are ranked by score; each is a true positive if it overlaps a not yet
    matched ground-truth box of its frame by IoU >= ``iou_threshold`` (greedy, best IoU first), else
    a false positive. AP is the area under the precision-recall curve after making precision
    monotonically non-increasing. With no ground truth at all AP is undefined: returns nan.
    """
    tp, n_gt = _ranked_matches(gts, dets, iou_threshold)
    if n_gt == 0:
        return float("nan")
    if not len(tp):
        return 0.0
    tp_arr = tp.astype(np.float64)
    ctp, cfp = np.cumsum(tp_arr), np.cumsum(1 - tp_arr)
    recall = ctp / n_gt
    precision = ctp / (ctp + cfp)
    # all-point interpolation: envelope of precision, integrated over recall steps
    mrec = np.concatenate([[0.0], recall, [recall[-1]]])
    mpre = np.concatenate([[1.0], precision, [0.0]])
    mpre = np.maximum.accumulate(mpre[::-1])[::-1]
    steps = np.where(mrec[1:] != mrec[:-1])[0]
    return float(np.sum((mrec[steps + 1] - mrec[steps]) * mpre[steps + 1]))


def reachable_recall(gts: list[np.ndarray], dets: list[np.ndarray], iou_threshold: float = 0.5) -> float:
    """The recall at the end of AP's ranking: the share of ground-truth boxes that some detection
    matches by IoU >= ``iou_threshold`` at any score. AP cannot exceed it, so it separates what
    better ranking (fewer false alarms above the prey) could win from what needs better boxes."""
    tp, n_gt = _ranked_matches(gts, dets, iou_threshold)
    return float(tp.sum() / n_gt) if n_gt else float("nan")


@dataclass(frozen=True)
class Top1Stats:
    """What the fusion sees: only the top box with score > threshold is used.

    ``hit_rate``: frames with a prey whose top-1 box centre lies inside a ground-truth box, over all
    frames with a prey. ``miss_rate``: frames with a prey and no box above the threshold.
    ``false_alarm_rate``: frames without a prey that still produce a box above the threshold
    (nan when the set has no such frame).
    """

    hit_rate: float
    miss_rate: float
    false_alarm_rate: float
    n_with_prey: int
    n_without_prey: int


def _centre_in_a_box(det: np.ndarray, gts: np.ndarray) -> bool:
    """Whether the centre of ``det`` (cx, cy, ...) lies inside one of the (k, 4) cxcywh boxes."""
    return bool(np.any((np.abs(det[0] - gts[:, 0]) <= gts[:, 2] / 2) & (np.abs(det[1] - gts[:, 1]) <= gts[:, 3] / 2)))


def top1_stats(gts: list[np.ndarray], dets: list[np.ndarray], score_threshold: float) -> Top1Stats:
    hits = misses = alarms = n_pos = n_neg = 0
    for g, d in zip(gts, dets, strict=True):
        g = np.asarray(g, np.float64).reshape(-1, 4)
        d = np.asarray(d, np.float64).reshape(-1, 5)
        d = d[d[:, 4] > score_threshold]
        if len(g) == 0:
            n_neg += 1
            alarms += int(len(d) > 0)
            continue
        n_pos += 1
        if len(d) == 0:
            misses += 1
            continue
        hits += int(_centre_in_a_box(d[int(np.argmax(d[:, 4]))], g))
    return Top1Stats(
        hit_rate=hits / n_pos if n_pos else float("nan"),
        miss_rate=misses / n_pos if n_pos else float("nan"),
        false_alarm_rate=alarms / n_neg if n_neg else float("nan"),
        n_with_prey=n_pos,
        n_without_prey=n_neg,
    )


SIZE_BIN_EDGES_PX = (0.0, 6.0, 15.0, 40.0, float("inf"))  # short side of the prey box, 640 x 480 pixels


def _subset_scores(gts: list[np.ndarray], dets: list[np.ndarray], idx: list[int],
                   score_threshold: float) -> dict:
    """Frame count, AP50, reachable recall and top-1 hit rate over the frames ``idx`` (NaN for an
    empty subset)."""
    g = [gts[i] for i in idx]
    d = [dets[i] for i in idx]
    return {"n_frames": len(idx),
            "ap50": average_precision(g, d, 0.5) if idx else float("nan"),
            "recall50": reachable_recall(g, d, 0.5) if idx else float("nan"),
            "hit_rate": top1_stats(g, d, score_threshold).hit_rate if idx else float("nan")}


def by_prey_size(gts: list[np.ndarray], dets: list[np.ndarray], score_threshold: float,
                 px_scale: float = 1.0, edges: tuple[float, ...] = SIZE_BIN_EDGES_PX) -> list[dict]:
    """AP50 and top-1 hit rate over the frames whose prey box falls in each short-side bin.

    A frame goes to the bin of its largest ground-truth box's short side times ``px_scale`` (to
    express input pixels in 640 x 480 pixels). Frames without a prey are left out, so a bin's AP50
    shows how well prey of that size is found and boxed, not the false alarms on empty frames
    (those count in the whole-set AP50).
    """
    shorts = [round(float(np.min(np.asarray(g, np.float64).reshape(-1, 4)[:, 2:4], axis=1).max()) * px_scale,
                    PX_DECIMALS)
              if len(g) else None for g in gts]
    return [{"short_side_px": [lo, hi if np.isfinite(hi) else None],  # None: no upper edge (JSON has no inf)
             **_subset_scores(gts, dets, [i for i, s in enumerate(shorts) if s is not None and lo <= s < hi],
                              score_threshold)}
            for lo, hi in zip(edges[:-1], edges[1:])]


def by_frame_edge(gts: list[np.ndarray], dets: list[np.ndarray], score_threshold: float,
                  frame_wh: tuple[float, float], margin_px: float = 1.0) -> list[dict]:
    """AP50 and top-1 hit rate over the frames whose prey is cut by the frame edge, and the rest.

    A frame is "cut" when one of its ground-truth boxes reaches within ``margin_px`` of the frame
    border (``frame_wh`` in the boxes' pixels): the box then holds only the prey's visible part,
    which a detector must box without seeing the whole drone. Frames without a prey are left out.
    """
    w, h = frame_wh

    lo, hi_x, hi_y = (round(v, PX_DECIMALS) for v in (margin_px, w - margin_px, h - margin_px))

    def cut(g: np.ndarray) -> bool:
        b = np.asarray(g, np.float64).reshape(-1, 4)
        x0, x1 = np.round(b[:, 0] - b[:, 2] / 2, PX_DECIMALS), np.round(b[:, 0] + b[:, 2] / 2, PX_DECIMALS)
        y0, y1 = np.round(b[:, 1] - b[:, 3] / 2, PX_DECIMALS), np.round(b[:, 1] + b[:, 3] / 2, PX_DECIMALS)
        return bool(np.any((x0 <= lo) | (x1 >= hi_x) | (y0 <= lo) | (y1 >= hi_y)))

    return [{"prey": where, **_subset_scores(gts, dets, [i for i, g in enumerate(gts) if len(g) and cut(g) == want],
                                              score_threshold)}
            for where, want in (("frame edge", True), ("inside", False))]


SCORE_BIN_EDGES = (0.0, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)


def by_top1_score(gts: list[np.ndarray], dets: list[np.ndarray],
                  edges: tuple[float, ...] = SCORE_BIN_EDGES) -> list[dict]:
    """How often the top box is right, per bin of its score: the calibration a consumer of top-1
    boxes (the fusion's threshold, the pursuit's track acquisition) reads its thresholds from.

    Every frame with a box goes to the bin [lo, hi) of its top box's score (the last bin includes
    1.0); the box is right when its centre lies inside a ground-truth box, so a top box on a frame
    without a prey is wrong. ``precision`` is NaN for an empty bin.
    """
    tops = []  # (score, right, frame has a prey) of each frame's top box
    for g, d in zip(gts, dets, strict=True):
        g = np.asarray(g, np.float64).reshape(-1, 4)
        d = np.asarray(d, np.float64).reshape(-1, 5)
        if len(d) == 0:
            continue
        top = d[int(np.argmax(d[:, 4]))]
        tops.append((float(top[4]), _centre_in_a_box(top, g), len(g) > 0))
    rows = []
    for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        last = i == len(edges) - 2
        sel = [t for t in tops if lo <= t[0] < hi or (last and t[0] == hi)]
        rows.append({"score": [lo, hi], "n_frames": len(sel), "n_with_prey": sum(t[2] for t in sel),
                     "precision": sum(t[1] for t in sel) / len(sel) if sel else float("nan")})
    return rows
