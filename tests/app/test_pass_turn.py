import math
from dataclasses import replace

import pytest

from pymodel.app.pass_turn import PassGains, PassState, admits, observe, turning
from pymodel.app.pursuit import PursuitGains
from pymodel.app.target_track import Fix, TrackGains, TrackState

W, H, F = 640, 480, 320 / math.tan(math.radians(40))
G, PG, TG = PassGains(range_m=3.0), PursuitGains(), TrackGains()


def area_at(range_m: float) -> float:
    """The box area of a prey `range_m` away (the standoff law's reading, inverted)."""
    return PG.prey_area_m2 * (F / range_m) ** 2


def box(x, t, range_m=2.0, score=0.7):
    return Fix(x, 240.0, t, 0.0, score, area_at(range_m))


def tracking(fix: Fix) -> TrackState:
    return TrackState(active=True, fix=fix, area_px=fix.area_px, confirmed_t_s=fix.image_t_s)


def run(s: PassState, track: TrackState, t: float):
    return observe(G, PG, TG, s, track, t, W, F)


def test_a_near_target_that_leaves_at_the_side_starts_a_turn_toward_that_side():
    s, track = run(PassState(), tracking(box(560.0, 1.0)), 1.01)  # 2 m away, right of the inner half
    assert s.near_exit is not None and track.active
    cut = tracking(box(635.0, 1.05, range_m=8.0, score=0.5))  # the box cut off at the edge reads as far
    s, track = run(s, cut, 1.1)
    assert s.near_exit.image_t_s == 1.0, "a far-looking box at the edge keeps the exit"
    s, track = run(s, track, 1.2)
    assert s.turns == 0 and track.active, "not yet 0.2 s"
    s, track = run(s, track, 1.21)
    assert s.turns == 1 and s.side == -1.0 and s.until_s == pytest.approx(4.21)
    assert not track.active and track.losses == 1, "the track is dropped"
    assert turning(s, track, 4.2) and not turning(s, track, 4.21)
    assert not turning(s, replace(track, active=True), 2.0), "a new track ends the turn"
    s, _ = run(PassState(), tracking(box(80.0, 1.0)), 1.01)
    s, _ = run(s, tracking(box(80.0, 1.0)), 1.3)
    assert s.turns == 1 and s.side == 1.0, "left of centre: turn left"


def test_no_turn_for_a_far_or_centred_target_or_with_the_rule_off():
    s, track = run(PassState(), tracking(box(560.0, 1.0, range_m=4.0)), 1.5)
    assert s.turns == 0 and s.near_exit is None and track.active, "farther than range_m"
    s, track = run(PassState(), tracking(box(400.0, 1.0)), 1.5)
    assert s.turns == 0 and track.active, "near but in the inner half"
    s, _ = run(PassState(), tracking(box(560.0, 1.0)), 1.01)
    s, track = run(s, tracking(box(330.0, 1.1, range_m=2.5)), 1.5)
    assert s.near_exit is None and s.turns == 0, "back in the middle clears the exit"
    s, track = run(s, tracking(box(560.0, 1.0, score=0.15)), 1.5)
    assert s.near_exit is None and s.turns == 0, "a box at or below evidence_score is no exit"
    off = observe(PassGains(), PG, TG, PassState(), tracking(box(560.0, 1.0)), 1.5, W, F)
    assert off == (PassState(), tracking(box(560.0, 1.0))), "range_m 0: off"


def test_during_the_turn_only_a_fix_as_near_as_the_prey_can_be_reaches_the_track():
    s = PassState(until_s=4.0, since_s=1.0, side=-1.0, turns=1)
    lost = TrackState()
    assert admits(G, PG, s, lost, box(300.0, 1.2, range_m=4.9), 1.2, F)  # 3 m + 10 m/s x 0.2 s = 5 m
    assert not admits(G, PG, s, lost, box(300.0, 1.2, range_m=5.1), 1.2, F)
    assert admits(G, PG, s, lost, box(300.0, 2.0, range_m=12.9), 2.0, F)
    assert admits(G, PG, s, lost, Fix(300.0, 240.0, 1.2, 0.0), 1.2, F), "an SNN position starts no track anyway"
    assert admits(G, PG, s, lost, box(300.0, 4.1, range_m=50.0), 4.1, F), "after the turn: every fix"
    assert admits(G, PG, s, tracking(box(300.0, 1.2)), box(300.0, 1.2, range_m=50.0), 1.2, F), "with a track"
    assert admits(G, PG, s, lost, None, 1.2, F)
