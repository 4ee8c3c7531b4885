"""Pursuit controller: fused target position -> predator commands (algorithm.md section 5).

The closed loop gives it, with `--pursuit track` (the default of the CLIs), the target track's
last accepted position (pymodel/app/target_track.py) or, without a track, the last fused
position; with `--pursuit authors`, the last fused position, whatever it is.

Yaw rate is proportional to the horizontal bearing error of the valid position, climb rate to the
vertical one, forward speed follows the distance proxy (the CNN box area: a small box means far,
fly faster). The authors' law lowers the speed linearly with the area down to `v_near_mps` at
`near_area_px`, so the predator closes in at nearly full speed until the prey is a metre or two
away, where its bearing changes faster than the predator can turn (and an evading prey breaks
away: pymodel/sim/prey.py). With `standoff_m` > 0 the speed holds a range instead: the box area
falls with the square of the range, range = f_px * sqrt(`prey_area_m2` / area), and the speed is
`k_range_per_s` times the range beyond the standoff, from -`v_back_mps` (backing off) to
`v_far_mps`. Without a valid position the predator searches: it turns in place at `search_yaw_rps`,
in the direction where the target was last seen, once it has had no position for `search_after_s`
(before that it hovers on its heading: at the start of a chase the target is ahead and the first
confident CNN fix may take a few frames; spinning at once turns it out of view). After a near
target flew past (`pass_side`, decided by pymodel/app/pass_turn.py) it turns at once, at
`pass_yaw_rps`, toward the side the target left the view.

The forward-speed set-point changes at most `speed_slew_mps2`: a multirotor pitches nose-down to
accelerate (pymodel/sim/predator.py: pitch = atan((a + drag v) / g)), and a step from hover to 5 m/s
tilts a rigidly mounted camera (``camera_mount: rigid``; the default level mount stays level) by its
30 deg limit, which moves a target near the horizon out of the top of the 32 deg half-height of the
view. On the DEV chases that start from hover (rigid mount), that is how the prey left the view in the first 0.3 s; 1.5 m/s^2 keeps the pitch below about 16 deg at 5 m/s
(`--pursuit track` uses 4 m/s^2 with the standoff law: PURSUITS below, docs/decisions/closed_loop.md).

A held position (no new CNN or SNN fix this epoch) is a pixel of an older image: `turned_rad`, the
predator's own yaw since that image (the closed loop integrates the gyro), turns it back into the
bearing the target has now, so a held position on the right does not make the predator spin past it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from pymodel.sim.predator import Command, ResponseModel

# `sim --pursuit`, as overrides of closed_loop.ChaseSettings: "authors" (its defaults) steers by
# every fused position with the authors' speed law; "track" steers by the target track and holds a
# standoff range. The CLIs default to "track": on the 7 DEV chases of seed 104 its mean fused hit
# rate over the whole chase (an epoch with the prey out of view is a miss) was 0.775 against 0.566,
# and the rule set before those runs asked for it to be higher (docs/decisions/closed_loop.md). Its
# pass turn (pass_turn.py, 3 m) raised the mean whole-chase fused hit rate of the 24 near-fast,
# evasive and forest DEV chases of seeds 180-187 from 0.858 to 0.913 (docs/decisions/closed_loop.md)
PURSUITS: dict[str, dict[str, Any]] = {
    "authors": {},
    "track": {"target_track": True, "standoff_m": 4.5, "speed_slew_mps2": 4.0, "pass_range_m": 3.0},
}
DEFAULT_PURSUIT = "track"


@dataclass(frozen=True)
class PursuitGains:
    k_yaw: float = 2.5  # rad/s per rad of bearing error
    k_climb: float = 1.5  # m/s per rad of elevation error
    v_far_mps: float = 5.0  # forward speed when the box is small (far)
    v_near_mps: float = 1.0  # forward speed when the box reaches `near_area_px`
    near_area_px: float = 9000.0
    v_unknown_mps: float = 2.0  # forward speed with a position but no box area yet
    standoff_m: float = 0.0  # > 0: hold this range to the target (0: the authors' law)
    # the prey's box area at 1 m and unit focal length, read off the googlenet_yolo boxes of one DEV
    # chase (evasive seed 100) against the simulator's true range (a one-off calibration)
    prey_area_m2: float = 0.15
    k_range_per_s: float = 1.5  # standoff law: m/s of forward speed per m of range beyond the standoff
    # standoff law: largest backing-off speed, the airframe's backward limit (2 m/s). 1 m/s let the
    # circling hall prey close to under a metre and leave the view; 2 m/s kept it in view on all
    # six DEV hall chases of seeds 122-127 (whole-chase fused 0.923 -> 0.997:
    # docs/decisions/closed_loop.md)
    v_back_mps: float = -ResponseModel.v_min_mps
    search_yaw_rps: float = 0.6
    search_after_s: float = 0.0  # time without a position before searching (0: at once, the authors')
    speed_slew_mps2: float = 0.0  # largest change of the speed set-point per second (0: no limit)
    yaw_max_rps: float = 2.5
    # the turn after a near target flew past (`pass_side` of pursuit_command, pass_turn.py): at once,
    # toward the side it left the view, faster than the search (the prey is behind the predator)
    pass_yaw_rps: float = 2.0


def range_m(g: PursuitGains, area_px: float, f_px: float) -> float:
    """Range to the target estimated from its CNN box area (the box falls with the square of it)."""
    return f_px * math.sqrt(g.prey_area_m2 / area_px)


@dataclass(frozen=True)
class PursuitState:
    last_side: float = 1.0  # +1: last seen on the left half (yaw left), -1: right
    lost_s: float = 0.0  # time since the last valid position (or since the start)
    v_cmd: float = 0.0  # the last forward-speed set-point (start: the predator's initial speed)


def pursuit_command(
    g: PursuitGains, s: PursuitState, valid: bool, x: float, y: float, area_px: float,
    width: int, height: int, f_px: float, turned_rad: float = 0.0, dt_s: float = 0.0, pass_side: float = 0.0,
) -> tuple[PursuitState, Command]:
    """`turned_rad`: predator yaw (+ left) since the image the position was measured in; `dt_s`: the
    time this command lasts (it counts toward `search_after_s`); `pass_side` (with no valid position; 0: none):
    a near target flew past on that side (+1 left, -1 right; pass_turn.py), turn at once toward
    it at `pass_yaw_rps`."""
    if not valid:
        lost, side = s.lost_s + dt_s, pass_side or s.last_side
        if pass_side:
            yaw = g.pass_yaw_rps * side
        else:
            yaw = g.search_yaw_rps * side if lost >= g.search_after_s else 0.0
        v = _slew(g, s.v_cmd, 0.0, dt_s)
        return PursuitState(side, lost, v), Command(v_forward_mps=v, yaw_rate_rps=yaw, climb_rate_mps=0.0)
    # > 0: target right of centre; a left turn since the fix moved a world-fixed target to the right
    bearing = math.atan2(x - (width - 1) / 2, f_px) + turned_rad
    elevation = math.atan2((height - 1) / 2 - y, f_px)  # > 0: target above centre
    yaw = max(-g.yaw_max_rps, min(g.yaw_max_rps, -g.k_yaw * bearing))  # + yaw rate turns left
    if area_px > 0 and g.standoff_m > 0:
        v = max(-g.v_back_mps, min(g.v_far_mps, g.k_range_per_s * (range_m(g, area_px, f_px) - g.standoff_m)))
    elif area_px > 0:
        frac = min(1.0, area_px / g.near_area_px)
        v = g.v_far_mps + (g.v_near_mps - g.v_far_mps) * frac
    else:
        v = g.v_unknown_mps
    side = 1.0 if bearing < 0 else -1.0
    v = _slew(g, s.v_cmd, v, dt_s)
    return PursuitState(side, 0.0, v), Command(v_forward_mps=v, yaw_rate_rps=yaw, climb_rate_mps=g.k_climb * elevation)


def _slew(g: PursuitGains, v_last: float, v_want: float, dt_s: float) -> float:
    if g.speed_slew_mps2 <= 0:
        return v_want
    step = g.speed_slew_mps2 * dt_s
    return min(max(v_want, v_last - step), v_last + step)
