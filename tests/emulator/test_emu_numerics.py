"""The kernel's call-free numerics (what lets quiet_pass vectorise) against libm."""

from __future__ import annotations

import numpy as np
import pytest

from pymodel.events.emulator import kernel
from pymodel.events.emulator.kernel import LN_MIN, fast_ln
from pymodel.events.emulator.luma import linlog


def test_fast_ln_matches_libm_over_the_light_range() -> None:
    v = np.concatenate([np.geomspace(LN_MIN, 255.999, 20001), np.linspace(1.0, 255.0, 255)])
    got = np.array([fast_ln(float(a)) for a in v])
    assert np.abs(got - np.log(v)).max() < 1e-10
    # and the float32 lin-log values the emulator stores are the correctly rounded ones
    lin = np.linspace(20.0, 255.0, 4001).astype(np.float32)
    assert np.array_equal(linlog(lin, 20.0), np.log(lin.astype(np.float64)).astype(np.float32))


@pytest.mark.parametrize("a_max", [0.05, 0.5, 3.0, 100.0])
def test_decay_series_and_squaring_match_expm1(a_max: float) -> None:
    """The filter step by series (a <= 0.5) or by squaring (larger a) equals the expm1 form."""
    kind, j = kernel.lowpass_kind(a_max)
    assert kind == (kernel.LP_SERIES if a_max <= kernel.A_SERIES else kernel.LP_SQUARE)
    a_full = a_max / 275.0
    rng = np.random.default_rng(0)
    for _ in range(200):
        x0, x1, lp = rng.uniform(0.0, 5.5, 3)
        i1 = np.float32(rng.uniform(0.0, 255.0))
        got = kernel._lowpass(np.float32(x0), np.float32(x1), lp, i1, a_full, kind, j, 0.5**j)[0]
        want = kernel._lowpass(np.float32(x0), np.float32(x1), lp, i1, a_full, kernel.LP_EXP, 0, 1.0)[0]
        assert abs(got - want) < 1e-11, (a_max, got, want)
