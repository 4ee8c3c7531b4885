"""cocotb test of snn_replay_tb: a long back-to-back replay with the source and logger in the simulator.

The host (verif/replay.py, or test_snn_top.py) writes the item file with
verif.common.snn_io.write_replay_plan and passes +REPLAY_PLAN, +REPLAY_LOG and +REPLAY_EPOCHS.
This test resets the harness, starts it, waits for done and then runs the same checks as
tb_snn_top's "ready" mode on the log (tb_snn_top.check_observed): every epoch and histogram bit for
bit, every epoch-end cycle count, the service model edge for edge, the status counters.
Environment: SNN_VECTORS, SNN_REPLAY_LOG (the log path given as +REPLAY_LOG), SNN_METRICS,
SNN_OBSERVED, SNN_CORRUPT as in tb_snn_top.
"""

from __future__ import annotations

import os
import time

import cocotb
from cocotb.triggers import RisingEdge, with_timeout

from pymodel.snn import fifo_model
from pymodel.snn.vectors import read_vectors
from verif.common.snn_io import read_replay_log
from verif.snn_top.tb_snn_top import Observed, check_observed, replay_timeout, reset_snn_top, wait_init_done


@cocotb.test()
async def replay_from_file(dut):
    vec = read_vectors(os.environ["SNN_VECTORS"])
    cfg = vec.config
    core = dut  # the harness brings snn_top's status out as ports
    await reset_snn_top(dut, cfg, clock_impl="gpi")
    await wait_init_done(dut)
    assert int(core.st_block_rows.value) == fifo_model.geometry(cfg)["br"], "BR of RTL and model differ"
    assert int(core.st_block_cols.value) == fifo_model.geometry(cfg)["bc"], "BC of RTL and model differ"

    dut.go.value = 1
    wall0, cpu0 = time.perf_counter(), time.process_time()
    await with_timeout(RisingEdge(dut.done), 10 * replay_timeout(vec), "ns")
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    for _ in range(3):  # the logger records the epoch-end cycles of a result at the last edge
        await RisingEdge(dut.clk)
    items, close_cycles, accepts, end = read_replay_log(os.environ["SNN_REPLAY_LOG"], cfg)
    assert end is not None, "the replay log has no end line"
    check_observed(dut, core, vec, "ready", Observed(items, close_cycles, accepts, end, wall, cpu))
