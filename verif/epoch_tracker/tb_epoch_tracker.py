"""cocotb testbench of rtl/epoch_tracker.v (layer 4 + fusion) against pymodel.snn.pipeline.

Run by verif/epoch_tracker/test_epoch_tracker_rtl.py; environment variables as in
verif/continuity/tb_continuity.py (TRACKER_MODE: directed | random). The expectation of a random
stream is pymodel.snn.pipeline.finish_epochs, the pass the event model itself runs after layers 1-3;
the directed stream joins the hand-computed layer-4 cases with CNN records. The driver raises
in_valid as soon as it has a transaction and holds it while in_ready is low (valid/ready).
"""

from __future__ import annotations

import os

import cocotb

from verif.common.pulse_tb import IDLE_PATTERNS, run_transactions, start_clock_and_reset
from verif.common.tracker_cases import L4_CASES, l4_epochs
from verif.common.tracker_golden import (
    EpochIn,
    Scoreboard,
    cfg_from_env,
    expected_tracker,
    random_epochs,
)

INPUTS = ("in_valid", "in_epoch", "in_l3_valid", "in_l3_row_bin", "in_l3_col_bin", "in_l3_x", "in_l3_y",
          "in_cnn_valid", "in_cnn_cx", "in_cnn_cy", "in_cnn_area", "in_cnn_score")


def tracker_latency(cfg, coord_bits: int) -> int:
    """1 + L4_LATENCY + 1 + FUSION_LATENCY (rtl/epoch_tracker.v header)."""
    max_bins = max(cfg.row_bins, cfg.col_bins)
    bits = 1 if max_bins <= 2 else (max_bins - 1).bit_length()
    return 1 + (2 * bits + 1) + 1 + (2 * coord_bits + 1)


def directed_epochs() -> list[EpochIn]:
    """The hand layer-4 cases, with a CNN record on some epochs (a lock, a gate, an unlock)."""
    cnn = {1: (14, 10, 600, 20000), 4: (60, 40, 100, 30000), 9: (0, 0, 0, 0), 12: (10, 10, 700, 9831)}
    return [EpochIn(1000 + ep.epoch, ep.l3_valid, ep.row, ep.col, cnn.get(ep.epoch)) for ep in l4_epochs(L4_CASES)]


@cocotb.test()
async def run_case(dut):
    cfg = cfg_from_env()
    if os.environ["TRACKER_MODE"] == "random":
        epochs = random_epochs(cfg, int(os.environ["TRACKER_SEED"]), int(os.environ["TRACKER_N"]))
    else:
        epochs = directed_epochs()
    expected = expected_tracker(cfg, epochs)
    corrupt = os.environ.get("TRACKER_CORRUPT", "")
    sb = Scoreboard("epoch_tracker", expected, int(corrupt) if corrupt else None)

    def drive(d, ep: EpochIn) -> None:
        x, y = ep.l3_px(cfg)
        d.in_epoch.value = ep.epoch
        d.in_l3_valid.value = int(ep.l3_valid)
        d.in_l3_row_bin.value = ep.row
        d.in_l3_col_bin.value = ep.col
        d.in_l3_x.value = x
        d.in_l3_y.value = y
        cx, cy, area, score = ep.cnn if ep.cnn is not None else (0, 0, 0, 0)
        d.in_cnn_valid.value = int(ep.cnn is not None)
        d.in_cnn_cx.value = cx
        d.in_cnn_cy.value = cy
        d.in_cnn_area.value = area
        d.in_cnn_score.value = score

    def read(d) -> dict[str, int]:
        names = ("epoch", "snn_valid", "snn_x", "snn_y", "jump", "fused_valid", "fused_x", "fused_y",
                 "phase", "cnn_request", "suspect", "lock")
        return {n: int(getattr(d, f"out_{n}").value) for n in names}

    await start_clock_and_reset(dut, INPUTS, cfg)
    assert int(dut.in_ready.value) == 1, "in_ready low after reset"
    lat = await run_transactions(dut, epochs, drive, read, sb, start="in_valid", done="out_valid",
                                 ready="in_ready", idle=IDLE_PATTERNS[os.environ.get("TRACKER_IDLE", "none")])
    want = tracker_latency(cfg, len(dut.in_l3_x))
    assert set(lat) == {want}, f"latencies {sorted(set(lat))}, documented {want}"
    dut._log.info("epoch_tracker: %d transactions match, latency %d cycles", len(lat), want)
