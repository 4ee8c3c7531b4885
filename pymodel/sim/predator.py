"""Predator flight dynamics: how the airframe responds to (forward speed, yaw rate, climb rate).

Response model (what a velocity-mode multirotor flight controller does, reduced to its time
constants), integrated exactly for a command held over each sub-step dt:

    v_f   -> first-order lag to clip(v_cmd, v_min, v_max), time constant tau_v, |dv_f/dt| <= a_max
    r     -> first-order lag to clip(r_cmd, +-r_max),       time constant tau_r, |dr/dt| <= yaw_acc_max
    v_z   -> first-order lag to clip(climb_cmd, +-vz_max),  time constant tau_z
    tilt  -> the airframe tilts to produce the acceleration (thrust along body z):
             pitch* = atan((a_f + c_d v_f) / g)   (nose down to speed up and against drag)
             roll*  = -atan(v_f * r / g)     (bank into the turn: the centripetal acceleration)
             both clipped to +-tilt_max and followed with time constant tau_tilt
    position: d/dt (x, y) = v_f (cos yaw, sin yaw), dz/dt = v_z;  yaw integrates r.

With a rigid camera mount (``predator.camera_mount: rigid``) the tilt shows up in the images and in
the gyro, ego-motion the SNN has to reject; the default level mount keeps it out
(pymodel/sim/chase.py). A geofence keeps the drone inside the scene's flight box (the position is
clamped; clamped sub-steps are counted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pymodel.sim.kinematics import GRAVITY, euler_to_matrix, lag


@dataclass(frozen=True)
class Command:
    """Flight-controller set-points: forward speed (m/s), yaw rate (rad/s, + = left), climb (m/s, + = up)."""

    v_forward_mps: float = 0.0
    yaw_rate_rps: float = 0.0
    climb_rate_mps: float = 0.0


@dataclass(frozen=True)
class ResponseModel:
    """Time constants and limits of the predator's response (documented defaults, scenario-settable)."""

    tau_v_s: float = 0.4
    tau_yaw_s: float = 0.08
    tau_climb_s: float = 0.3
    tau_tilt_s: float = 0.08
    v_min_mps: float = -2.0
    v_max_mps: float = 15.0
    acc_max_mps2: float = 6.0
    yaw_rate_max_rps: float = 3.0
    yaw_acc_max_rps2: float = 25.0
    climb_max_mps: float = 3.0
    tilt_max_rad: float = math.radians(30.0)
    drag_per_s: float = 0.25  # linear drag / mass: the steady forward tilt at cruise speed


@dataclass
class PredatorState:
    pos: np.ndarray  # world position of the body (and camera) origin, m
    yaw: float
    pitch: float = 0.0
    roll: float = 0.0
    v_f: float = 0.0  # speed along the heading, m/s
    yaw_rate: float = 0.0  # d(yaw)/dt, rad/s
    v_z: float = 0.0

    def rotation(self) -> np.ndarray:
        return euler_to_matrix(self.yaw, self.pitch, self.roll)

    def copy(self) -> PredatorState:
        return PredatorState(self.pos.copy(), self.yaw, self.pitch, self.roll, self.v_f, self.yaw_rate, self.v_z)


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def step_predator(s: PredatorState, cmd: Command, m: ResponseModel, dt: float,
                  bounds: tuple[float, float, float, float, float, float]) -> tuple[PredatorState, bool]:
    """Advance the state by dt seconds under a held command. Returns (new state, geofence hit)."""
    if dt <= 0:
        return s.copy(), False
    v_t = _clip(cmd.v_forward_mps, m.v_min_mps, m.v_max_mps)
    v_new = lag(s.v_f, v_t, m.tau_v_s, dt)
    dv_max = m.acc_max_mps2 * dt
    v_new = _clip(v_new, s.v_f - dv_max, s.v_f + dv_max)
    r_t = _clip(cmd.yaw_rate_rps, -m.yaw_rate_max_rps, m.yaw_rate_max_rps)
    r_new = lag(s.yaw_rate, r_t, m.tau_yaw_s, dt)
    dr_max = m.yaw_acc_max_rps2 * dt
    r_new = _clip(r_new, s.yaw_rate - dr_max, s.yaw_rate + dr_max)
    vz_new = lag(s.v_z, _clip(cmd.climb_rate_mps, -m.climb_max_mps, m.climb_max_mps), m.tau_climb_s, dt)
    a_f = (v_new - s.v_f) / dt
    pitch_t = _clip(math.atan((a_f + m.drag_per_s * v_new) / GRAVITY), -m.tilt_max_rad, m.tilt_max_rad)
    roll_t = _clip(-math.atan(v_new * r_new / GRAVITY), -m.tilt_max_rad, m.tilt_max_rad)
    yaw_new = s.yaw + 0.5 * (s.yaw_rate + r_new) * dt  # trapezoid: exact for a linear rate ramp
    yaw_mid = 0.5 * (s.yaw + yaw_new)
    v_mid = 0.5 * (s.v_f + v_new)
    pos = s.pos + dt * np.array([v_mid * math.cos(yaw_mid), v_mid * math.sin(yaw_mid), 0.5 * (s.v_z + vz_new)])
    lo = np.array([bounds[0], bounds[2], bounds[4]])
    hi = np.array([bounds[1], bounds[3], bounds[5]])
    clamped = np.clip(pos, lo, hi)
    hit = bool(np.any(clamped != pos))
    new = PredatorState(clamped, yaw_new, lag(s.pitch, pitch_t, m.tau_tilt_s, dt),
                        lag(s.roll, roll_t, m.tau_tilt_s, dt), v_new, r_new, vz_new)
    return new, hit
