"""Pass turn of the track pursuit: a near target that leaves the view at its side has flown past.

The standoff law backs off from a near prey at 2 m/s at most, and a prey that flies at the predator
passes it (near-fast, evasive, forest: docs/decisions/closed_loop.md). Passing at 1-2 m, its bearing turns
faster than the 2.5 rad/s yaw limit; it leaves the view at the side and flies on behind the
predator. The track does not see that: it keeps the box cut off at the image edge (whose small
area reads as a far target) and then weak boxes in its growing gate, and walks or switches onto a
false alarm. The predator then turns away from the prey.

The rule, per step, after the track's update:

- a *near exit* is the track's last accepted CNN fix scored above the track's `evidence_score`
  whose range (from its box area, as the standoff law reads it) is under `range_m` and which lies
  in the outer half of the image width (`edge_frac`); an accepted evidence fix in the inner half
  clears it (the target is tracked in the middle again);
- when the near exit is older than `exit_s` with no newer near fix, the target has passed: the
  track is dropped (a loss) and for `search_s` the pursuit turns toward the exit's side at its
  `pass_yaw_rps`, with no position;
- during the turn a fix can start a new track only if its range could be the prey's: under
  `range_m` plus `range_rate_mps` times the time since the pass (the false alarms that took the
  track in near-fast-174 and -175 read as 18-30 m, 0.2-0.4 s after the pass). A new track ends
  the turn.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from pymodel.app.pursuit import PursuitGains, range_m
from pymodel.app.target_track import Fix, TrackGains, TrackState


@dataclass(frozen=True)
class PassGains:
    range_m: float = 0.0  # a fix nearer than this can be a pass (0: the rule is off)
    edge_frac: float = 0.5  # ... if it lies this far out from the centre, as a fraction of the half width
    exit_s: float = 0.2  # with no newer near fix for this long, the target has passed
    search_s: float = 3.0  # the turn lasts this long at most
    range_rate_mps: float = 10.0  # during the turn a new track's range may exceed range_m by this per second


@dataclass(frozen=True)
class PassState:
    near_exit: Fix | None = None
    until_s: float = -1.0  # the turn lasts until then (or a new track)
    since_s: float = 0.0  # when it began
    side: float = 1.0  # +1: the exit was on the left half (yaw left), -1: right
    turns: int = 0


def _range(pg: PursuitGains, fix: Fix, f_px: float) -> float:
    return range_m(pg, fix.area_px, f_px) if fix.area_px > 0 else float("inf")


def turning(s: PassState, track: TrackState, t_s: float) -> bool:
    """Whether the pursuit turns for a pass at time `t_s` (no track has started since)."""
    return not track.active and t_s < s.until_s


def admits(g: PassGains, pg: PursuitGains, s: PassState, track: TrackState, fix: Fix | None,
           t_s: float, f_px: float) -> bool:
    """Whether `fix` may reach the track now: during the turn only a fix whose range could be the
    prey's (a fix without a box area, an SNN position, starts no track anyway)."""
    if fix is None or not turning(s, track, t_s) or fix.score is None:
        return True
    return _range(pg, fix, f_px) < g.range_m + g.range_rate_mps * (t_s - s.since_s)


def observe(g: PassGains, pg: PursuitGains, tg: TrackGains, s: PassState, track: TrackState,
            t_s: float, width: int, f_px: float) -> tuple[PassState, TrackState]:
    """Update the pass state with the track after this step's update; on a pass, drop the track."""
    if g.range_m <= 0 or not track.active or track.fix is None:
        return s, track
    fix = track.fix
    if fix.score is not None and fix.score > tg.evidence_score:
        outer = abs(fix.x - (width - 1) / 2) > g.edge_frac * width / 2
        if outer and _range(pg, fix, f_px) < g.range_m:
            s = replace(s, near_exit=fix)
        elif not outer:
            s = replace(s, near_exit=None)
    e = s.near_exit
    if e is None or t_s - e.image_t_s <= g.exit_s:
        return s, track
    side = 1.0 if e.x < (width - 1) / 2 else -1.0
    s = PassState(None, t_s + g.search_s, t_s, side, s.turns + 1)
    return s, replace(track, active=False, losses=track.losses + 1)
