"""Closed-loop simulator: determinism, IMU vs rendered motion, truth boxes vs rendered pixels."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

from pymodel.sim import ChaseSim, Command, image_flow_rates, load_scenario
from pymodel.sim.kinematics import euler_to_matrix, matrix_to_euler

W, H = 128, 96


def _scenario(name="default", camera_mount=None, **sensors):
    sc = load_scenario(name)
    if camera_mount:
        sc = dataclasses.replace(sc, predator=dataclasses.replace(sc.predator, camera_mount=camera_mount))
    return dataclasses.replace(sc, sensors=dataclasses.replace(sc.sensors, **sensors)) if sensors else sc


def _cmd(k, hz=200.0):
    t = k / hz
    return Command(2.0 + math.sin(t), 0.8 * math.sin(2 * math.pi * 0.7 * t), 0.5 * math.cos(t))


def test_same_seed_gives_identical_output_and_another_seed_does_not():
    runs = []
    for seed in (7, 7, 8):
        with ChaseSim(_scenario("evasive"), W, H, seed=seed) as sim:
            obs = [sim.reset()] + [sim.step(_cmd(k)) for k in range(25)]
            runs.append(obs)
    a, b, c = runs
    for oa, ob in zip(a, b, strict=True):
        assert oa.t_us == ob.t_us
        np.testing.assert_array_equal(oa.rgb, ob.rgb)
        np.testing.assert_array_equal(oa.depth_m, ob.depth_m)
        np.testing.assert_array_equal(oa.imu, ob.imu)
        assert oa.truth.prey_box_px == ob.truth.prey_box_px
        assert oa.truth.prey_center_px == ob.truth.prey_center_px
        assert oa.v_forward_mps == ob.v_forward_mps
    assert not np.array_equal(a[-1].imu["gyro_raw"], c[-1].imu["gyro_raw"]), "IMU noise ignores the seed"
    assert not np.array_equal(a[0].rgb, c[0].rgb), "scene layout ignores the seed"


def test_reset_restarts_the_same_run():
    with ChaseSim(_scenario("far"), W, H) as sim:
        first = [sim.reset()] + [sim.step(_cmd(k)) for k in range(5)]
        again = [sim.reset()] + [sim.step(_cmd(k)) for k in range(5)]
    for x, y in zip(first, again, strict=True):
        np.testing.assert_array_equal(x.rgb, y.rgb)
        np.testing.assert_array_equal(x.imu, y.imu)


def test_time_base_imu_rate_and_frame_camera_rate():
    with ChaseSim(_scenario(depth_every=0, box_every=0), 64, 48) as sim:
        obs = [sim.reset()] + [sim.step(Command()) for _ in range(200)]
    assert [o.t_us for o in obs] == [5000 * k for k in range(201)]
    imu = np.concatenate([o.imu for o in obs])
    np.testing.assert_array_equal(imu["t_us"], 1000 * np.arange(1, 1001))
    frames = [o.frame_t_us for o in obs if o.frame_rgb is not None]
    assert len(frames) == 31 and frames[0] == 0 and frames[-1] == 1_000_000  # 30 Hz over 1 s, both ends
    assert all(o.depth_m is None and o.truth.prey_box_px is None and not o.truth.box_rendered for o in obs)
    assert obs[3].imu_gyro_lsb_per_dps == 16.4 and obs[3].imu_acc_lsb_per_g == 2048.0


def test_render_rate_need_not_divide_the_imu_rate():
    with ChaseSim(_scenario(render_hz=240.0, depth_every=0, box_every=0), 64, 48) as sim:
        obs = [sim.reset()] + [sim.step(_cmd(k, 240.0)) for k in range(240)]
    imu = np.concatenate([o.imu for o in obs])
    np.testing.assert_array_equal(imu["t_us"], 1000 * np.arange(1, 1001))
    assert obs[-1].t_us == 1_000_000
    assert {len(o.imu) for o in obs[1:]} == {4, 5}


def _integrate_gyro(obs, mount="predator"):
    """Attitude from the gyro alone, starting at the true initial attitude of the airframe
    ("predator") or of the camera that carries the IMU ("camera")."""
    start = getattr(obs[0].truth, mount)
    r = euler_to_matrix(start.yaw, start.pitch, start.roll)
    out = [r]
    for o in obs[1:]:
        for w in o.imu["gyro_rps"]:
            a = np.linalg.norm(w) * 1e-3
            if a > 0:
                k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) * 1e-3 / a
                r = r @ (np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k)
        out.append(r)
    return out


@pytest.fixture(scope="module")
def noiseless_run():
    """2 s of a manoeuvring flight with an ideal (quantised-only) IMU, shared by the tests below; the
    rigid mount, so the IMU measures the airframe."""
    with ChaseSim(_scenario(camera_mount="rigid", depth_every=0, box_every=0), 64, 48, imu_noise=False) as sim:
        return [sim.reset()] + [sim.step(_cmd(k)) for k in range(400)]


def test_noiseless_gyro_integrates_to_the_rendered_attitude(noiseless_run):
    obs = noiseless_run
    rs = _integrate_gyro(obs)
    yaws = []
    for o, r in zip(obs, rs, strict=True):
        y, p, ro = matrix_to_euler(r)
        tp = o.truth.predator
        yaws.append(tp.yaw)
        # only the int16 quantisation (0.061 dps steps) separates the two over 2 s
        assert abs(math.remainder(y - tp.yaw, 2 * math.pi)) < 2e-3
        assert abs(p - tp.pitch) < 2e-3 and abs(ro - tp.roll) < 2e-3
    assert np.ptp(np.unwrap(yaws)) > 0.3, "the test must actually turn"


def test_noisy_gyro_stays_within_the_noise_model():
    sc = _scenario(depth_every=0, box_every=0)
    with ChaseSim(sc, 64, 48, seed=11) as sim:
        obs = [sim.reset()] + [sim.step(_cmd(k)) for k in range(400)]
        spec, model = sim.imu_spec, sim.imu_model
    rs = _integrate_gyro(obs, "camera")
    sig = spec.gyro_noise_dps_rthz * math.pi / 180  # rad/sqrt(s): white-noise angle random walk
    b_max = spec.gyro_bias_dps * math.pi / 180 + 0.01
    worst = 0.0
    for o, r in zip(obs, rs, strict=True):
        t = o.t_us * 1e-6
        err = abs(math.remainder(matrix_to_euler(r)[0] - o.truth.camera.yaw, 2 * math.pi))
        turned = abs(o.truth.camera.yaw - obs[0].truth.camera.yaw)
        bound = b_max * t + spec.gyro_scale_tol * 2 * turned + 5 * sig * math.sqrt(t) + 2e-3
        assert err <= bound, f"t={t:.3f}: yaw error {err:.4f} rad > noise-model bound {bound:.4f}"
        worst = max(worst, err)
    # and the errors are really there (the model is not silently off)
    assert worst > 1e-3 and np.any(model.gyro_b0 != 0)


def test_accelerometer_and_gyro_reconstruct_the_flown_path(noiseless_run):
    """Strapdown integration of the noiseless IMU (gyro for attitude, accelerometer for specific
    force) reproduces the rendered positions: the accelerometer is consistent with the motion."""
    obs = noiseless_run
    tp = obs[0].truth.predator
    r = euler_to_matrix(tp.yaw, tp.pitch, tp.roll)
    p_prev2 = p_prev = tp.pos.copy()  # hovering before t = 0
    dt, g = 1e-3, np.array([0.0, 0.0, 9.81])
    pos_at = {}
    for o in obs[1:]:
        for smp in o.imu:
            w = smp["gyro_rps"]
            a = np.linalg.norm(w) * dt
            if a > 0:
                k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) * dt / a
                r = r @ (np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k)
            p = 2 * p_prev - p_prev2 + dt * dt * (r @ smp["acc_mps2"] - g)
            p_prev2, p_prev = p_prev, p
        pos_at[o.t_us] = p_prev
    flown = np.linalg.norm(obs[-1].truth.predator.pos - obs[0].truth.predator.pos)
    assert flown > 3.0
    for o in obs[1:]:
        np.testing.assert_allclose(pos_at[o.t_us], o.truth.predator.pos, atol=0.02)


def test_frame_camera_blur_is_the_mean_of_the_renders_in_its_exposure():
    with ChaseSim(_scenario(frame_exposure_s=0.01, depth_every=0, box_every=0), 64, 48) as sim:
        obs = [sim.reset()] + [sim.step(Command(4.0, 1.5, 0.0)) for _ in range(40)]
    with_frames = [o for o in obs[1:] if o.frame_rgb is not None]
    assert len(with_frames) >= 5
    for o in with_frames:
        prev = obs[o.step - 1].rgb
        expect = np.round((prev.astype(float) + o.rgb) / 2).astype(np.uint8)
        assert np.abs(o.frame_rgb.astype(int) - expect).max() <= 1
        assert not np.array_equal(o.frame_rgb, o.rgb), "turning at 1.5 rad/s must blur"


def _shift(a, b, crop=1.0):
    """Translation (dx, dy) that maps image a onto image b, by phase correlation on a central crop
    (a rotation's image flow grows like 1 + (u/f)^2 off-centre: the crop keeps it near f * angle)."""
    h, w = a.shape[:2]
    ch, cw = int(h * crop) // 2, int(w * crop) // 2
    a = a[h // 2 - ch:h // 2 + ch, w // 2 - cw:w // 2 + cw]
    b = b[h // 2 - ch:h // 2 + ch, w // 2 - cw:w // 2 + cw]
    ga = cv2.cvtColor(a, cv2.COLOR_RGB2GRAY).astype(np.float64)
    gb = cv2.cvtColor(b, cv2.COLOR_RGB2GRAY).astype(np.float64)
    win = cv2.createHanningWindow(ga.shape[::-1], cv2.CV_64F)
    (dx, dy), _ = cv2.phaseCorrelate(ga, gb, win)
    return dx, dy


def test_rendered_image_motion_matches_the_gyro_and_the_documented_signs():
    # calibrate the phase-correlation sign on a known shift first
    rng = np.random.default_rng(0)
    tex = cv2.GaussianBlur((rng.random((96, 128, 3)) * 255).astype(np.uint8), (5, 5), 1.5)
    dx, dy = _shift(tex, np.roll(tex, (2, 3), axis=(0, 1)))
    assert dx == pytest.approx(3, abs=0.2) and dy == pytest.approx(2, abs=0.2)

    sc = _scenario("urban", camera_mount="rigid", depth_every=0, box_every=0)
    with ChaseSim(sc, 160, 120, imu_noise=False) as sim:
        f = sim.f_px
        obs = [sim.reset()] + [sim.step(Command(0.0, 1.0, 0.0)) for _ in range(120)]
        # yaw left in a hover: the scene moves right by f * tan(integrated gyro z)
        a, b = obs[100], obs[110]
        ang = np.concatenate([o.imu for o in obs[101:111]])["gyro_rps"][:, 2].sum() * 1e-3
        assert ang > 0.04
        dx, dy = _shift(a.rgb, b.rgb, crop=0.4)
        assert dx == pytest.approx(f * math.tan(ang), rel=0.1), (dx, f * math.tan(ang))
        assert abs(dy) < 0.5
        flow = image_flow_rates(np.concatenate([o.imu for o in obs[101:111]])["gyro_rps"]).sum(0) * 1e-3 * f
        assert flow[0] == pytest.approx(dx, rel=0.1) and abs(flow[1]) < 0.5
        # speeding up from a hover pitches the nose down (gyro y > 0): the scene moves up
        sim.reset()
        obs = [sim.step(Command(15.0, 0.0, 0.0)) for _ in range(12)]
        ang = np.concatenate([o.imu for o in obs[2:12]])["gyro_rps"][:, 1].sum() * 1e-3
        assert ang > 0.05
        dx, dy = _shift(obs[1].rgb, obs[11].rgb, crop=0.4)
        assert dy == pytest.approx(-f * math.tan(ang), rel=0.25), (dy, -f * math.tan(ang))
        flow = image_flow_rates(np.concatenate([o.imu for o in obs[2:12]])["gyro_rps"]).sum(0) * 1e-3 * f
        assert flow[1] == pytest.approx(dy, rel=0.25)


def test_level_mount_keeps_the_airframe_pitch_out_of_the_image_and_the_gyro():
    """Speeding up pitches the airframe nose-down. With ``camera_mount: level`` the camera and its
    IMU stay level: the gyro integrates to the camera's attitude, its pitch rate stays at zero and
    the scene does not jump up in the image (the rigid mount's case is the test above)."""
    sc = _scenario("urban", camera_mount="level", depth_every=0, box_every=0)
    with ChaseSim(sc, 160, 120, imu_noise=False) as sim:
        obs = [sim.reset()] + [sim.step(Command(15.0, 0.6, 0.0)) for _ in range(40)]
    assert max(o.truth.predator.pitch for o in obs) > 0.2, "the airframe must pitch for the test to mean anything"
    assert max(abs(o.truth.predator.roll) for o in obs) > 0.02
    for o, r in zip(obs, _integrate_gyro(obs, "camera"), strict=True):
        y, p, ro = matrix_to_euler(r)
        assert abs(o.truth.camera.pitch) < 1e-9 and abs(o.truth.camera.roll) < 1e-9
        assert abs(math.remainder(y - o.truth.camera.yaw, 2 * math.pi)) < 2e-3
        assert abs(p) < 2e-3 and abs(ro) < 2e-3
    gyro = np.concatenate([o.imu for o in obs[1:]])["gyro_rps"]
    assert np.abs(gyro[:, :2]).max() < 2e-3  # int16 steps only: no pitch or roll rate
    dx, dy = _shift(obs[1].rgb, obs[11].rgb, crop=0.4)
    assert abs(dy) < 0.5, dy


def _rgb_without_prey(sim, obs):
    """Re-render the same instant with the prey moved far below the ground."""
    tp, ty = obs.truth.camera, obs.truth.prey
    sim.renderer.set_poses(tp.pos, euler_to_matrix(tp.yaw, tp.pitch, tp.roll), ty.pos - [0, 0, 500.0],
                           euler_to_matrix(ty.yaw, ty.pitch, ty.roll), sim.prey.rotor)
    return sim.renderer.render_rgb()


@pytest.mark.parametrize("name, width, height", [("default", 160, 120), ("near-fast", 160, 120), ("hall", 160, 120),
                                                 ("far", 320, 240)])
def test_truth_box_contains_every_rendered_prey_pixel(name, width, height):
    with ChaseSim(_scenario(name), width, height) as sim:
        obs = [sim.reset()] + [sim.step(_cmd(k)) for k in range(30)]
        checked = 0
        for o in obs[::6]:
            if o.truth.prey_box_px is None:
                continue
            diff = np.abs(o.rgb.astype(int) - _rgb_without_prey(sim, o).astype(int)).max(2) > 8
            ys, xs = np.nonzero(diff)
            assert xs.size > 0, "the prey is in the box but changes no pixel"
            x0, y0, x1, y1 = o.truth.prey_box_px
            assert xs.min() >= x0 and xs.max() < x1 and ys.min() >= y0 and ys.max() < y1, \
                f"rendered prey pixels outside the truth box {o.truth.prey_box_px}"
            # the box is tight: its edges are rendered prey pixels (within a pixel)
            assert xs.min() - x0 <= 1 and x1 - 1 - xs.max() <= 1 and ys.min() - y0 <= 1 and y1 - 1 - ys.max() <= 1
            u, v = o.truth.prey_center_px
            assert x0 - 2 <= u <= x1 + 2 and y0 - 2 <= v <= y1 + 2, "projected centre far from the box"
            assert o.truth.in_view
            checked += 1
        assert checked >= 2


def test_depth_is_metric_z_depth():
    with ChaseSim(_scenario("default", box_every=1), 160, 120) as sim:
        o = sim.reset()
        h, f = o.truth.predator.pos[2], sim.f_px
        assert abs(o.truth.predator.pitch) < 1e-9 and abs(o.truth.predator.roll) < 1e-9
        # bottom row sees the ground (clutter is kept away from the start): z = h f / (v - cy)
        v = H_ = 120
        expect = h * f / (v - 0.5 - H_ / 2)
        assert np.median(o.depth_m[-1]) == pytest.approx(expect, rel=0.01)
        # prey pixels are at the prey's depth (to within its size)
        assert np.all(np.abs(o.depth_m[o.prey_mask] - o.truth.prey_depth_m) < 0.35)
        assert o.depth_m.dtype == np.float32 and o.depth_m.max() <= sim.renderer.far_m


def test_two_simulators_coexist_and_closing_one_leaves_the_other_working():
    a = ChaseSim(_scenario("hall"), 64, 48)
    b = ChaseSim(_scenario("urban"), 64, 48)
    oa, ob = a.reset(), b.reset()
    a.close()
    ob2 = b.reset()
    np.testing.assert_array_equal(ob.rgb, ob2.rgb)
    assert ob2.rgb.std() > 10 and oa.rgb.std() > 10
    b.close()


def test_full_size_640x480():
    with ChaseSim(_scenario("default"), 640, 480) as sim:
        assert sim.f_px == pytest.approx(320 / math.tan(math.radians(40)))
        o = sim.reset()
        o = sim.step(Command(1.0, 0.1, 0.0))
        assert o.rgb.shape == (480, 640, 3) and o.rgb.dtype == np.uint8
        assert o.depth_m.shape == (480, 640) and o.frame_rgb is None
        x0, y0, x1, y1 = o.truth.prey_box_px
        u, v = o.truth.prey_center_px
        assert x0 <= u <= x1 and y0 <= v <= y1
        assert 10 <= x1 - x0 <= 80, "an F450-size drone 8 m away spans a few tens of pixels at 640 px"
        assert o.truth.prey_distance_m == pytest.approx(np.linalg.norm(o.truth.prey.pos - o.truth.predator.pos))


def test_closed_loop_pursuit_on_truth_keeps_the_prey_in_view():
    """The command signs agree with the image: steering toward the prey's pixel keeps it in view."""
    sc = _scenario("evasive", depth_every=0, box_every=0)
    with ChaseSim(sc, 64, 48) as sim:
        o, cmd, seen, dist = sim.reset(), Command(), 0, []
        for _ in range(400):
            o = sim.step(cmd)
            u, v = o.truth.prey_center_px
            seen += o.truth.in_view
            ex, ey = (u - 32) / sim.f_px, (v - 24) / sim.f_px
            # image x right -> yaw right (negative rate); image y down -> descend (negative climb)
            cmd = Command(float(np.clip(1.5 * (o.truth.prey_distance_m - 4.0), 0, 12)), -3.0 * ex, -3.0 * ey)
            dist.append(o.truth.prey_distance_m)
    assert seen >= 380 and max(dist) < 9.0, (seen, max(dist))
    # and the same controller with the yaw sign flipped loses the prey
    with ChaseSim(sc, 64, 48) as sim:
        o, cmd, seen = sim.reset(), Command(), 0
        for _ in range(400):
            o = sim.step(cmd)
            u, v = o.truth.prey_center_px
            seen += o.truth.in_view
            cmd = Command(2.0, +3.0 * (u - 32) / sim.f_px, 0.0)
    assert seen < 250, seen


def test_layout_seed_pins_the_scene_while_the_seed_still_varies_the_run():
    sc = dataclasses.replace(_scenario("urban", depth_every=0, box_every=0), layout_seed=42)
    with ChaseSim(sc, 64, 48, seed=1) as a, ChaseSim(sc, 64, 48, seed=2) as b:
        oa, ob = a.reset(), b.reset()
        np.testing.assert_array_equal(oa.rgb, ob.rgb)  # same layout, same start geometry
        assert a.prey_params.speed_mps != b.prey_params.speed_mps
        assert a.scene.n_clutter == b.scene.n_clutter
    dense = dataclasses.replace(sc, clutter=2.0)
    with ChaseSim(dense, 64, 48) as c:
        assert c.scene.n_clutter > a.scene.n_clutter


def test_the_prey_steers_around_buildings_and_hidden_prey_is_not_in_view():
    """near-fast seed 0 weaves into a building at 4.75 s unless it avoids it (it did, before the
    obstacle avoidance: 21 % of its chase inside walls, where no camera can see it)."""
    with ChaseSim(_scenario("near-fast", depth_every=0, box_every=0), 64, 48, seed=0) as sim:
        o = sim.reset()
        for _ in range(int(6.0 * sim.render_hz)):
            o = sim.step(Command(0.0, 0.0, 0.0))
            assert sim.obstacles.containing(o.truth.prey.pos).size == 0, f"prey inside a wall at {o.t_us} us"
            u, v = o.truth.prey_center_px
            fov = o.truth.prey_depth_m > 0 and 0 <= u < 64 and 0 <= v < 48
            assert o.truth.in_view == (fov and not o.truth.occluded)
        assert sim.stats["prey_obstacle_turns"] >= 1 and sim.stats["prey_inside_obstacle_steps"] == 0
        assert sim.stats["predator_inside_obstacle_steps"] == 0  # it hovers at the start, in the street
