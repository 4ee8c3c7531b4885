"""Emulator parameters (every physical quantity with its unit) and the named presets.

Log intensity is the natural log of the linear-light intensity on a 0..255 scale, so a threshold of
0.2 means a 22 % (e^0.2 - 1) change of light. The values of the presets and where they come from are
listed in docs/emulator.md.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from pymodel.errors import InputError

ENCODINGS = ("srgb", "linear")


@dataclass(frozen=True)
class EmulatorParams:
    """Physical parameters of the emulated DVS pixel array.

    Attributes (units in brackets):
        thr_on: mean ON contrast threshold [ln units]; an ON event per rise of this much log intensity.
        thr_off: mean OFF contrast threshold [ln units], positive.
        thr_sigma: standard deviation of the per-pixel Gaussian threshold mismatch [ln units], drawn once
            per pixel and polarity from the seed (fixed-pattern, like a real sensor).
        thr_min: lower clip of a pixel's threshold [ln units]; keeps a far-tail draw from firing endlessly.
        refractory_us: dead time after each event of a pixel [us]; a crossing inside it is delayed to
            the end of the dead time (the pixel compares with its old reference when it wakes up).
        cutoff_hz: photoreceptor first-order low-pass 3 dB cutoff at full white [Hz]; the cutoff scales
            with intensity as (I + 20) / 275 (v2e's model: dark pixels are slow). 0 disables the filter.
        leak_rate_hz: leak (background ON) event rate of a pixel in a static scene [Hz]; the reference
            drifts down by leak_rate_hz * thr_on per second.
        leak_jitter: relative standard deviation of the per-pixel leak rate [1].
        shot_noise_rate_hz: shot-noise event rate of a black pixel [Hz] (half ON, half OFF).
        shot_noise_bright_fraction: shot-noise rate of a white pixel relative to a black one [1]; the rate
            falls linearly with intensity in between (shot noise dominates in the dark).
        log_floor: the lin-log break point [intensity on 0..255 linear scale]; below it the map is linear
            (y = I ln(floor) / floor), above it logarithmic, so dark, quantised pixels do not explode in
            log space.
        encoding: how input values map to light: "srgb" (display-encoded, e.g. rendered frames: undo the
            sRGB transfer curve) or "linear" (values proportional to light, e.g. DAVIS APS frames).
        min_substeps: sub-steps every pixel takes between two frames [1] (the authors' 10x interpolation
            is min_substeps=10).
        max_substeps: cap of the per-pixel sub-steps [1].
        events_per_substep: a pixel is sub-stepped so that about this many threshold crossings fall in one
            sub-step [1]; intensity is interpolated linearly in light between the two frames.
    """

    thr_on: float = 0.2
    thr_off: float = 0.2
    thr_sigma: float = 0.0
    thr_min: float = 0.01
    refractory_us: int = 0
    cutoff_hz: float = 0.0
    leak_rate_hz: float = 0.0
    leak_jitter: float = 0.1
    shot_noise_rate_hz: float = 0.0
    shot_noise_bright_fraction: float = 0.25
    log_floor: float = 20.0
    encoding: str = "srgb"
    min_substeps: int = 1
    max_substeps: int = 32
    events_per_substep: float = 1.0

    def with_(self, **changes: object) -> EmulatorParams:
        """A copy with some fields changed (validated)."""
        return validate(replace(self, **changes))  # type: ignore[arg-type]

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def validate(p: EmulatorParams, source: str = "EmulatorParams") -> EmulatorParams:
    """Check every field; raise InputError naming the field and the problem."""

    def num(name: str) -> float:
        v = getattr(p, name)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(float(v)):
            raise InputError(source, name, f"must be a finite number, got {v!r}")
        return float(v)

    for name in ("thr_on", "thr_off", "thr_min", "log_floor", "events_per_substep"):
        if num(name) <= 0:
            raise InputError(source, name, f"must be > 0, got {getattr(p, name)!r}")
    for name in ("thr_sigma", "cutoff_hz", "leak_rate_hz", "leak_jitter", "shot_noise_rate_hz"):
        if num(name) < 0:
            raise InputError(source, name, f"must be >= 0, got {getattr(p, name)!r}")
    if num("log_floor") < 2.0**-24:  # luma.fast_ln's range
        raise InputError(
            source, "log_floor", f"must be >= 2**-24 (light on a 0..255 scale), got {p.log_floor!r}"
        )
    if not 0.0 <= num("shot_noise_bright_fraction") <= 1.0:
        raise InputError(source, "shot_noise_bright_fraction", "must be in [0, 1]")
    for name in ("refractory_us", "min_substeps", "max_substeps"):
        v = getattr(p, name)
        if isinstance(v, bool) or not isinstance(v, int):
            raise InputError(source, name, f"must be an integer, got {v!r}")
    if p.refractory_us < 0:
        raise InputError(source, "refractory_us", "must be >= 0")
    if not 1 <= p.min_substeps <= p.max_substeps <= 4096:
        raise InputError(
            source, "min_substeps/max_substeps", "need 1 <= min_substeps <= max_substeps <= 4096"
        )
    if p.encoding not in ENCODINGS:
        raise InputError(source, "encoding", f"must be one of {ENCODINGS}, got {p.encoding!r}")
    return p


def params_from_dict(d: dict[str, object], source: str = "parameters") -> EmulatorParams:
    """Build parameters from a mapping (e.g. a YAML file); unknown keys are an error, not ignored."""
    known = {f.name for f in fields(EmulatorParams)}
    unknown = sorted(set(d) - known)
    if unknown:
        raise InputError(source, ", ".join(unknown), f"unknown emulator parameter(s); known: {sorted(known)}")
    return validate(EmulatorParams(**d), source)  # type: ignore[arg-type]


PRESETS: dict[str, EmulatorParams] = {
    # An ideal sensor: equal thresholds, no mismatch, no noise, no filter, no dead time.
    "clean": EmulatorParams(),
    # A realistic DAVIS-like sensor in office light.
    "noisy": EmulatorParams(
        thr_on=0.2,
        thr_off=0.2,
        thr_sigma=0.03,
        refractory_us=100,
        cutoff_hz=200.0,
        leak_rate_hz=0.1,
        shot_noise_rate_hz=1.0,
    ),
    # What the paper's authors ran in v2e: thresholds 0.15 +- 0.03, 15 Hz photoreceptor cutoff;
    # refractory, leak and shot noise at v2e's defaults (their command line for those is not known).
    # v2e takes ln of the stored 8-bit values, hence encoding="linear". Their 10x frame interpolation
    # is not repeated literally (min_substeps=1): the input is interpolated continuously, the filter is
    # exact for that ramp, and busy pixels get sub-steps; min_substeps=10 changes the event count by
    # 1-6 % (docs/emulator.md) at 5x the cost.
    "authors": EmulatorParams(
        thr_on=0.15,
        thr_off=0.15,
        thr_sigma=0.03,
        refractory_us=500,
        cutoff_hz=15.0,
        leak_rate_hz=0.01,
        shot_noise_rate_hz=0.001,
        encoding="linear",
    ),
}
for _name, _p in PRESETS.items():
    validate(_p, f"PRESETS[{_name!r}]")
