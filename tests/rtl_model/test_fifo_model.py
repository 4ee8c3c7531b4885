"""pymodel.snn.fifo_model: the RTL's FIFO + service timing (the RTL side is asserted in verif/snn_top)."""

from __future__ import annotations

import numpy as np
import pytest

from pymodel.config import RecordKind, SnnConfig
from pymodel.snn import fifo_model
from pymodel.snn import records as R

CFG = SnnConfig(width=64, height=48, fifo_depth=16)


def _events(n: int, t: int = 10) -> np.ndarray:
    ev = R.empty_records(n)
    ev["kind"] = RecordKind.EVENT
    ev["t"] = t
    ev["lanes"][:, 0] = np.arange(n) % CFG.width
    ev["lanes"][:, 1] = 3
    return ev


def test_one_record_per_clock_no_drop():
    """Back-to-back events inside one epoch: taken one per clock, two clocks after arrival."""
    rec = _events(200)
    tr = fifo_model.simulate(rec, np.arange(200), CFG)
    assert tr.accepted.all()
    assert np.array_equal(tr.take_edge, np.arange(200) + 2)
    assert len(tr.close_edges) == 0


def test_close_blocks_and_fifo_capacity_is_depth_plus_one():
    """A record past the epoch end makes the core close (C_full clocks); arrivals meanwhile fill
    the FIFO: exactly fifo_depth + 1 of them fit (block RAM + output register), the rest drop."""
    first = _events(5)
    late = _events(100, t=CFG.epoch_us + 5)
    rec = np.concatenate([first, late])
    arrival = np.arange(len(rec))
    tr = fifo_model.simulate(rec, arrival, CFG)
    c = fifo_model.close_cycles(CFG, empty=False)
    assert c > 100
    assert tr.close_edges.tolist() == [5 + 2]  # the first late record is at the head on edge 7
    # during the close the core takes nothing: the late records fill RAM (16) + output register (1)
    assert int(tr.accepted[5:].sum()) == CFG.fifo_depth + 1
    assert tr.dropped_by_kind(rec)["event"] == 100 - (CFG.fifo_depth + 1)
    assert tr.take_edge[5] == 7 + 1 + c  # the head is taken on the first edge after the close


def test_empty_epoch_is_fast_path_and_count_mode_closes_after_event():
    assert fifo_model.close_cycles(CFG, True) < fifo_model.close_cycles(CFG, False)
    cfg = CFG.replace(epoch_mode="count", epoch_events=10)
    rec = _events(25)
    tr = fifo_model.simulate(rec, np.arange(25) * 1000, cfg)  # slow arrivals: never a backlog
    assert tr.accepted.all()
    assert tr.close_edges.tolist() == [tr.take_edge[9], tr.take_edge[19]]
    assert not tr.close_empty.any()


def test_geometry_default_is_a_perfect_block_ram_fit():
    g = fifo_model.geometry(SnnConfig())
    assert (g["br"], g["bc"], g["nwords"]) == (15, 20, 1024)
    assert fifo_model.close_cycles(SnnConfig(), False) <= 2000


@pytest.mark.parametrize(("width", "height", "span", "expected"), [
    (346, 260, 12, (12, 12, 22, 29)),  # the DAVIS346: no divisor in [12, 24) -> padded 12 x 12 blocks
    (70, 45, 7, (7, 7, 7, 10)),  # the `edge` case: 45 rows padded to 49, 70 = 10 x 7 columns
    (96, 64, 12, (16, 12, 4, 8)),  # divisors with power-of-two quotients: no padding
])
def test_geometry_keeps_blocks_below_twice_the_span(width, height, span, expected):
    cfg = SnnConfig.from_dict(SnnConfig().to_dict() | {"width": width, "height": height, "span": span})
    g = fifo_model.geometry(cfg)
    assert (g["br"], g["bc"], g["nrb"], g["ncb"]) == expected
    assert span <= g["br"] < 2 * span and span <= g["bc"] < 2 * span
    assert g["nrb"] * g["br"] >= height and g["ncb"] * g["bc"] >= width


def test_arrival_must_increase():
    with pytest.raises(ValueError, match="strictly increasing"):
        fifo_model.simulate(_events(3), np.array([0, 0, 1]), CFG)
