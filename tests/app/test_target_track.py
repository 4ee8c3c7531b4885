import math
from dataclasses import replace

import pytest

from pymodel.app.target_track import (
    Fix,
    TrackGains,
    TrackState,
    fusion_box,
    pick_box,
    track_other_box,
    track_step,
)

W, H, F = 640, 480, 320 / math.tan(math.radians(40))
CX, CY = (W - 1) / 2, (H - 1) / 2
G = TrackGains()  # acquire on 3 frames scored above 0.4, gate 0.15 rad + 1 rad/s, coast 0.5 s


def px_at(azimuth_rad: float, yaw_rad: float = 0.0) -> float:
    """The pixel column of a world azimuth (+ left) seen with the predator at `yaw_rad`."""
    return CX - F * math.tan(azimuth_rad - yaw_rad)


def cnn(x, t, score=0.6, yaw=0.0, area=400.0, y=CY):
    return Fix(x, y, t, yaw, score, area)


def snn(x, t, yaw=0.0, y=CY):
    return Fix(x, y, t, yaw)


def step(s, fix, t):
    return track_step(G, s, fix, t, W, H, F)


def acquired(x=CX, t=0.1):
    s = step(TrackState(), cnn(x, t - 0.067), t - 0.05)
    s = step(s, cnn(x, t - 0.033), t - 0.02)
    return step(s, cnn(x, t), t + 0.01)


def test_a_chain_of_three_cnn_frames_within_the_gate_starts_a_track():
    s = step(TrackState(), snn(CX, 0.0), 0.01)  # an SNN position never starts a track
    assert not s.active and s.candidate is None and s.rejected == 1
    s = step(s, cnn(CX, 0.01, score=0.4), 0.02)  # a weak box (not above acquire_score): no chain
    assert not s.active and s.candidate is None and s.rejected == 2
    s = step(s, cnn(CX, 0.02, score=0.41), 0.03)
    assert not s.active and s.candidate_frames == 1
    s = step(s, cnn(CX, 0.02), 0.04)  # the same frame delivered again: no new evidence
    assert s.candidate_frames == 1
    s = step(s, cnn(CX + 20, 0.053), 0.06)  # a second frame, 20 px (3 deg) away
    assert not s.active and s.candidate_frames == 2
    s = step(s, cnn(CX + 30, 0.087, area=900.0), 0.09)
    assert s.active and s.acquisitions == 1 and s.fix.x == CX + 30 and s.area_px == 900.0


def test_a_fix_outside_the_gate_or_too_late_restarts_the_chain():
    s = step(TrackState(), cnn(CX, 0.0), 0.01)
    s = step(s, cnn(CX, 0.033), 0.04)
    s = step(s, cnn(CX + 200, 0.067), 0.07)  # 28 deg away: another object
    assert not s.active and s.candidate_frames == 1 and s.candidate.x == CX + 200
    s = step(s, cnn(CX + 200, 0.60), 0.61)  # within the gate, but more than coast_s later
    assert not s.active and s.candidate_frames == 1


def test_the_gate_accepts_near_positions_and_rejects_jumps():
    s = acquired()
    inside = px_at(-0.14)  # 0.14 rad right of the track, 0.02 s after it: gate 0.17 rad
    s = step(s, snn(inside, 0.12), 0.12)
    assert s.fix.x == pytest.approx(inside) and s.accepted == 1 and s.area_px == 400.0  # SNN: area kept
    jump = px_at(-0.14 - 0.19)  # 0.19 rad beyond the new fix, 0.01 s later: gate 0.16 rad
    s = step(s, cnn(jump, 0.13, score=0.9, area=50.0), 0.14)
    assert s.fix.x == pytest.approx(inside) and s.rejected == 1 and s.area_px == 400.0


def test_the_gate_widens_with_the_time_between_images():
    s = acquired(t=0.1)
    far = px_at(0.3)  # 0.3 rad left: outside 0.15 + 0.1 = 0.25, inside 0.15 + 0.2 = 0.35
    assert step(s, snn(far, 0.2), 0.2).fix.x == CX
    assert step(s, snn(far, 0.3), 0.3).fix.x == pytest.approx(far)


def test_the_predators_own_turn_does_not_move_a_world_fixed_target():
    s = acquired()  # target straight ahead with yaw 0
    turned = 0.4  # the predator has since turned 0.4 rad left: the target now appears on the right
    s2 = step(s, snn(px_at(0.0, yaw_rad=turned), 0.12, yaw=turned), 0.12)
    assert s2.fix.x == pytest.approx(px_at(0.0, turned)) and s2.rejected == 0
    s3 = step(s, snn(CX, 0.12, yaw=turned), 0.12)  # the same pixel after the turn: 0.4 rad away
    assert s3.rejected == 1


