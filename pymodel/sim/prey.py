"""Prey motion patterns: a desired velocity per pattern, followed by a quadrotor-like response.

Patterns (s = speed drawn from the scenario's range, d = initial travel direction, n = the
horizontal direction 90 deg left of d, t = time since start):
- straight:    v* = s d
- diagonal:    v* = s (cos e d + sin e z) + u,  u uniform in [-noise, noise]^3, redrawn every
               0.25 s (the authors' "constant drift + uniform noise"); e = climb angle
- sinusoidal:  v* = s d + A w cos(w t) n,  w = 2 pi / period  (weaving of amplitude A metres)
- circular:    v* = s (cos(w t) d + sin(w t) n),  w = s / radius
- evasive:     jinks: every U(jink_min, jink_max) s a new direction (yaw +-40..110 deg, climb
               +-25 deg) and a new speed from the range; within evade_radius of the predator the
               prey also breaks sideways, perpendicular to the line of sight.
The velocity follows v* with a first-order lag (tau) and an acceleration limit; the airframe yaws
toward its horizontal velocity and tilts to produce its acceleration plus drag (thrust = body z).
Near the flight box edges the travel direction is reflected (the prey stays in the scene), and so
it is where the path ahead would enter a solid obstacle (a building, a tree, a rack: their bounding
boxes grown by a clearance): the prey turns away from the face, as a drone with obstacle avoidance
would, instead of flying through walls. The look-ahead is the distance it needs to reverse at its
acceleration limit, plus its velocity lag.
Rotors spin at a *rendered* rate (rotor_hz) low enough not to alias at the render rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pymodel.sim.kinematics import GRAVITY, euler_to_matrix, lag, wrap_angle
from pymodel.sim.obstacles import Obstacles
from pymodel.sim.scenes import ROTOR_DIRECTIONS

PATTERNS = ("straight", "diagonal", "sinusoidal", "circular", "evasive")


@dataclass(frozen=True)
class PreyParams:
    pattern: str
    speed_mps: float
    direction: tuple[float, float, float]  # unit vector, world frame
    amplitude_m: float = 1.5
    period_s: float = 2.5
    radius_m: float = 4.0
    climb_deg: float = 15.0
    noise_mps: float = 0.5
    evade_radius_m: float = 6.0
    jink_min_s: float = 0.6
    jink_max_s: float = 1.6
    speed_range: tuple[float, float] = (0.0, 0.0)
    tau_s: float = 0.25
    acc_max_mps2: float = 8.0
    drag_per_s: float = 0.3
    rotor_hz: float = 18.0
    clearance_m: float = 1.2  # prey centre to an obstacle's box: its 0.35 m half-span plus a safety gap


@dataclass
class PreyState:
    pos: np.ndarray
    vel: np.ndarray
    yaw: float
    pitch: float = 0.0
    roll: float = 0.0
    rotor: np.ndarray = field(default_factory=lambda: np.zeros(4))

    def rotation(self) -> np.ndarray:
        return euler_to_matrix(self.yaw, self.pitch, self.roll)


class PreyMotion:
    """Stateful pattern generator (the evasive jink schedule and the diagonal noise are random)."""

    def __init__(self, p: PreyParams, rng: np.random.Generator,
                 bounds: tuple[float, float, float, float, float, float], obstacles: Obstacles | None = None):
        self.p, self.rng, self.bounds = p, rng, bounds
        self.obstacles = (obstacles or Obstacles.none()).inflated(p.clearance_m)
        d = np.asarray(p.direction, float)
        self.d = d / max(np.linalg.norm(d), 1e-9)
        self.speed = p.speed_mps
        self.noise = np.zeros(3)
        self.next_noise_t = 0.0
        self.next_jink_t = 0.0 if p.pattern != "evasive" else float(rng.uniform(p.jink_min_s, p.jink_max_s))
        self.break_sign = 1.0
        self.reflections = 0
        self.obstacle_turns = 0

    def _lateral(self) -> np.ndarray:
        h = np.array([self.d[0], self.d[1], 0.0])
        nh = np.linalg.norm(h)
        h = h / nh if nh > 1e-9 else np.array([1.0, 0.0, 0.0])
        return np.array([-h[1], h[0], 0.0]), h

    def desired_velocity(self, t: float, pos: np.ndarray, predator_pos: np.ndarray) -> np.ndarray:
        p = self.p
        n, h = self._lateral()
        s = self.speed
        if p.pattern == "straight":
            v = s * self.d
        elif p.pattern == "diagonal":
            if t >= self.next_noise_t:
                self.noise = self.rng.uniform(-p.noise_mps, p.noise_mps, 3)
                self.next_noise_t = t + 0.25
            e = math.radians(p.climb_deg)
            v = s * (math.cos(e) * h + math.sin(e) * np.array([0.0, 0.0, 1.0])) + self.noise
        elif p.pattern == "sinusoidal":
            w = 2 * math.pi / p.period_s
            v = s * self.d + p.amplitude_m * w * math.cos(w * t) * n
        elif p.pattern == "circular":
            w = s / p.radius_m
            v = s * (math.cos(w * t) * h + math.sin(w * t) * n)
        elif p.pattern == "evasive":
            if t >= self.next_jink_t:
                turn = self.rng.uniform(math.radians(40), math.radians(110)) * self.rng.choice([-1.0, 1.0])
                climb = self.rng.uniform(-math.radians(25), math.radians(25))
                yaw = math.atan2(h[1], h[0]) + turn
                self.d = np.array([math.cos(yaw) * math.cos(climb), math.sin(yaw) * math.cos(climb), math.sin(climb)])
                lo, hi = p.speed_range
                self.speed = float(self.rng.uniform(lo, hi)) if hi > lo else self.speed
                self.break_sign = float(self.rng.choice([-1.0, 1.0]))
                self.next_jink_t = t + float(self.rng.uniform(p.jink_min_s, p.jink_max_s))
            v = self.speed * self.d
            los = pos - predator_pos
            dist = float(np.linalg.norm(los))
            if dist < p.evade_radius_m and dist > 1e-6:
                side = np.cross(los / dist, np.array([0.0, 0.0, 1.0]))
                ns = np.linalg.norm(side)
                if ns > 1e-6:
                    v = 0.4 * v + 0.9 * self.speed * self.break_sign * side / ns
        else:  # validated by the scenario loader; this is a programming error
            raise ValueError(f"unknown prey pattern {p.pattern!r}")
        return self._avoid_obstacles(pos, self._keep_inside(pos, v))

    def _keep_inside(self, pos: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Reflect the travel direction at the flight-box edges (margin 5 m horizontally, 0.5 m vertically)."""
        lo = np.array([self.bounds[0] + 5, self.bounds[2] + 5, self.bounds[4] + 0.5])
        hi = np.array([self.bounds[1] - 5, self.bounds[3] - 5, self.bounds[5] - 0.5])
        v = v.copy()
        for k in range(3):
            if pos[k] < lo[k] and v[k] < 0:
                v[k], self.d[k] = -v[k], abs(self.d[k])
                self.reflections += 1
            elif pos[k] > hi[k] and v[k] > 0:
                v[k], self.d[k] = -v[k], -abs(self.d[k])
                self.reflections += 1
        return v

    def _avoid_obstacles(self, pos: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Reflect the velocity (and the travel direction) off the first obstacle face the path ahead
        enters; inside a grown box, point the velocity out through the nearest face. Up to three
        faces per call, for corners between buildings."""
        obs = self.obstacles
        if len(obs) == 0:
            return v
        v = v.copy()
        for _ in range(3):
            speed = float(np.linalg.norm(v))
            if speed < 1e-6:
                break
            inside = obs.containing(pos)
            if inside.size:
                k = int(inside[0])
                depth = np.concatenate([pos - obs.lo[k], obs.hi[k] - pos])  # to each face: -x -y -z +x +y +z
                face = int(np.argmin(depth))
                axis, out = face % 3, (1.0 if face >= 3 else -1.0)
                if v[axis] * out >= 0:
                    break  # already leaving
            else:
                look = speed * self.p.tau_s + speed * speed / (2.0 * self.p.acc_max_mps2)
                hit = obs.first_hit(pos, v / speed, look)
                if hit is None:
                    break
                axis = hit[1]
                out = -math.copysign(1.0, v[axis])
            v[axis] = -v[axis]
            self.obstacle_turns += int(self.d[axis] * out < 0)  # the travel direction turns (once per face)
            self.d[axis] = out * abs(self.d[axis])
        return v

    def step(self, s: PreyState, t: float, dt: float, predator_pos: np.ndarray) -> PreyState:
        """Advance by dt under the pattern's desired velocity at time t (seconds since start)."""
        if dt <= 0:
            return s
        p = self.p
        v_t = self.desired_velocity(t, s.pos, predator_pos)
        v_new = np.array([lag(s.vel[k], v_t[k], p.tau_s, dt) for k in range(3)])
        dv = v_new - s.vel
        ndv = float(np.linalg.norm(dv))
        if ndv > p.acc_max_mps2 * dt:
            dv *= p.acc_max_mps2 * dt / ndv
            v_new = s.vel + dv
        acc = dv / dt
        pos = s.pos + 0.5 * (s.vel + v_new) * dt
        vh = math.hypot(v_new[0], v_new[1])
        yaw = s.yaw
        if vh > 0.3:
            err = wrap_angle(math.atan2(v_new[1], v_new[0]) - s.yaw)
            yaw = s.yaw + max(-4.0 * dt, min(4.0 * dt, err * (1 - math.exp(-dt / 0.2))))
        cy, sy = math.cos(yaw), math.sin(yaw)
        a_eff = acc + p.drag_per_s * v_new  # thrust must also cancel drag
        a_fwd = a_eff[0] * cy + a_eff[1] * sy
        a_left = -a_eff[0] * sy + a_eff[1] * cy
        tmax = math.radians(35)
        pitch_t = max(-tmax, min(tmax, math.atan(a_fwd / GRAVITY)))
        roll_t = max(-tmax, min(tmax, -math.atan(a_left / GRAVITY)))
        rotor = s.rotor + np.asarray(ROTOR_DIRECTIONS, float) * (2 * math.pi * p.rotor_hz * dt)
        return PreyState(pos, v_new, wrap_angle(yaw), lag(s.pitch, pitch_t, 0.08, dt),
                         lag(s.roll, roll_t, 0.08, dt), np.mod(rotor, 2 * math.pi))
