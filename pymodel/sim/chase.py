"""The closed-loop chase simulator: ``ChaseSim(scenario).step(Command) -> Observation``.

Time base: integer microseconds. Render step n is at t_n = round(n * 1e6 / render_hz); IMU tick k
at k * 1e6 / imu_hz. Between two render steps the predator and prey are integrated sub-step by
sub-step, splitting at every IMU tick and at the render time, with the step's command held.
The IMU's ideal values come from the very poses that are rendered (finite differences of the
tick poses: gyro = log(R_{k-1}^T R_k) / dt, accelerometer = R_k^T (second difference of position
+ g z)), so integrating the noiseless gyro reproduces the rendered attitude exactly; the error
model (pymodel.sim.imu) is then applied.

IMU axes = camera FLU: x forward (the optical axis), y left, z up; the IMU sits on the camera, which is
the airframe's body frame with the rigid mount (``predator.camera_mount``). For the camera:
gyro z > 0 (yaw left) moves the scene RIGHT in the image (+x flow ~ +f * gyro_z near the centre);
gyro y > 0 (pitch nose down) moves the scene UP (-y flow ~ -f * gyro_y); gyro x is roll about
the optical axis. Image x is to the right, y down, f = (W/2) / tan(40 deg).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from pymodel.sim.imu import IMU_DTYPE, PRESETS, ImuModel
from pymodel.sim.kinematics import GRAVITY, body_rate, euler_to_matrix, matrix_to_euler, matrix_to_quat
from pymodel.sim.predator import Command, PredatorState, ResponseModel, step_predator
from pymodel.sim.prey import PreyMotion, PreyParams, PreyState
from pymodel.sim.render import SceneRenderer
from pymodel.sim.scenario import Scenario
from pymodel.sim.scenes import build_scene, camera_focal_px, environment_origin


@dataclass(frozen=True)
class Pose:
    """World pose: position (m), quaternion (w, x, y, z), and Euler angles (rad, see kinematics)."""

    pos: np.ndarray
    quat: np.ndarray
    yaw: float
    pitch: float
    roll: float

    @staticmethod
    def from_rotation(pos: np.ndarray, r: np.ndarray) -> Pose:
        y, p, ro = matrix_to_euler(r)
        return Pose(np.array(pos, float), matrix_to_quat(r), y, p, ro)


@dataclass(frozen=True)
class Truth:
    prey_center_px: tuple[float, float]  # pinhole projection of the prey centre (may lie outside)
    prey_box_px: tuple[int, int, int, int] | None  # x0, y0, x1, y1 (x1, y1 exclusive) or None
    box_rendered: bool  # False: no segmentation render this step, prey_box_px is None for that reason
    prey_pixels: int  # visible prey pixels in the segmentation (0 if not rendered)
    in_view: bool  # projected centre in front of the camera, inside the image, and not occluded
    occluded: bool  # a scene geom lies on the sight line from the camera to the prey's centre
    prey_distance_m: float  # Euclidean distance camera -> prey centre
    prey_depth_m: float  # z-depth along the optical axis (negative: behind)
    predator: Pose  # the airframe
    camera: Pose  # the camera and its IMU (body FLU axes): the airframe's pose, levelled by a level mount
    prey: Pose
    predator_velocity_mps: np.ndarray
    prey_velocity_mps: np.ndarray


@dataclass(frozen=True)
class Observation:
    step: int
    t_us: int
    rgb: np.ndarray  # (H, W, 3) uint8: every step, the event emulator's input
    frame_rgb: np.ndarray | None  # 30 Hz frame camera (motion-blurred over its exposure) or None
    frame_t_us: int | None  # exposure end of frame_rgb
    depth_m: np.ndarray | None  # (H, W) float32 metric z-depth, far plane for sky; None if not rendered
    depth_t_us: int | None  # time of the latest depth image (the one returned, or the last one)
    imu: np.ndarray  # IMU_DTYPE samples with t in (previous step, this step]
    imu_gyro_lsb_per_dps: float
    imu_acc_lsb_per_g: float
    v_forward_mps: float  # flight controller's forward-speed estimate (noisy)
    truth: Truth
    prey_mask: np.ndarray | None = field(default=None, repr=False)  # (H, W) bool when rendered
    done: bool = False  # t_us >= duration


def image_flow_rates(gyro_rps: np.ndarray) -> np.ndarray:
    """(..., 3) body rates -> (..., 2) rotational image-flow rates (x right, y down) in rad/s at the
    image centre: multiply by f_px for pixels per second. Yaw left (gyro z > 0) moves the scene
    right; pitch nose-down (gyro y > 0) moves it up. This is the sign the SNN's ego-motion term needs."""
    g = np.asarray(gyro_rps, float)
    return np.stack([g[..., 2], -g[..., 1]], axis=-1)


