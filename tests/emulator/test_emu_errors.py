"""Bad input gives a clear InputError naming the source, the field and the problem."""

from __future__ import annotations

import numpy as np
import pytest

from pymodel.errors import InputError
from pymodel.events.emulator import PRESETS, DvsEmulator, EmulatorParams, params_from_dict


def started(w: int = 8, h: int = 6) -> DvsEmulator:
    emu = DvsEmulator(w, h, "noisy")
    emu.process(np.zeros((h, w), np.uint8), 0)
    return emu


@pytest.mark.parametrize(
    ("frame", "match"),
    [
        (np.zeros((6, 9), np.uint8), r"frame shape \(6, 9\) is neither \(6, 8\) luma nor \(6, 8, 3\) RGB"),
        (np.zeros((6, 8, 4), np.uint8), r"frame shape \(6, 8, 4\)"),
        (np.zeros((1, 6, 8), np.uint8), r"frame shape \(1, 6, 8\)"),
        (np.zeros((6, 8), np.int32), r"frame dtype int32 not supported"),
        (np.zeros((6, 8), np.uint16), r"frame dtype uint16 not supported"),
        (np.full((6, 8), np.nan), r"frame has 48 NaN or infinite value\(s\)"),
        (np.full((6, 8), 2.0), r"float frame values must lie in \[0, 1\]"),
        ([[0] * 8] * 6, r"frame must be a numpy array, got list"),
    ],
)
def test_bad_frames(frame: object, match: str) -> None:
    emu = started()
    with pytest.raises(InputError, match=match) as info:
        emu.process(frame, 1000)  # type: ignore[arg-type]
    assert str(info.value).startswith("DvsEmulator.process: frame 1 (t_us=1000): ")


def test_nan_mixed_into_a_valid_frame() -> None:
    f = np.full((6, 8), 0.5)
    f[2, 3] = np.nan
    with pytest.raises(InputError, match=r"1 NaN"):
        started().process(f, 1000)


@pytest.mark.parametrize("t", [0, -5])
def test_non_increasing_times(t: int) -> None:
    with pytest.raises(InputError, match=rf"frame times must increase strictly: {t} after 0"):
        started().process(np.zeros((6, 8), np.uint8), t)


def test_time_must_be_integer_us() -> None:
    with pytest.raises(InputError, match=r"t_us must be an integer \(us\), got float"):
        started().process(np.zeros((6, 8), np.uint8), 1000.5)  # type: ignore[arg-type]


def test_bad_state_is_not_half_updated() -> None:
    """A rejected frame leaves the emulator usable and unchanged."""
    emu = started()
    with pytest.raises(InputError):
        emu.process(np.full((6, 8), np.nan), 1000)
    ev = emu.process(np.full((6, 8), 255, np.uint8), 1000)
    assert ev.size > 0 and ev["t"].min() > 0


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"thr_on": -0.1}, r"thr_on: must be > 0"),
        ({"thr_off": float("nan")}, r"thr_off: must be a finite number"),
        ({"refractory_us": 1.5}, r"refractory_us: must be an integer"),
        ({"encoding": "gamma"}, r"encoding: must be one of"),
        ({"min_substeps": 50, "max_substeps": 10}, r"min_substeps/max_substeps"),
        ({"shot_noise_bright_fraction": 1.5}, r"shot_noise_bright_fraction: must be in \[0, 1\]"),
        ({"log_floor": 1e-9}, r"log_floor: must be >= 2\*\*-24"),
    ],
)
def test_bad_parameters(changes: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        PRESETS["clean"].with_(**changes)


def test_unknown_parameter_names_are_an_error() -> None:
    with pytest.raises(InputError, match=r"cfg.yaml: thr: unknown emulator parameter"):
        params_from_dict({"thr": 0.2}, "cfg.yaml")


def test_bad_preset_and_geometry() -> None:
    with pytest.raises(InputError, match=r"unknown preset 'fast'"):
        DvsEmulator(8, 6, "fast")
    with pytest.raises(InputError, match=r"width: must be an integer in 1..65535"):
        DvsEmulator(0, 6)
    with pytest.raises(InputError, match=r"seed: must be a non-negative integer"):
        DvsEmulator(8, 6, seed=-1)
    with pytest.raises(InputError, match=r"thr_min"):
        DvsEmulator(8, 6, EmulatorParams(thr_min=0.0))
