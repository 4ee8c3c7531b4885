"""Scenario files (YAML or TOML): everything that defines one chase, validated field by field.

A scenario names the environment, the seed, the duration, the prey's pattern, speed range and
start geometry, the predator's start and response model, the lighting and the sensor rates.
Every field has a default (see ``pymodel/sim/scenarios/default.yaml`` and docs/simulator.md), so a
file only states what differs. Unknown keys, wrong types and out-of-range values raise
``InputError(file, "section.field", problem)``.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pymodel.errors import InputError
from pymodel.sim.imu import PRESETS
from pymodel.sim.prey import PATTERNS
from pymodel.sim.scenes import ENVIRONMENTS

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
CAMERA_MOUNTS = ("rigid", "level")


def _f(default: Any, lo: float | None = None, hi: float | None = None, choices: tuple | None = None,
       doc: str = "", open_lo: bool = False) -> Any:
    return field(default=default, metadata={"lo": lo, "hi": hi, "choices": choices, "doc": doc, "open_lo": open_lo})


@dataclass(frozen=True)
class PreySpec:
    pattern: str = _f("straight", choices=PATTERNS, doc="motion pattern")
    speed_mps: tuple[float, float] = _f((2.0, 4.0), 0.0, 25.0, doc="speed range [lo, hi] (or one number); drawn with the seed")
    distance_m: float = _f(8.0, 1.0, 150.0, doc="start distance from the predator")
    bearing_deg: float = _f(0.0, -180.0, 180.0, doc="start bearing from the predator's heading, + = left")
    elevation_m: float = _f(0.5, -10.0, 10.0, doc="start height above the predator")
    heading_deg: float = _f(60.0, -180.0, 180.0, doc="travel direction from the line of sight, 0 = away, + = left")
    amplitude_m: float = _f(1.5, 0.0, 20.0, doc="sinusoidal: weaving amplitude")
    period_s: float = _f(2.5, 0.1, 60.0, doc="sinusoidal: period")
    radius_m: float = _f(4.0, 0.5, 50.0, doc="circular: radius")
    climb_deg: float = _f(15.0, -60.0, 60.0, doc="diagonal: climb angle")
    noise_mps: float = _f(0.5, 0.0, 10.0, doc="diagonal: uniform velocity noise amplitude")
    evade_radius_m: float = _f(6.0, 0.0, 100.0, doc="evasive: break sideways when the predator is closer")
    jink_min_s: float = _f(0.6, 0.05, 30.0, doc="evasive: shortest time between jinks")
    jink_max_s: float = _f(1.6, 0.05, 30.0, doc="evasive: longest time between jinks")
    acc_max_mps2: float = _f(8.0, 0.1, 50.0, doc="acceleration limit")
    rotor_hz: float = _f(18.0, 0.0, 100.0, doc="rendered rotor speed, rev/s (kept below render_hz/4: no aliasing)")
    palette: int = _f(0, 0, 3, doc="prey colour scheme index")


@dataclass(frozen=True)
class PredatorSpec:
    altitude_m: float = _f(3.0, 0.5, 50.0, doc="start altitude")
    heading_deg: float = _f(0.0, -180.0, 180.0, doc="start heading, world frame, + = counter-clockwise from +x")
    initial_speed_mps: float = _f(0.0, 0.0, 15.0, doc="start forward speed")
    velocity_noise_mps: float = _f(0.05, 0.0, 5.0, doc="noise of the flight controller's forward-speed estimate")
    tau_v_s: float = _f(0.4, 0.0, 10.0, doc="forward-speed time constant")
    tau_yaw_s: float = _f(0.08, 0.0, 10.0, doc="yaw-rate time constant")
    tau_climb_s: float = _f(0.3, 0.0, 10.0, doc="climb-rate time constant")
    tau_tilt_s: float = _f(0.08, 0.0, 10.0, doc="tilt (attitude) time constant")
    v_max_mps: float = _f(15.0, 0.0, 40.0, doc="forward-speed limit")
    acc_max_mps2: float = _f(6.0, 0.1, 50.0, doc="forward-acceleration limit")
    yaw_rate_max_rps: float = _f(3.0, 0.0, 20.0, doc="yaw-rate limit")
    climb_max_mps: float = _f(3.0, 0.0, 20.0, doc="climb-rate limit")
    drag_per_s: float = _f(0.25, 0.0, 5.0, doc="linear drag per unit mass (steady cruise tilt)")
    camera_mount: str = _f("level", choices=CAMERA_MOUNTS,
                           doc="rigid: the camera and its IMU tilt with the airframe; level: a pitch-and-roll "
                               "gimbal holds them level (the heading still follows the airframe)")


@dataclass(frozen=True)
class LightingSpec:
    sun_azimuth_deg: float = _f(210.0, -360.0, 360.0, doc="direction the sunlight comes from, world frame")
    sun_elevation_deg: float = _f(55.0, 5.0, 90.0, doc="sun elevation")
    sun_intensity: float = _f(0.75, 0.0, 2.0, doc="diffuse intensity of the sun light")
    ambient: float = _f(0.35, 0.0, 1.0, doc="ambient light level")


@dataclass(frozen=True)
class SensorSpec:
    render_hz: float = _f(200.0, 1.0, 5000.0, doc="RGB render rate (the event emulator's input)")
    frame_hz: float = _f(30.0, 0.1, 1000.0, doc="frame-camera rate (CNN input)")
    frame_exposure_s: float = _f(0.01, 0.0, 1.0, doc="frame-camera exposure: motion blur = mean of the renders inside it")
    depth_every: int = _f(1, 0, 10000, doc="render depth every k steps (0 = never)")
    box_every: int = _f(1, 0, 10000, doc="render the segmentation truth box every k steps (0 = never)")
    imu_hz: int = _f(1000, 10, 100000, doc="IMU sample rate (must divide 1,000,000)")
    imu: str = _f("icm42688p", choices=tuple(PRESETS), doc="IMU part (noise model preset)")
    imu_noise: bool = _f(True, doc="apply the IMU error model (False: ideal values, still quantised)")


@dataclass(frozen=True)
class Scenario:
    name: str = _f("unnamed", doc="scenario name")
    description: str = _f("", doc="free text")
    seed: int = _f(0, 0, 2**31 - 1, doc="master seed: layout, prey speed and noise, IMU noise")
    layout_seed: int = _f(-1, -1, 2**31 - 1, doc="scene layout seed (-1 = use seed)")
    duration_s: float = _f(10.0, 0.01, 3600.0, doc="chase length", open_lo=True)
    environment: str = _f("forest", choices=ENVIRONMENTS, doc="forest | urban | hall")
    clutter: float = _f(1.0, 0.0, 3.0, doc="clutter density multiplier")
    prey: PreySpec = field(default_factory=PreySpec)
    predator: PredatorSpec = field(default_factory=PredatorSpec)
    lighting: LightingSpec = field(default_factory=LightingSpec)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    source: str = field(default="<defaults>", compare=False, metadata={"internal": True})


_SECTIONS = {"prey": PreySpec, "predator": PredatorSpec, "lighting": LightingSpec, "sensors": SensorSpec}


def _convert(value: Any, ftype: Any, meta: dict, source: str, where: str) -> Any:
    """Check one value against its field type and limits; return it in the field's type."""
    def bad(problem: str) -> InputError:
        return InputError(source, where, problem)

    def number(v: Any, integer: bool) -> float | int:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise bad(f"must be a{'n integer' if integer else ' number'}, got {v!r}")
        if integer and isinstance(v, float) and not v.is_integer():
            raise bad(f"must be an integer, got {v!r}")
        if not math.isfinite(float(v)):
            raise bad(f"must be finite, got {v!r}")
        lo, hi = meta.get("lo"), meta.get("hi")
        if lo is not None and (v < lo or (meta.get("open_lo") and v <= lo)):
            raise bad(f"must be {'>' if meta.get('open_lo') else '>='} {lo}, got {v!r}")
        if hi is not None and v > hi:
            raise bad(f"must be <= {hi}, got {v!r}")
        return int(v) if integer else float(v)

    if ftype is bool:
        if not isinstance(value, bool):
            raise bad(f"must be true or false, got {value!r}")
        return value
    if ftype is int:
        return number(value, True)
    if ftype is float:
        return number(value, False)
    if ftype is str:
        if not isinstance(value, str):
            raise bad(f"must be a string, got {value!r}")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise bad(f"must be one of {', '.join(choices)}; got {value!r}")
        return value
    if typing.get_origin(ftype) is tuple:  # a [lo, hi] range, or one number meaning [x, x]
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value, value]
        if not isinstance(value, list | tuple) or len(value) != 2:
            raise bad(f"must be a number or a [low, high] pair, got {value!r}")
        lo, hi = (number(v, False) for v in value)
        if lo > hi:
            raise bad(f"low end {lo} is above high end {hi}")
        return (lo, hi)
    raise TypeError(f"unsupported field type {ftype!r}")  # programming error


