"""cocotb testbench of rtl/fusion.v against pymodel.snn.fusion and hand-computed cases.

Run by verif/fusion/test_fusion_rtl.py; the case is chosen by environment variables: TRACKER_CFG,
TRACKER_MODE (directed | directed_compat | random), TRACKER_SEED, TRACKER_N, TRACKER_IDLE,
TRACKER_CORRUPT (see verif/continuity/tb_continuity.py). Random inputs are the layer-4 outputs of a
random layer-3 stream plus its CNN records (verif.common.tracker_golden.fusion_inputs).
"""

from __future__ import annotations

import os

import cocotb

from verif.common.pulse_tb import IDLE_PATTERNS, run_transactions, start_clock_and_reset
from verif.common.tracker_cases import (
    FUSION_CASES,
    FUSION_COMPAT_CASES,
    fusion_expected_of,
    fusion_inputs_of,
)
from verif.common.tracker_golden import (
    FusionIn,
    Scoreboard,
    cfg_from_env,
    expected_fusion,
    fusion_inputs,
    random_epochs,
)

INPUTS = ("start", "in_epoch", "in_snn_valid", "in_snn_x", "in_snn_y", "in_cnn_valid", "in_cnn_cx",
          "in_cnn_cy", "in_cnn_area", "in_cnn_score")


def fusion_latency(coord_bits: int) -> int:
    """2 * COORD_BITS + 1 cycles (rtl/fusion.v header)."""
    return 2 * coord_bits + 1


@cocotb.test()
async def run_case(dut):
    cfg = cfg_from_env()
    mode = os.environ["TRACKER_MODE"]
    if mode == "random":
        epochs = random_epochs(cfg, int(os.environ["TRACKER_SEED"]), int(os.environ["TRACKER_N"]))
        inputs = fusion_inputs(cfg, epochs)
        expected = expected_fusion(cfg, inputs)
    else:
        cases = FUSION_CASES if mode == "directed" else FUSION_COMPAT_CASES
        inputs, expected = fusion_inputs_of(cases), fusion_expected_of(cases)
    corrupt = os.environ.get("TRACKER_CORRUPT", "")
    sb = Scoreboard("fusion", expected, int(corrupt) if corrupt else None)

    def drive(d, f: FusionIn) -> None:
        d.in_epoch.value = f.epoch
        d.in_snn_valid.value = int(f.snn_valid)
        d.in_snn_x.value = f.snn_x
        d.in_snn_y.value = f.snn_y
        cx, cy, area, score = f.cnn if f.cnn is not None else (0, 0, 0, 0)
        d.in_cnn_valid.value = int(f.cnn is not None)
        d.in_cnn_cx.value = cx
        d.in_cnn_cy.value = cy
        d.in_cnn_area.value = area
        d.in_cnn_score.value = score

    def read(d) -> dict[str, int]:
        return {"fused_valid": int(d.out_fused_valid.value), "fused_x": int(d.out_fused_x.value),
                "fused_y": int(d.out_fused_y.value), "phase": int(d.out_phase.value),
                "cnn_request": int(d.out_cnn_request.value), "suspect": int(d.out_suspect.value),
                "lock": int(d.out_lock.value)}

    await start_clock_and_reset(dut, INPUTS, cfg)
    lat = await run_transactions(dut, inputs, drive, read, sb, start="start", done="done",
                                 idle=IDLE_PATTERNS[os.environ.get("TRACKER_IDLE", "none")])
    want = fusion_latency(len(dut.in_snn_x))
    assert set(lat) == {want}, f"latencies {sorted(set(lat))}, documented {want}"
    dut._log.info("fusion: %d transactions match, latency %d cycles", len(lat), want)
