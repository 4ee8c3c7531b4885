"""Target track of the pursuit: which fused positions may steer the predator.

The fusion reports a position in nearly every epoch: the CNN's top box above the authors' 0.15
score, or an SNN position. At that threshold most frames without the prey still give a box
(docs/cnn.md), so a pursuit that follows every fused position chases false alarms once the prey
has left the view, and never searches for it (the hall, urban and evasive chases of
docs/decisions/closed_loop.md ran off that way). The track keeps the target's bearing instead:

- a track starts only on a chain of `acquire_frames` CNN fixes of distinct frames, each within
  `coast_s` and the gate of the one before (the prey is where it was a frame ago; the false alarms
  of an empty view jump about the frame: docs/decisions/closed_loop.md), and each scored above
  `acquire_score` (a static false alarm passes the chain test; a weak box is more often one than
  the prey);
- while it runs, a fresh fused position (CNN or SNN) is accepted only inside the gate around the
  last accepted one: `gate_rad`, widened by `gate_growth_rps` per second between their images;
- a chain of CNN fixes outside the gate, built like an acquisition, switches the track to that
  object, unless a CNN fix of the tracked one scored above `acquire_score` intervenes (it resets
  the chain). With the box pick below the fusion gets the tracked object's box whenever one lies
  in the gate, so the frame's top box, when the fusion got another, links the chain too
  (`track_other_box`). In far-115 a track acquired on a false alarm lived the whole chase on weak
  boxes in its gate while the prey was the strong top box elsewhere (docs/decisions/closed_loop.md);
- boxes at or below `evidence_score` and SNN positions inside the gate steer the track but are no
  evidence that it is still on its object: when the newest image of an accepted box scored above
  `evidence_score` is older than `coast_s` the track is lost (the closed loop then steers by the
  last fused position, as the authors' pursuit does);
- while it runs, it also picks the CNN box the fusion receives (`pick_box`, a gated
  nearest-neighbour association): of the frame's boxes inside the gate, the one nearest to the
  last accepted fix, not the detector's top box. In the near-fast chase of seed 0 the top box lay
  on a persistent false alarm for up to a second at a time while the prey's box ranked below it
  (docs/decisions/closed_loop.md); the fusion, which takes one box, then moved to the false alarm, and so
  did the track after `acquire_frames` frames. Nearest, not best-scored: in near-fast-120 and -140
  a background false alarm 60-118 px from the far prey lay inside the gate, often better scored,
  and the track walked onto it. But a strong box (above `acquire_score`) in the gate goes before
  any weaker one, as ByteTrack associates high-score detections first: in near-fast-1 weak boxes
  beside the prey walked the last fix off it while the prey's strong box stayed in the gate;
- the pick may take a box scored down to `gate_score` (0.05), below the fusion's own 0.15
  (`fusion_box`; the closed loop lowers the fusion's threshold to it and holds 0.15 for every
  other box). The far prey often scores below 0.15 while a false alarm elsewhere outranks it
  (near-fast-158: a box on the prey above 0.05 in 99 % of the frames, above 0.15 in 50 %), as
  ByteTrack associates low-score detections with the tracks it already has.

Angles are world azimuths (+ left) taken with the gyro-integrated yaw at the fix's image, so the
predator's own turns do not move a world-fixed target out of the gate, and the pixel's elevation
(the pitch of the airframe is not compensated; the gate absorbs it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

# the version of the rules below, part of a sweep point's inputs with the gains (pymodel/app/sweep.py):
# raise it when a rule changes, so stored points of the old rules run again. 2: weak boxes and SNN
# positions keep no track alive and break no switch chain (2026-12-22); 3: the pick takes the
# nearest box inside the gate, not the best-scored (2026-12-22); 4: low-score boxes in the gate, evidence
# above 0.15, the top box the fusion did not get links a switch chain (2026-12-23); 5: the pick prefers
# a strong box in the gate to a nearer weak one (2026-12-23)
RULES_VERSION = 5


@dataclass(frozen=True)
class TrackGains:
    acquire_frames: int = 3
    # a chain (acquisition or switch) links only CNN fixes scored above this: where the top box of
    # googlenet_yolo becomes more often right than wrong on its held-out frames (`cnn eval
    # --by-score`, docs/cnn.md)
    acquire_score: float = 0.4
    gate_rad: float = 0.15  # 8.6 deg: 57 px at the centre of the 640 px view
    gate_growth_rps: float = 1.0
    coast_s: float = 0.5
    associate: bool = True  # pick the fusion's CNN box inside the gate (`pick_box`); False: the top box
    # a box above this inside a running track's gate may be picked although the fusion's own
    # threshold (0.15) rejects it elsewhere: the far prey often scores below 0.15 while a false alarm
    # elsewhere outranks it (near-fast-158, docs/decisions/closed_loop.md), as ByteTrack associates low-score
    # detections with existing tracks
    gate_score: float = 0.05
    # a box inside the gate scored above this keeps the track alive (acquisition and switches still
    # need acquire_score)
    evidence_score: float = 0.15


@dataclass(frozen=True)
class Fix:
    """A fresh fused position and what the predator knew of its image."""

    x: float
    y: float
    image_t_s: float  # when its image was taken (a CNN fix: the frame's time; an SNN fix: the epoch's)
    image_yaw_rad: float  # the predator's gyro-integrated yaw at that time
    score: float | None = None  # the CNN score of a CNN fix; None for an SNN position
    area_px: float = 0.0  # the CNN box area (0: none)


@dataclass(frozen=True)
class TrackState:
    active: bool = False
    fix: Fix | None = None  # the last accepted fix: what steers the pursuit
    area_px: float = 0.0  # box area of the last accepted CNN fix (the pursuit's distance proxy)
    confirmed_t_s: float = 0.0  # image time of the last accepted CNN fix scored above evidence_score
    candidate: Fix | None = None  # the last CNN fix of a chain outside the track (or with no track)
    candidate_frames: int = 0
    accepted: int = 0
    rejected: int = 0
    acquisitions: int = 0  # tracks started with no track
    switches: int = 0  # tracks moved to another object by a chain outside the gate
    losses: int = 0


def _angle_between(a: Fix, b: Fix, width: int, height: int, f_px: float) -> float:
    def az(f: Fix) -> float:
        return f.image_yaw_rad - math.atan2(f.x - (width - 1) / 2, f_px)

    def el(f: Fix) -> float:
        return math.atan2((height - 1) / 2 - f.y, f_px)

    d_az = (az(a) - az(b) + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(d_az, el(a) - el(b))


def _gate(g: TrackGains, a: Fix, b: Fix) -> float:
    return g.gate_rad + g.gate_growth_rps * abs(a.image_t_s - b.image_t_s)


def _strong(g: TrackGains, fix: Fix) -> bool:
    """A CNN fix scored above `acquire_score`: what starts, switches and breaks chains (an SNN fix is not)."""
    return fix.score is not None and fix.score > g.acquire_score


def _in_gate(g: TrackGains, s: TrackState, fix: Fix, width: int, height: int, f_px: float) -> bool:
    """Whether `fix` lies inside the gate around the track's last fix (the track may be lost)."""
    return s.fix is not None and _angle_between(fix, s.fix, width, height, f_px) <= _gate(g, fix, s.fix)