def _unit(yaw: float, pitch_up: float = 0.0) -> np.ndarray:
    return np.array([math.cos(yaw) * math.cos(pitch_up), math.sin(yaw) * math.cos(pitch_up), math.sin(pitch_up)])


class ChaseSim:
    """Deterministic prey-predator chase in one scenario. Same scenario + seed -> identical outputs."""

    def __init__(self, scenario: Scenario, width: int = 640, height: int = 480, seed: int | None = None,
                 imu_noise: bool | None = None):
        if width < 16 or height < 16:
            raise ValueError(f"image size {width}x{height} is too small (>= 16 x 16)")
        self.scenario, self.width, self.height = scenario, width, height
        self.seed = scenario.seed if seed is None else int(seed)
        sc = scenario
        self.origin = environment_origin(sc.environment)
        heading = math.radians(sc.predator.heading_deg)
        self._pred_start = np.array([self.origin[0], self.origin[1], sc.predator.altitude_m])
        bearing = heading + math.radians(sc.prey.bearing_deg)
        self._prey_start = self._pred_start + sc.prey.distance_m * _unit(bearing) + np.array([0, 0, sc.prey.elevation_m])
        keep = [(self._pred_start[0], self._pred_start[1], 6.0), (self._prey_start[0], self._prey_start[1], 6.0),
                (0.5 * (self._pred_start[0] + self._prey_start[0]), 0.5 * (self._pred_start[1] + self._prey_start[1]), 4.0)]
        layout = self.seed if sc.layout_seed < 0 else sc.layout_seed
        self.scene = build_scene(sc.environment, layout, width, height, sc.clutter, keep)
        self.renderer = SceneRenderer(self.scene, width, height)
        self.obstacles = self.renderer.static_boxes(min_top_m=self.scene.bounds[4])  # what reaches the flight box
        self._apply_lighting()
        self.f_px = camera_focal_px(width)
        self.response = ResponseModel(
            tau_v_s=sc.predator.tau_v_s, tau_yaw_s=sc.predator.tau_yaw_s, tau_climb_s=sc.predator.tau_climb_s,
            tau_tilt_s=sc.predator.tau_tilt_s, v_max_mps=sc.predator.v_max_mps, acc_max_mps2=sc.predator.acc_max_mps2,
            yaw_rate_max_rps=sc.predator.yaw_rate_max_rps, climb_max_mps=sc.predator.climb_max_mps,
            drag_per_s=sc.predator.drag_per_s)
        spec = PRESETS[sc.sensors.imu]
        use_noise = sc.sensors.imu_noise if imu_noise is None else imu_noise
        self.imu_spec = spec if use_noise else spec.noiseless()
        self.render_hz = sc.sensors.render_hz
        self.imu_hz = sc.sensors.imu_hz
        self.imu_tick_us = 1_000_000 // self.imu_hz
        self.n_steps = int(math.floor(sc.duration_s * self.render_hz + 1e-9))
        self._blur_n = max(1, int(round(sc.sensors.frame_exposure_s * self.render_hz)))
        self.stats: dict[str, int] = {}
        self._started = False

    # --- set-up -----------------------------------------------------------------------------
    def _apply_lighting(self) -> None:
        lt = self.scenario.lighting
        self.renderer.set_lighting(lt.sun_azimuth_deg, lt.sun_elevation_deg, lt.sun_intensity, lt.ambient)
        self.renderer.set_prey_palette(self.scenario.prey.palette)

    def time_us(self, n: int) -> int:
        return int(round(n * 1_000_000 / self.render_hz))

    def reset(self) -> Observation:
        """Start (or restart) the chase: same seed -> the same run."""
        sc = self.scenario
        ss = np.random.SeedSequence([self.seed, 0x5EED])
        r_speed, r_prey, r_imu, r_vel = (np.random.default_rng(s) for s in ss.spawn(4))
        lo, hi = sc.prey.speed_mps
        speed = float(r_speed.uniform(lo, hi)) if hi > lo else lo
        los = math.atan2(self._prey_start[1] - self._pred_start[1], self._prey_start[0] - self._pred_start[0])
        direction = _unit(los + math.radians(sc.prey.heading_deg))
        pp = sc.prey
        self.prey_params = PreyParams(
            pattern=pp.pattern, speed_mps=speed, direction=tuple(direction), amplitude_m=pp.amplitude_m,
            period_s=pp.period_s, radius_m=pp.radius_m, climb_deg=pp.climb_deg, noise_mps=pp.noise_mps,
            evade_radius_m=pp.evade_radius_m, jink_min_s=pp.jink_min_s, jink_max_s=pp.jink_max_s,
            speed_range=pp.speed_mps, acc_max_mps2=pp.acc_max_mps2, rotor_hz=pp.rotor_hz)
        self.prey_motion = PreyMotion(self.prey_params, r_prey, self.scene.bounds, self.obstacles)
        heading = math.radians(sc.predator.heading_deg)
        self.pred = PredatorState(self._pred_start.copy(), heading, v_f=sc.predator.initial_speed_mps)
        v0 = speed * direction if pp.pattern != "circular" else speed * _unit(math.atan2(direction[1], direction[0]))
        self.prey = PreyState(self._prey_start.copy(), v0.copy(), math.atan2(v0[1], v0[0]))
        self.imu_model = ImuModel(self.imu_spec, self.imu_hz, r_imu)
        self._r_vel = r_vel
        self.t_us = 0
        self.n = 0
        v_world = self._pred_velocity_world()
        dt = self.imu_tick_us * 1e-6
        r0 = self._camera_rotation()
        # tick history (pose at the last two ticks) for the finite differences: steady flight before t = 0
        self._tick_pos = deque([self.pred.pos - 2 * dt * v_world, self.pred.pos - dt * v_world, self.pred.pos.copy()], maxlen=3)
        self._tick_r = r0.copy()
        self._prev_vel = v_world.copy()
        self._next_frame_us = 0
        self._recent = deque(maxlen=self._blur_n)
        self._last_depth_t: int | None = None
        self.stats = {"geofence_substeps": 0, "imu_saturated": 0, "prey_reflections": 0, "prey_obstacle_turns": 0,
                      "prey_inside_obstacle_steps": 0, "predator_inside_obstacle_steps": 0, "prey_occluded_steps": 0,
                      "frames": 0, "depth_renders": 0, "box_renders": 0}
        self._started = True
        return self._observe(np.zeros(0, IMU_DTYPE))

    def _camera_rotation(self) -> np.ndarray:
        """World rotation of the camera and of the IMU on it (as the DAVIS346 carries its IMU): the
        airframe's, or with ``camera_mount: level`` only its heading, a gimbal cancelling pitch and
        roll. Accelerating pitches a multirotor nose-down, which a rigid camera turns into a scene
        that jumps up in the image; the gimbal keeps that motion out of the image and the gyro."""
        if self.scenario.predator.camera_mount == "level":
            return euler_to_matrix(self.pred.yaw, 0.0, 0.0)
        return self.pred.rotation()

    def _pred_velocity_world(self) -> np.ndarray:
        s = self.pred
        return np.array([s.v_f * math.cos(s.yaw), s.v_f * math.sin(s.yaw), s.v_z])

    # --- stepping ---------------------------------------------------------------------------
    def step(self, cmd: Command) -> Observation:
        """Advance one render step (1 / render_hz) under ``cmd`` and observe."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        t0, t1 = self.t_us, self.time_us(self.n + 1)
        first_tick = (t0 // self.imu_tick_us + 1) * self.imu_tick_us
        times = list(range(first_tick, t1 + 1, self.imu_tick_us))
        if not times or times[-1] != t1:
            times.append(t1)
        ticks_t, gyro, acc = [], [], []
        t = t0
        for tn in times:
            dt = (tn - t) * 1e-6
            pred_before = self.pred.pos.copy()
            self.pred, hit = step_predator(self.pred, cmd, self.response, dt, self.scene.bounds)
            self.stats["geofence_substeps"] += int(hit)
            self.prey = self.prey_motion.step(self.prey, t * 1e-6, dt, pred_before)
            t = tn
            if tn % self.imu_tick_us == 0:
                g, a = self._ideal_imu()
                ticks_t.append(tn)
                gyro.append(g)
                acc.append(a)
        self.t_us = t1
        self.n += 1
        imu = self.imu_model.measure(np.asarray(ticks_t, np.int64), np.asarray(gyro).reshape(-1, 3),
                                     np.asarray(acc).reshape(-1, 3))
        self.stats["imu_saturated"] = self.imu_model.saturated
        self.stats["prey_reflections"] = self.prey_motion.reflections
        self.stats["prey_obstacle_turns"] = self.prey_motion.obstacle_turns
        self.stats["prey_inside_obstacle_steps"] += int(len(self.obstacles.containing(self.prey.pos)) > 0)
        # the predator does not avoid obstacles (its pursuit has no map): count its flights through them
        self.stats["predator_inside_obstacle_steps"] += int(len(self.obstacles.containing(self.pred.pos)) > 0)
        return self._observe(imu)

    def _ideal_imu(self) -> tuple[np.ndarray, np.ndarray]:
        dt = self.imu_tick_us * 1e-6
        r = self._camera_rotation()
        gyro = body_rate(self._tick_r, r, dt)
        self._tick_pos.append(self.pred.pos.copy())
        p2, p1, p0 = self._tick_pos
        acc_world = (p0 - 2 * p1 + p2) / (dt * dt)
        acc = r.T @ (acc_world + np.array([0.0, 0.0, GRAVITY]))
        self._tick_r = r
        return gyro, acc

    # --- observing --------------------------------------------------------------------------
    def _observe(self, imu: np.ndarray) -> Observation:
        sc, n, t = self.scenario.sensors, self.n, self.t_us
        pred_r, prey_r = self.pred.rotation(), self.prey.rotation()
        ren = self.renderer
        ren.set_poses(self.pred.pos, self._camera_rotation(), self.prey.pos, prey_r, self.prey.rotor)
        rgb = ren.render_rgb()
        want_depth = sc.depth_every > 0 and n % sc.depth_every == 0
        want_box = sc.box_every > 0 and n % sc.box_every == 0
        depth = mask = None
        if want_depth or want_box:
            depth, mask = ren.render_labels(want_depth)
            if want_depth:
                self._last_depth_t = t
                self.stats["depth_renders"] += 1
            if want_box:
                self.stats["box_renders"] += 1
            else:
                mask = None
        self._recent.append(rgb)
        frame = frame_t = None
        if t >= self._next_frame_us:
            frame = rgb if len(self._recent) == 1 else np.mean(np.stack(self._recent), 0).round().astype(np.uint8)
            frame_t = t
            self.stats["frames"] += 1
            k = self.stats["frames"]
            self._next_frame_us = int(round(k * 1_000_000 / sc.frame_hz))
        cam_pos, cam_r = ren.camera_pose()
        truth = self._truth(cam_pos, cam_r, pred_r, prey_r, mask, want_box)
        # the estimate tracks the flown velocity (last tick interval), horizontal, along the heading
        p1, p0 = self._tick_pos[1], self._tick_pos[2]
        v_fly = (p0 - p1) / (self.imu_tick_us * 1e-6)
        v_true = float(v_fly[0] * math.cos(self.pred.yaw) + v_fly[1] * math.sin(self.pred.yaw))
        v_fwd = v_true + float(self._r_vel.normal(0.0, self.scenario.predator.velocity_noise_mps))
        return Observation(
            step=n, t_us=t, rgb=rgb, frame_rgb=frame, frame_t_us=frame_t, depth_m=depth,
            depth_t_us=self._last_depth_t, imu=imu, imu_gyro_lsb_per_dps=self.imu_spec.gyro_lsb_per_dps,
            imu_acc_lsb_per_g=self.imu_spec.acc_lsb_per_g, v_forward_mps=v_fwd, truth=truth, prey_mask=mask,
            done=n >= self.n_steps)

    def project(self, point_world: np.ndarray, cam_pos: np.ndarray | None = None,
                cam_r: np.ndarray | None = None) -> tuple[float, float, float]:
        """Pinhole projection (u, v, z-depth) of a world point; u right, v down, pixel j spans [j, j+1)."""
        if cam_pos is None or cam_r is None:
            cam_pos, cam_r = self.renderer.camera_pose()
        pc = cam_r.T @ (np.asarray(point_world, float) - cam_pos)
        z = -pc[2]
        if abs(z) < 1e-9:
            z = 1e-9
        return self.width / 2 + self.f_px * pc[0] / z, self.height / 2 - self.f_px * pc[1] / z, float(z)

    def _truth(self, cam_pos, cam_r, pred_r, prey_r, mask, rendered) -> Truth:
        u, v, z = self.project(self.prey.pos, cam_pos, cam_r)
        occluded = self.renderer.prey_occluded(cam_pos)
        self.stats["prey_occluded_steps"] += int(occluded)
        in_view = bool(z > 0 and 0 <= u < self.width and 0 <= v < self.height and not occluded)
        box, npx = None, 0
        if mask is not None:
            rows = np.flatnonzero(mask.any(1))
            if rows.size:
                cols = np.flatnonzero(mask.any(0))
                box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
                npx = int(np.count_nonzero(mask[rows[0]:rows[-1] + 1]))
        return Truth(
            prey_center_px=(float(u), float(v)), prey_box_px=box, box_rendered=rendered, prey_pixels=npx,
            in_view=in_view, occluded=occluded, prey_distance_m=float(np.linalg.norm(self.prey.pos - cam_pos)),
            prey_depth_m=z,
            predator=Pose.from_rotation(self.pred.pos, pred_r),
            camera=Pose.from_rotation(self.pred.pos, self._camera_rotation()), prey=Pose.from_rotation(self.prey.pos, prey_r),
            predator_velocity_mps=self._pred_velocity_world(), prey_velocity_mps=self.prey.vel.copy())

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self) -> ChaseSim:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