def _build(cls: type, data: Any, source: str, prefix: str) -> Any:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(source, prefix or "(top level)", f"must be a mapping of fields, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        where = f"{prefix}{key}"
        if key not in known:
            raise InputError(source, where, f"unknown field; known fields here: {', '.join(sorted(known))}")
        ftype = hints[key]
        if isinstance(ftype, types.UnionType):  # not used today; keeps the error explicit
            raise TypeError(f"union field {key}")
        if key in _SECTIONS and cls is Scenario:
            kwargs[key] = _build(_SECTIONS[key], value, source, f"{key}.")
        else:
            kwargs[key] = _convert(value, ftype, dict(known[key].metadata), source, where)
    return cls(**kwargs)


def _cross_checks(s: Scenario, source: str) -> None:
    if 1_000_000 % s.sensors.imu_hz:
        raise InputError(source, "sensors.imu_hz", f"must divide 1,000,000 (integer microsecond ticks), got {s.sensors.imu_hz}")
    if s.sensors.render_hz > s.sensors.imu_hz:
        raise InputError(source, "sensors.render_hz", f"must not exceed sensors.imu_hz ({s.sensors.imu_hz})")
    if s.prey.jink_min_s > s.prey.jink_max_s:
        raise InputError(source, "prey.jink_min_s", f"is above prey.jink_max_s ({s.prey.jink_max_s})")
    if s.prey.rotor_hz > s.sensors.render_hz / 4:  # a 2-blade prop looks the same after half a turn
        raise InputError(source, "prey.rotor_hz",
                         f"must be <= sensors.render_hz / 4 = {s.sensors.render_hz / 4:g} (a quarter turn per render: no aliasing)")


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a parsed mapping (e.g. from YAML) into a Scenario."""
    s = _build(Scenario, data, source, "")
    s = dataclasses.replace(s, source=source)
    _cross_checks(s, source)
    return s


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name (``default``, ``far``, ...) or a .yaml/.yml/.toml file path."""
    p = Path(name_or_path)
    if p.suffix.lower() not in (".yaml", ".yml", ".toml"):
        cand = SCENARIO_DIR / f"{name_or_path}.yaml"
        if not cand.is_file():
            raise InputError(str(name_or_path), "", f"no such scenario; shipped: {', '.join(shipped_scenarios())} "
                             "(or give a .yaml/.toml file path)")
        p = cand
    if not p.is_file():
        raise InputError(str(p), "", "file not found")
    text = p.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text) if p.suffix.lower() == ".toml" else yaml.safe_load(text)
    except (yaml.YAMLError, tomllib.TOMLDecodeError) as e:
        raise InputError(str(p), "", f"not valid {'TOML' if p.suffix.lower() == '.toml' else 'YAML'}: {e}") from e
    return scenario_from_dict(data, str(p))


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """Plain mapping (for writing next to outputs: a run records the exact scenario it used)."""
    d = dataclasses.asdict(s)
    d.pop("source", None)
    for sec in ("prey",):
        d[sec]["speed_mps"] = list(d[sec]["speed_mps"])
    return d