def test_the_track_is_lost_after_coasting_and_one_fix_does_not_restart_it():
    s = acquired(t=0.1)
    s = step(s, None, 0.59)
    assert s.active  # 0.49 s since the last image
    s = step(s, cnn(CX, 0.61), 0.61)
    assert not s.active and s.losses == 1 and s.candidate_frames == 1
    s = step(s, cnn(CX, 0.65), 0.66)
    s = step(s, cnn(CX, 0.68), 0.69)
    assert s.active and s.acquisitions == 2


def test_a_chain_outside_the_gate_switches_the_track_unless_the_tracked_object_intervenes():
    s = acquired(x=CX, t=0.1)
    other = CX + 200  # 28 deg right: another object
    s = step(s, cnn(other, 0.133), 0.14)
    s = step(s, cnn(other, 0.167), 0.17)
    assert s.fix.x == CX and s.candidate_frames == 2 and s.rejected == 2
    s2 = step(s, cnn(CX, 0.2), 0.21)  # the tracked object is the top box again: the chain restarts
    assert s2.fix.x == CX and s2.candidate is None and s2.switches == 0
    s3 = step(s2, snn(CX, 0.22), 0.22)  # an SNN position inside the gate does not break a chain
    s3 = step(step(step(s3, cnn(other, 0.233), 0.24), cnn(other, 0.267), 0.27), snn(CX, 0.28), 0.28)
    assert s3.candidate_frames == 2
    s3 = step(s3, cnn(other, 0.3), 0.31)
    assert s3.active and s3.fix.x == other and s3.switches == 1 and s3.acquisitions == 1


def test_weak_boxes_neither_build_a_switch_chain_nor_break_one_and_only_those_above_0_15_keep_the_track():
    s = acquired(x=CX, t=0.1)
    other = CX + 200
    s = step(s, cnn(other, 0.133), 0.14)
    s = step(s, cnn(other, 0.167, score=0.3), 0.17)  # a weak box of the other object: no evidence
    assert s.candidate_frames == 1 and s.rejected == 2
    s = step(s, cnn(CX + 10, 0.2, score=0.3, area=900.0), 0.21)  # a weak box inside the gate steers
    assert s.fix.x == CX + 10 and s.area_px == 900.0 and s.accepted == 1
    assert s.candidate.x == other and s.candidate_frames == 1, "and does not break the chain"
    assert s.confirmed_t_s == 0.2, "above evidence_score (0.15): it keeps the track alive"
    for i in range(1, 12):  # boxes at or below 0.15 every 33 ms keep the fix fresh ...
        s = step(s, cnn(CX + 10, 0.2 + 0.033 * i, score=0.15), 0.21 + 0.033 * i)
    assert s.active and s.accepted == 12 and s.fix.image_t_s == pytest.approx(0.563)
    s = step(s, cnn(CX + 10, 0.7, score=0.15), 0.71)  # ... but the last box above 0.15 was at 0.2 s
    assert not s.active and s.losses == 1


def test_a_strong_box_or_a_switch_inside_the_gate_keeps_the_track():
    s = step(acquired(x=CX, t=0.1), cnn(CX + 10, 0.5, score=0.41), 0.5)
    s = step(s, snn(CX + 10, 0.9), 0.95)  # an SNN position steers but keeps nothing alive
    assert s.active and s.fix.image_t_s == 0.9
    assert not step(s, None, 1.01).active
    other = CX + 200
    s = acquired(x=CX, t=0.1)
    for t in (0.133, 0.167, 0.2):
        s = step(s, cnn(other, t), t + 0.005)
    assert s.switches == 1 and step(s, None, 0.69).active and not step(s, None, 0.71).active


def pick(s, boxes, g=G):
    return pick_box(g, s, boxes, W, H, F)


def test_the_track_picks_the_nearest_box_inside_its_gate():
    s = acquired(x=CX)  # the track is on the centre column at t = 0.1
    false_alarm, prey = cnn(CX + 150, 0.133, score=0.7), cnn(CX + 10, 0.133, score=0.5)
    assert pick(s, [false_alarm, prey]) == 1, "the top box is 22 deg off the track: the prey's is sent"
    assert pick(s, [prey, false_alarm]) == 0
    other = cnn(CX - 30, 0.133, score=0.45)  # both inside: the one nearer the track's fix
    assert pick(s, [false_alarm, prey, other]) == 1
    assert pick(s, [false_alarm, other, prey]) == 2, "nearest, not best-scored"
    twin = cnn(CX - 10, 0.133, score=0.5)  # as near and as strong as the prey's: the detector's order
    assert pick(s, [false_alarm, prey, twin]) == 1 and pick(s, [false_alarm, twin, prey]) == 1
    assert pick(s, [false_alarm, cnn(CX - 150, 0.133, score=0.6)]) is None, "none inside: not the track's"
    assert pick(s, [false_alarm, prey], g=replace(G, associate=False)) is None


