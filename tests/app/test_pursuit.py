import math

import pytest

from pymodel.app.pursuit import PursuitGains, PursuitState, pursuit_command, range_m

W, H, F = 640, 480, 320 / math.tan(math.radians(40))


def test_turns_toward_target_and_slows_when_near():
    g = PursuitGains()
    s, right = pursuit_command(g, PursuitState(), True, 600.0, 239.5, 0.0, W, H, F)
    assert right.yaw_rate_rps < 0  # + yaw is left: a target on the right turns right
    assert s.last_side == -1.0
    _, left = pursuit_command(g, PursuitState(), True, 40.0, 239.5, 0.0, W, H, F)
    assert left.yaw_rate_rps > 0
    _, far = pursuit_command(g, PursuitState(), True, 319.5, 239.5, 100.0, W, H, F)
    _, near = pursuit_command(g, PursuitState(), True, 319.5, 239.5, 20000.0, W, H, F)
    assert far.v_forward_mps > near.v_forward_mps == g.v_near_mps
    assert abs(far.yaw_rate_rps) < 1e-9
    _, up = pursuit_command(g, PursuitState(), True, 319.5, 10.0, 100.0, W, H, F)
    assert up.climb_rate_mps > 0


def test_searches_toward_last_seen_side_without_a_position():
    g = PursuitGains()
    s, _ = pursuit_command(g, PursuitState(), True, 600.0, 240.0, 0.0, W, H, F)
    _, search = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F)
    assert search.v_forward_mps == 0.0
    assert search.yaw_rate_rps == -g.search_yaw_rps


def test_a_pass_turns_at_once_and_faster_toward_the_side_of_the_pass():
    g = PursuitGains(search_after_s=1.0)
    s, _ = pursuit_command(g, PursuitState(), True, 40.0, 240.0, 0.0, W, H, F, dt_s=0.1)  # seen on the left
    _, hover = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1)
    assert hover.yaw_rate_rps == 0.0, "an ordinary loss hovers first (search_after_s)"
    _, turn = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1, pass_side=1.0)
    assert turn.yaw_rate_rps == g.pass_yaw_rps > g.search_yaw_rps
    after, right = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1, pass_side=-1.0)
    assert right.yaw_rate_rps == -g.pass_yaw_rps and after.last_side == -1.0, "the pass's side, remembered"
    _, ignored = pursuit_command(g, s, True, 600.0, 240.0, 0.0, W, H, F, dt_s=0.1, pass_side=1.0)
    assert ignored.yaw_rate_rps < 0, "a valid position steers, passing or not"


def test_a_held_position_is_corrected_by_the_predators_own_turn():
    g = PursuitGains()
    # target 20 deg right when its image was taken; the predator has since turned 20 deg right
    x = (W - 1) / 2 + F * math.tan(math.radians(20))
    _, fresh = pursuit_command(g, PursuitState(), True, x, 239.5, 0.0, W, H, F)
    s, held = pursuit_command(g, PursuitState(), True, x, 239.5, 0.0, W, H, F, turned_rad=-math.radians(20))
    assert fresh.yaw_rate_rps < 0 and abs(held.yaw_rate_rps) < 1e-9  # it now lies straight ahead
    # turned 30 deg right: the target is now 10 deg left, turn back left and remember that side
    s, over = pursuit_command(g, PursuitState(), True, x, 239.5, 0.0, W, H, F, turned_rad=-math.radians(30))
    assert over.yaw_rate_rps == pytest.approx(g.k_yaw * math.radians(10))
    assert s.last_side == 1.0


def test_search_starts_only_after_search_after_s_without_a_position():
    g = PursuitGains(search_after_s=0.5)
    s = PursuitState()
    for _ in range(4):  # 0.4 s: hover on the heading
        s, cmd = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1)
        assert cmd.yaw_rate_rps == 0.0 and cmd.v_forward_mps == 0.0
    s, cmd = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1)
    assert cmd.yaw_rate_rps == g.search_yaw_rps  # 0.5 s: search
    s, _ = pursuit_command(g, s, True, 100.0, 239.5, 0.0, W, H, F, dt_s=0.1)
    assert s.lost_s == 0.0  # a position resets the clock


def test_speed_set_point_slews_from_the_initial_speed():
    g = PursuitGains(speed_slew_mps2=1.5)
    s = PursuitState(v_cmd=1.0)
    s, cmd = pursuit_command(g, s, True, 319.5, 239.5, 100.0, W, H, F, dt_s=0.1)  # small box: wants v_far
    assert cmd.v_forward_mps == pytest.approx(1.15) and s.v_cmd == pytest.approx(1.15)
    for _ in range(100):
        s, cmd = pursuit_command(g, s, True, 319.5, 239.5, 100.0, W, H, F, dt_s=0.1)
    want = g.v_far_mps + (g.v_near_mps - g.v_far_mps) * 100.0 / g.near_area_px
    assert cmd.v_forward_mps == pytest.approx(want)  # reached, not overshot
    s, cmd = pursuit_command(g, s, False, 0.0, 0.0, 0.0, W, H, F, dt_s=0.1)
    assert cmd.v_forward_mps == pytest.approx(want - 0.15)  # slows down at the same rate
    _, free = pursuit_command(PursuitGains(), PursuitState(v_cmd=1.0), True, 319.5, 239.5, 100.0, W, H, F, dt_s=0.1)
    assert free.v_forward_mps == pytest.approx(want)  # 0: no limit (the authors')


def test_standoff_law_holds_the_range_estimated_from_the_box_area():
    g = PursuitGains(standoff_m=5.0, prey_area_m2=0.15, k_range_per_s=1.0, v_back_mps=1.0, v_far_mps=5.0)

    def speed(range_m):
        area = 0.15 * (F / range_m) ** 2
        return pursuit_command(g, PursuitState(), True, 319.5, 239.5, area, W, H, F)[1].v_forward_mps

    assert speed(5.0) == pytest.approx(0.0)  # at the standoff range: hold
    assert speed(7.5) == pytest.approx(2.5)  # 1 m/s per m beyond it
    assert speed(40.0) == pytest.approx(5.0)  # capped at v_far
    assert speed(4.2) == pytest.approx(-0.8)  # inside: back off
    assert speed(2.0) == pytest.approx(-1.0)  # at most v_back
    assert range_m(g, 0.15 * (F / 3.0) ** 2, F) == pytest.approx(3.0)
    _, unknown = pursuit_command(g, PursuitState(), True, 319.5, 239.5, 0.0, W, H, F)
    assert unknown.v_forward_mps == g.v_unknown_mps  # no box area yet
