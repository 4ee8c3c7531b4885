"""Solid obstacles as world axis-aligned boxes, which the prey steers around.

The scene's static geoms (buildings, tree trunks and crowns, racks, crates, cars) are taken as the
axis-aligned boxes that bound them (``SceneRenderer.static_boxes``): exact for the unrotated
buildings and racks, conservative for rotated boxes, cylinders and ellipsoids. Planes (ground, hall
walls) are not obstacles: the flight box (``SceneInfo.bounds``) keeps drones inside those.

Pure numpy; every query is one vectorised pass over the boxes (a few hundred per scene).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Obstacles:
    lo: np.ndarray  # (N, 3) world minimum corner, metres
    hi: np.ndarray  # (N, 3) world maximum corner

    def __post_init__(self) -> None:
        if self.lo.shape != self.hi.shape or self.lo.ndim != 2 or self.lo.shape[1] != 3:
            raise ValueError(f"obstacle corners must both be (N, 3), got {self.lo.shape} and {self.hi.shape}")

    @staticmethod
    def none() -> Obstacles:
        return Obstacles(np.zeros((0, 3)), np.zeros((0, 3)))

    def __len__(self) -> int:
        return int(self.lo.shape[0])

    def inflated(self, margin_m: float) -> Obstacles:
        """The boxes grown by ``margin_m`` on every side (a clearance around a drone's centre)."""
        return Obstacles(self.lo - margin_m, self.hi + margin_m)

    def containing(self, p: np.ndarray) -> np.ndarray:
        """Indices of the boxes that contain point ``p`` (boundary included)."""
        p = np.asarray(p, float)
        return np.flatnonzero(np.all((self.lo <= p) & (p <= self.hi), axis=1))

    def first_hit(self, p: np.ndarray, d: np.ndarray, length: float) -> tuple[int, int, float] | None:
        """The first box face the segment ``p + s d``, 0 <= s <= length (d a unit vector), enters
        from outside: (box index, axis of the face's normal, s), or None. Slab method; boxes that
        already contain ``p`` are ignored (``containing`` finds those)."""
        if len(self) == 0:
            return None
        p, d = np.asarray(p, float), np.asarray(d, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            t0 = (self.lo - p) / d
            t1 = (self.hi - p) / d
        # a zero direction component: inside that slab for every s, or for none
        flat = d == 0.0
        in_slab = (self.lo <= p) & (p <= self.hi)
        near = np.where(flat, np.where(in_slab, -np.inf, np.inf), np.minimum(t0, t1))
        far = np.where(flat, np.where(in_slab, np.inf, -np.inf), np.maximum(t0, t1))
        s_in = near.max(axis=1)
        s_out = far.min(axis=1)
        hit = (s_in <= s_out) & (s_in > 0.0) & (s_in <= length)
        if not hit.any():
            return None
        k = int(np.flatnonzero(hit)[np.argmin(s_in[hit])])
        return k, int(np.argmax(near[k])), float(s_in[k])
