"""Accuracy of per-epoch position outputs against the ground truth (algorithm.md section 5).

A hit is a valid output within the 100 x 100 px window centred on the ground truth
(|dx| <= 50 and |dy| <= 50). Rates are over the epochs in which the prey is in view, except the
chase hit rate, which is over every epoch: an epoch with the prey out of view is a miss, so a
pursuit that loses the prey is charged for it (the in-view rate alone does not see that).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

HIT_HALF_WINDOW_PX = 50


@dataclass(frozen=True)
class Track:
    """A method's output at every epoch end: valid flag and pixel position."""

    valid: np.ndarray  # bool (n,)
    x: np.ndarray  # float (n,)
    y: np.ndarray


def hits(track: Track, truth_xy: np.ndarray) -> np.ndarray:
    dx = np.abs(track.x - truth_xy[:, 0])
    dy = np.abs(track.y - truth_xy[:, 1])
    return track.valid & (dx <= HIT_HALF_WINDOW_PX) & (dy <= HIT_HALF_WINDOW_PX)


def summarize(track: Track, truth_xy: np.ndarray, in_view: np.ndarray) -> dict[str, float]:
    """Hit rate, valid rate and median error over the in-view epochs (NaN when there are none), and
    the chase hit rate: in-view hits over all epochs (NaN only for a run without epochs)."""
    sel = np.asarray(in_view, bool)
    n = int(sel.sum())
    all_hits = hits(track, truth_xy) & sel
    chase = float(all_hits.mean()) if sel.size else float("nan")
    if n == 0:
        return {"hit_rate": float("nan"), "valid_rate": float("nan"), "median_err_px": float("nan"),
                "chase_hit_rate": chase}
    h = all_hits[sel]
    err = np.hypot(track.x - truth_xy[:, 0], track.y - truth_xy[:, 1])[sel & track.valid]
    return {
        "chase_hit_rate": chase,
        "hit_rate": float(h.mean()),
        "valid_rate": float(track.valid[sel].mean()),
        "median_err_px": float(np.median(err)) if err.size else float("nan"),
    }


def held(t_out: np.ndarray, valid: np.ndarray, x: np.ndarray, y: np.ndarray, t_query: np.ndarray) -> Track:
    """At each query time, the latest output available by then (not valid before the first one)."""
    n = t_query.size
    if t_out.size == 0:
        return Track(np.zeros(n, bool), np.zeros(n), np.zeros(n))
    order = np.argsort(t_out, kind="stable")
    t_out, valid, x, y = t_out[order], np.asarray(valid, bool)[order], x[order], y[order]
    idx = np.searchsorted(t_out, t_query, side="right") - 1
    i = np.clip(idx, 0, None)
    v = (idx >= 0) & valid[i]
    return Track(v, np.where(v, x[i], 0.0), np.where(v, y[i], 0.0))