def pick_box(g: TrackGains, s: TrackState, boxes: list[Fix], width: int, height: int, f_px: float) -> int | None:
    """Index of the box of one frame the fusion should receive from the running track; `boxes` are
    that frame's CNN boxes above `gate_score`, best first. In two stages, as ByteTrack associates:
    the strong box (above `acquire_score`) inside the gate nearest to the track's last fix, else
    the nearest of the weaker ones inside it (of equally near ones the better scored); None with no
    track, or with none of the boxes inside its gate (the fusion then gets the top box if it passes
    its own threshold)."""
    if not (g.associate and s.active and s.fix is not None):
        return None
    inside = [(not _strong(g, box), _angle_between(box, s.fix, width, height, f_px), i)
              for i, box in enumerate(boxes) if _in_gate(g, s, box, width, height, f_px)]
    return min(inside)[2] if inside else None


def fusion_box(g: TrackGains, s: TrackState, boxes: list[Fix], threshold: float,
               width: int, height: int, f_px: float) -> int | None:
    """Index of the box of one frame the fusion receives, or None for "no box"; `boxes` are that
    frame's CNN boxes above `gate_score`, best first. The running track's pick (`pick_box`), else
    the top box if it scores above `threshold`, the fusion's own (the authors' 0.15)."""
    i = pick_box(g, s, boxes, width, height, f_px)
    if i is not None:
        return i
    return 0 if boxes and boxes[0].score > threshold else None


