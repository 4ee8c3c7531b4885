"""cocotb testbench of rtl/continuity.v (layer 4) against pymodel.snn.layer4 and hand-computed cases.

Run by verif/continuity/test_continuity_rtl.py; the case is chosen by environment variables:
TRACKER_CFG (SnnConfig JSON), TRACKER_MODE (directed | directed_compat | random), TRACKER_SEED,
TRACKER_N, TRACKER_IDLE (a key of IDLE_PATTERNS), TRACKER_CORRUPT (index of one expected
transaction to corrupt, or empty).
"""

from __future__ import annotations

import os

import cocotb

from verif.common.pulse_tb import IDLE_PATTERNS, run_transactions, start_clock_and_reset
from verif.common.tracker_cases import L4_CASES, L4_COMPAT_CASES, l4_epochs, l4_expected
from verif.common.tracker_golden import (
    EpochIn,
    Scoreboard,
    cfg_from_env,
    expected_continuity,
    random_epochs,
)

INPUTS = ("start", "in_l3_valid", "in_l3_row_bin", "in_l3_col_bin", "in_l3_x", "in_l3_y")


def l4_latency(cfg) -> int:
    """2 * L4_SQ_BITS + 1 cycles (rtl/continuity.v header)."""
    max_bins = max(cfg.row_bins, cfg.col_bins)
    bits = 1 if max_bins <= 2 else (max_bins - 1).bit_length()
    return 2 * bits + 1


@cocotb.test()
async def run_case(dut):
    cfg = cfg_from_env()
    mode = os.environ["TRACKER_MODE"]
    if mode == "random":
        epochs = random_epochs(cfg, int(os.environ["TRACKER_SEED"]), int(os.environ["TRACKER_N"]))
        expected = expected_continuity(cfg, epochs)
    else:
        cases = L4_CASES if mode == "directed" else L4_COMPAT_CASES
        epochs, expected = l4_epochs(cases), l4_expected(cases)
    corrupt = os.environ.get("TRACKER_CORRUPT", "")
    sb = Scoreboard("continuity", expected, int(corrupt) if corrupt else None)

    def drive(d, ep: EpochIn) -> None:
        x, y = ep.l3_px(cfg)
        d.in_l3_valid.value = int(ep.l3_valid)
        d.in_l3_row_bin.value = ep.row
        d.in_l3_col_bin.value = ep.col
        d.in_l3_x.value = x
        d.in_l3_y.value = y

    def read(d) -> dict[str, int]:
        return {"snn_valid": int(d.out_valid.value), "snn_x": int(d.out_x.value),
                "snn_y": int(d.out_y.value), "jump": int(d.out_jump.value)}

    await start_clock_and_reset(dut, INPUTS, cfg)
    lat = await run_transactions(dut, epochs, drive, read, sb, start="start", done="done",
                                 idle=IDLE_PATTERNS[os.environ.get("TRACKER_IDLE", "none")])
    want = l4_latency(cfg)
    assert set(lat) == {want}, f"latencies {sorted(set(lat))}, documented {want}"
    dut._log.info("continuity: %d transactions match, latency %d cycles", len(lat), want)