def test_a_strong_box_in_the_gate_outranks_a_nearer_weak_one():
    # near-fast-1 (docs/decisions/closed_loop.md): weak boxes beside the prey walked the track's last fix off
    # it while the prey's strong box stayed in the gate; the nearest-box pick kept the weak ones
    s = acquired(x=CX)
    weak, prey = cnn(CX - 5, 0.133, score=0.12), cnn(CX + 40, 0.133, score=0.73)
    assert pick(s, [prey, weak]) == 0 and pick(s, [weak, prey]) == 1, "strong first, then nearest"
    fair = replace(weak, score=0.4)  # not above acquire_score: still the weak stage
    assert pick(s, [prey, fair]) == 0
    assert pick(s, [weak, cnn(CX + 150, 0.133, score=0.9)]) == 0, "a weak box in the gate before a strong one outside"
    near_weak, far_weak = cnn(CX + 3, 0.133, score=0.06), cnn(CX + 30, 0.133, score=0.3)
    assert pick(s, [far_weak, near_weak]) == 1, "no strong box: the nearest weak one"


def test_the_pick_needs_a_running_track_and_follows_the_gate_growth():
    assert pick(TrackState(), [cnn(CX + 150, 0.0), cnn(CX, 0.0)]) is None, "no track, no pick"
    lost = replace(acquired(x=CX), active=False)
    assert pick(lost, [cnn(CX + 150, 0.133), cnn(CX, 0.133)]) is None
    s = acquired(x=CX)
    # 75 px (0.194 rad) away: outside the gate a frame later (0.183 rad), inside it 0.1 s later (0.25)
    assert pick(s, [cnn(CX - 300, 0.133), cnn(CX + 75, 0.133)]) is None
    assert pick(s, [cnn(CX - 300, 0.2), cnn(CX + 75, 0.2)]) == 1
    # a world-fixed object stays inside the gate while the predator turns (the gyro yaw of its image)
    turned = 0.3
    assert pick(s, [cnn(CX - 300, 0.133, yaw=turned), cnn(px_at(0.0, turned), 0.133, yaw=turned)]) == 1


def other(s, fix):
    return track_other_box(G, s, fix, W, H, F)


def test_a_strong_top_box_the_fusion_did_not_get_still_links_a_switch_chain():
    # the track sits on a false alarm that keeps a weak box in its gate, so the pick sends that box
    # while the prey, elsewhere, is the strong top box (far-115, docs/decisions/closed_loop.md)
    s = acquired(x=CX, t=0.1)
    prey = CX + 200
    s = other(s, cnn(prey, 0.133))
    s = step(s, cnn(CX, 0.133, score=0.2), 0.14)  # the picked weak box: steers, breaks no chain
    assert s.candidate_frames == 1 and s.fix.x == CX
    s = other(step(s, cnn(CX, 0.167, score=0.2), 0.17), cnn(prey, 0.167))
    assert s.candidate_frames == 2 and s.switches == 0
    s = other(s, cnn(prey, 0.2))
    assert s.active and s.switches == 1 and s.fix.x == prey
    assert other(s, cnn(prey + 20, 0.233)) == s, "inside the gate: the fusion's own box did the work"
    assert other(s, cnn(CX, 0.233, score=0.4)) == s, "a weak top box is no evidence"
    assert other(TrackState(), cnn(prey, 0.233)) == TrackState(), "no track: the fusion got the top box itself"


def test_the_fusion_gets_a_low_score_box_only_from_the_track():
    def box(s, boxes):
        return fusion_box(G, s, boxes, 0.15, W, H, F)

    s = acquired(x=CX)
    false_alarm, prey = cnn(CX + 150, 0.133, score=0.12), cnn(CX + 10, 0.133, score=0.08)
    assert box(s, [false_alarm, prey]) == 1, "the far prey below 0.15, inside the gate"
    assert box(TrackState(), [false_alarm, prey]) is None, "no track: 0.15 holds"
    assert box(s, [false_alarm]) is None, "outside the gate: 0.15 holds"
    strong = replace(false_alarm, score=0.3)
    assert box(s, [strong]) == 0 and box(TrackState(), [strong, prey]) == 0
    assert box(s, []) is None and box(TrackState(), []) is None