def track_step(g: TrackGains, s: TrackState, fix: Fix | None, t_s: float,
               width: int, height: int, f_px: float) -> TrackState:
    """Advance the track to time `t_s` with this step's fresh fused position (None: none)."""
    if s.active and t_s - s.confirmed_t_s > g.coast_s:
        s = replace(s, active=False, losses=s.losses + 1)
    if fix is None:
        return s
    if s.active and s.fix is not None:
        if _in_gate(g, s, fix, width, height, f_px):
            # every fix in the gate steers; a box above evidence_score keeps the track alive, one
            # above acquire_score also breaks a switch chain
            alive = {"confirmed_t_s": fix.image_t_s} if fix.score is not None and fix.score > g.evidence_score else {}
            reset = {"candidate": None, "candidate_frames": 0} if _strong(g, fix) else {}
            return replace(s, fix=fix, area_px=fix.area_px if fix.area_px > 0 else s.area_px,
                           accepted=s.accepted + 1, **alive, **reset)
        s = replace(s, rejected=s.rejected + 1)
    elif not _strong(g, fix):  # an SNN position or a weak box never starts a track
        return replace(s, rejected=s.rejected + 1)
    if not _strong(g, fix):  # outside the gate and weak: no evidence for a switch either
        return s
    return _chain(g, s, fix, width, height, f_px)


def track_other_box(g: TrackGains, s: TrackState, fix: Fix, width: int, height: int, f_px: float) -> TrackState:
    """A CNN result's top box when the fusion received another (the pick): a strong one outside
    the running track's gate still links a switch chain, so a track on a false alarm that keeps a
    box in its gate cannot hide the prey's strong boxes from the switch rule."""
    if not s.active or s.fix is None or not _strong(g, fix):
        return s
    if _in_gate(g, s, fix, width, height, f_px):
        return s
    return _chain(g, s, fix, width, height, f_px)


def _chain(g: TrackGains, s: TrackState, fix: Fix, width: int, height: int, f_px: float) -> TrackState:
    """Link a strong CNN fix outside the track (or with none) into the acquisition or switch chain."""
    c = s.candidate
    if c is not None and fix.image_t_s == c.image_t_s:
        return s  # the same frame delivered again: no new evidence
    consistent = (c is not None and fix.image_t_s - c.image_t_s <= g.coast_s
                  and _angle_between(fix, c, width, height, f_px) <= _gate(g, fix, c))
    n = s.candidate_frames + 1 if consistent else 1
    if n >= g.acquire_frames:
        counts = {"switches": s.switches + 1} if s.active else {"acquisitions": s.acquisitions + 1}
        return replace(s, active=True, fix=fix, area_px=fix.area_px, confirmed_t_s=fix.image_t_s,
                       candidate=None, candidate_frames=0, **counts)
    return replace(s, candidate=fix, candidate_frames=n)
