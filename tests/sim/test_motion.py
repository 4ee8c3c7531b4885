"""Rotation helpers, predator response model and prey patterns (no rendering)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pymodel.sim.kinematics import body_rate, euler_to_matrix, matrix_to_euler, matrix_to_quat, rotation_log
from pymodel.sim.obstacles import Obstacles
from pymodel.sim.predator import Command, PredatorState, ResponseModel, step_predator
from pymodel.sim.prey import PreyMotion, PreyParams, PreyState

BIG = (-1e4, 1e4, -1e4, 1e4, -1e4, 1e4)


def _quat_to_matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_euler_matrix_quaternion_round_trips():
    rng = np.random.default_rng(0)
    for _ in range(200):
        e = (rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3))
        r = euler_to_matrix(*e)
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(matrix_to_euler(r), e, atol=1e-9)
        np.testing.assert_allclose(_quat_to_matrix(matrix_to_quat(r)), r, atol=1e-9)


def test_sign_conventions_of_the_body_frame():
    # pitch > 0 is nose down: the forward axis points below the horizon
    assert euler_to_matrix(0, 0.3, 0)[2, 0] < 0
    # roll > 0 lowers the right side: the left axis points up
    assert euler_to_matrix(0, 0, 0.3)[2, 1] > 0
    # yaw > 0 turns left: forward axis gains +y
    assert euler_to_matrix(0.3, 0, 0)[1, 0] > 0


def test_body_rate_integrates_back_to_the_attitude():
    rng = np.random.default_rng(1)
    r_true = np.eye(3)
    r_int = np.eye(3)
    for _ in range(500):
        r_next = r_true @ euler_to_matrix(*rng.normal(0, 0.01, 3))
        w = body_rate(r_true, r_next, 1e-3)
        a = np.linalg.norm(w) * 1e-3
        k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) * 1e-3 / max(a, 1e-15)
        r_int = r_int @ (np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k)
        r_true = r_next
    np.testing.assert_allclose(r_int, r_true, atol=1e-9)
    np.testing.assert_allclose(rotation_log(euler_to_matrix(0.2, 0, 0)), [0, 0, 0.2], atol=1e-12)


def _fly(cmd, seconds, model=None, bounds=BIG, s=None):
    model = model or ResponseModel()
    s = s or PredatorState(np.zeros(3), 0.0)
    hits = 0
    for _ in range(int(round(seconds * 1000))):
        s, hit = step_predator(s, cmd, model, 1e-3, bounds)
        hits += hit
    return s, hits


def test_forward_speed_follows_a_first_order_lag_and_pitches_nose_down():
    m = ResponseModel(acc_max_mps2=1e3)
    s, _ = _fly(Command(2.0), m.tau_v_s, m)
    assert s.v_f == pytest.approx(2.0 * (1 - math.exp(-1)), rel=0.01)
    assert s.pitch > 0.05, "accelerating forward must tilt the nose down"
    s, _ = _fly(Command(2.0), 10 * m.tau_v_s, m)
    assert s.v_f == pytest.approx(2.0, abs=1e-3)
    assert s.pitch == pytest.approx(math.atan(m.drag_per_s * 2.0 / 9.81), abs=1e-3)


def test_acceleration_and_yaw_limits_hold():
    m = ResponseModel()
    s, _ = _fly(Command(15.0, 10.0), 0.5, m)
    assert s.v_f <= m.acc_max_mps2 * 0.5 + 1e-9
    assert abs(s.yaw_rate) <= m.yaw_rate_max_rps + 1e-12
    s, _ = _fly(Command(5.0, 1.0), 5.0, m)
    assert s.roll == pytest.approx(-math.atan(5.0 * 1.0 / 9.81), abs=2e-3), "left turn banks left (roll < 0)"
    assert s.yaw == pytest.approx(1.0 * 5.0 - 0.08, abs=0.02)


def test_climb_and_geofence():
    bounds = (-5.0, 5.0, -5.0, 5.0, 1.0, 4.0)
    s, hits = _fly(Command(3.0, 0.0, 2.0), 5.0, bounds=bounds, s=PredatorState(np.array([0, 0, 2.0]), 0.0))
    assert s.pos[0] == 5.0 and s.pos[2] == 4.0 and hits > 0


def _prey(pattern, seconds=6.0, **kw):
    p = PreyParams(pattern=pattern, speed_mps=3.0, direction=(1.0, 0.0, 0.0), tau_s=0.05, acc_max_mps2=100, **kw)
    motion = PreyMotion(p, np.random.default_rng(0), BIG)
    s = PreyState(np.zeros(3), np.array([3.0, 0, 0]), 0.0)
    traj = []
    for k in range(int(seconds * 1000)):
        s = motion.step(s, k * 1e-3, 1e-3, np.array([-50.0, 0, 0]))
        traj.append(s.pos.copy())
    return np.array(traj), s, motion


def test_prey_patterns_move_as_documented():
    traj, s, _ = _prey("straight")
    assert traj[-1][0] == pytest.approx(18.0, abs=0.2) and abs(traj[-1][1]) < 1e-6
    traj, s, _ = _prey("sinusoidal", amplitude_m=2.0, period_s=2.0)
    assert np.ptp(traj[1000:, 1]) == pytest.approx(4.0, rel=0.1)
    traj, s, _ = _prey("circular", radius_m=3.0, seconds=2 * math.pi * 3.0 / 3.0)
    centre = traj[:, :2].mean(0)  # one full turn: the mean is the centre (the lag rotates it a little)
    assert np.linalg.norm(centre - [0.0, 3.0]) < 0.3
    r = np.linalg.norm(traj[:, :2] - centre, axis=1)
    assert np.all(np.abs(r - 3.0) < 0.15), "circular pattern leaves its circle"
    traj, s, _ = _prey("diagonal", climb_deg=20.0, noise_mps=0.3)
    assert traj[-1][2] == pytest.approx(6 * 3 * math.sin(math.radians(20)), abs=1.0)
    assert np.all(np.abs(np.degrees(s.rotor)) <= 360)


def test_evasive_prey_changes_direction_and_prey_tilts_into_its_acceleration():
    traj, s, motion = _prey("evasive", speed_range=(2.0, 5.0))
    headings = np.degrees(np.arctan2(np.diff(traj[::250, 1]), np.diff(traj[::250, 0])))
    assert np.ptp(headings) > 60, "evasive prey never turned"
    p = PreyParams(pattern="straight", speed_mps=5.0, direction=(1.0, 0.0, 0.0))
    m = PreyMotion(p, np.random.default_rng(0), BIG)
    st = PreyState(np.zeros(3), np.zeros(3), 0.0)
    for k in range(100):
        st = m.step(st, k * 1e-3, 1e-3, np.array([-50.0, 0, 0]))
    assert st.pitch > 0.1, "a prey accelerating forward pitches nose down"


def test_prey_stays_inside_the_flight_box():
    p = PreyParams(pattern="straight", speed_mps=5.0, direction=(1.0, 0.3, 0.2))
    bounds = (-20.0, 20.0, -20.0, 20.0, 1.0, 8.0)
    m = PreyMotion(p, np.random.default_rng(0), bounds)
    st = PreyState(np.array([0.0, 0.0, 3.0]), np.zeros(3), 0.0)
    for k in range(30000):
        st = m.step(st, k * 1e-3, 1e-3, np.array([-50.0, 0, 0]))
        assert -20 < st.pos[0] < 20 and -20 < st.pos[1] < 20 and 0.5 < st.pos[2] < 8.5
    assert m.reflections > 0


def _fly_prey(p, obstacles, start, seconds, bounds=BIG):
    m = PreyMotion(p, np.random.default_rng(0), bounds, obstacles)
    st = PreyState(np.asarray(start, float), np.asarray(p.direction, float) * p.speed_mps, 0.0)
    traj = []
    for k in range(int(seconds * 1000)):
        st = m.step(st, k * 1e-3, 1e-3, np.array([-50.0, 0, 0]))
        traj.append(st.pos.copy())
    return np.array(traj), m


def test_prey_turns_away_from_a_wall_before_it_reaches_it():
    wall = Obstacles(np.array([[20.0, -50.0, 0.0]]), np.array([[30.0, 50.0, 40.0]]))
    p = PreyParams(pattern="straight", speed_mps=8.0, direction=(1.0, 0.0, 0.0))  # head-on, at its top speed
    traj, m = _fly_prey(p, wall, (0.0, 0.0, 5.0), 6.0)
    assert traj[:, 0].max() < 20.0 - 0.35, "the prey's body reached the wall"
    assert m.obstacle_turns == 1 and traj[-1][0] < 5.0, "it flies back the way it came"
    # the same flight without the wall goes through where the wall was
    traj, m = _fly_prey(p, Obstacles.none(), (0.0, 0.0, 5.0), 6.0)
    assert traj[-1][0] > 40.0 and m.obstacle_turns == 0


def test_weaving_prey_stays_in_a_street_between_buildings_and_ignores_far_walls():
    # a 16 m street along x between two rows of blocks, entered at 30 deg to its axis
    rows = Obstacles(np.array([[-500.0, 8.0, 0.0], [-500.0, -500.0, 0.0]]),
                     np.array([[500.0, 500.0, 30.0], [500.0, -8.0, 30.0]]))
    d = (math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0)
    p = PreyParams(pattern="sinusoidal", speed_mps=7.0, direction=d, amplitude_m=1.5, period_s=2.5)
    traj, m = _fly_prey(p, rows, (0.0, 0.0, 5.0), 20.0)
    assert np.abs(traj[:, 1]).max() < 8.0 - 0.35 and m.obstacle_turns >= 3, "bounces between the facades"
    assert traj[-1][0] > 100.0, "and still travels along the street"
    # beside a wall farther than the look-ahead and the clearance, the path is the free one
    far = Obstacles(np.array([[-500.0, 10.0, 0.0]]), np.array([[500.0, 20.0, 30.0]]))
    p = PreyParams(pattern="straight", speed_mps=7.0, direction=(1.0, 0.0, 0.0))
    a, m = _fly_prey(p, far, (0.0, 0.0, 5.0), 5.0)
    b, _ = _fly_prey(p, Obstacles.none(), (0.0, 0.0, 5.0), 5.0)
    np.testing.assert_array_equal(a, b)
    assert m.obstacle_turns == 0


def test_a_prey_started_inside_a_box_leaves_it_through_the_nearest_face():
    box = Obstacles(np.array([[-10.0, -10.0, 0.0]]), np.array([[10.0, 2.0, 20.0]]))
    p = PreyParams(pattern="straight", speed_mps=3.0, direction=(0.0, -1.0, 0.0))  # toward the far face
    traj, m = _fly_prey(p, box, (0.0, 1.0, 5.0), 3.0)
    assert traj[-1][1] > 2.0 + m.p.clearance_m and m.obstacle_turns == 1
