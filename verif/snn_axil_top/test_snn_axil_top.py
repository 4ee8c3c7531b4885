"""snn_axil_top (axil_regs + snn_top) through AXI4-Lite, against the golden model.

A NON-default run-time configuration is written through the registers (cocotbext-axi's
AxiLiteMaster) into a core built with the default one, and every epoch must equal the golden model
run with that configuration. The same simulation checks reset values, read-back, byte strobes, the
SLVERR cases and that a configuration written during an epoch takes effect only at its boundary
(tb_snn_axil_top.py). Icarus and Verilator, plus a binary_map build switched to counting at run time.
Negative control: without the register writes the same stream must fail.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from pymodel import regmap
from pymodel.config import SnnConfig
from pymodel.snn.event_model import run as golden_run
from pymodel.snn.synthetic import SyntheticParams, synthetic_stream
from verif.common.cocotb_run import failure_messages
from verif.common.rtl_sim import CORE_FILES, results, run_tb
from verif.snn_top.test_snn_top import make_vectors

TB_DIR = Path(__file__).resolve().parent
FILES = ("snn_axil_top.v", "axil_regs.v", *CORE_FILES)
SMALL = SnnConfig(width=64, height=48)
# other epoch length, ON events only, other gains (flow margin), depth term, layer 4 and fusion
TIME_RUN = SMALL.replace(
    epoch_us=700,
    polarity="on",
    flow_margin=1.6,
    depth_gain=0.6,
    jump_bins_sq=9,
    hold_count=2,
    gate_px_sq=2500,
    confirm_count=3,
    cnn_score_threshold=0.3,
    near_area_px=300,
    cnn_period_far=4,
    cnn_period_near=2,
    fusion_hold_max_epochs=5,
)
COUNT_RUN = SMALL.replace(
    epoch_mode="count",
    epoch_events=250,
    nominal_epoch_us=800,
    polarity="off",
    flow_margin=0.7,
    gate_px_sq=900,
    confirm_count=2,
    cnn_score_threshold=0.05,
    near_area_px=100,
    cnn_period_far=2,
    cnn_period_near=32,
    fusion_hold_max_epochs=3,
    jump_bins_sq=4,
    hold_count=1,
)
BINARY = SMALL.replace(binary_map=True)
BINARY_RUN = BINARY.replace(binary_map=False, epoch_us=900, gate_px_sq=5000)

CASES = [
    ("time", SMALL, TIME_RUN, "icarus"),
    ("count", SMALL, COUNT_RUN, "verilator"),
    ("binary_off", BINARY, BINARY_RUN, "icarus"),
]


def _differs_from_build(build: SnnConfig, run: SnnConfig, seed: int) -> bool:
    """The golden results of the run-time configuration differ from the build's on the same stream."""
    duration = 6 * (run.epoch_us if run.epoch_mode == "time" else 1000)
    st = synthetic_stream(
        run, seed, SyntheticParams(duration_us=duration, cnn_period_us=2000, cnn_latency_us=1000)
    )
    a = golden_run(st.records, st.depth_maps, run).epochs
    b = golden_run(st.records, st.depth_maps, build).epochs
    return len(a) != len(b) or not np.array_equal(a, b)


@pytest.mark.parametrize("name,build,run,sim", CASES, ids=[c[0] for c in CASES])
def test_axil_top(name, build, run, sim):
    regmap.check_runtime(build, run)
    assert run != build and _differs_from_build(build, run, seed=21), "the run-time configuration must matter"
    vec = make_vectors(f"axil_{name}", run, seed=21, epochs=6, extra_depth=True)
    vec_default = make_vectors(f"axil_default_{name}", build, seed=22, epochs=8)
    xml = run_tb(
        block="snn_axil_top",
        toplevel="snn_axil_top",
        tb_module="tb_snn_axil_top",
        tb_dir=TB_DIR,
        cfg=build,
        sim=sim,
        run_tag=name,
        rtl_files=FILES,
        env={
            "SNN_BUILD_CONFIG": json.dumps(build.to_dict()),
            "SNN_VECTORS": str(vec),
            "SNN_VECTORS_DEFAULT": str(vec_default),
            "SNN_MODE": "idle" if sim == "icarus" else "ready",
        },
    )
    assert results(xml) == (3, 0)


def test_check_runtime_refuses_structural_changes():
    with pytest.raises(ValueError, match="width"):
        regmap.check_runtime(SMALL, SMALL.replace(width=80))
    with pytest.raises(ValueError, match="binary_map"):
        regmap.check_runtime(SMALL, SMALL.replace(binary_map=True))
    regmap.check_runtime(BINARY, BINARY_RUN)


def test_without_the_register_writes_the_run_fails():
    """Negative control: the same stream with the build's values left active must not match."""
    vec = make_vectors("axil_time", TIME_RUN, seed=21, epochs=6, extra_depth=True)
    vec_default = make_vectors("axil_default_time", SMALL, seed=22, epochs=8)
    env = {
        "SNN_BUILD_CONFIG": json.dumps(SMALL.to_dict()),
        "SNN_VECTORS": str(vec),
        "SNN_VECTORS_DEFAULT": str(vec_default),
        "SNN_SKIP_CONFIG": "1",
    }
    xml = run_tb(  # a failed cocotb test: run_tb returns its results (see rtl_sim.run_tb)
        block="snn_axil_top",
        toplevel="snn_axil_top",
        tb_module="tb_snn_axil_top",
        tb_dir=TB_DIR,
        cfg=SMALL,
        sim="icarus",
        run_tag="skip_config",
        rtl_files=FILES,
        env=env,
    )
    assert results(xml) == (3, 1)
    failed = [
        tc.get("name") for tc in ET.parse(xml).getroot().iter("testcase") if tc.find("failure") is not None
    ]
    assert failed == ["runtime_config"], (failed, failure_messages(xml))
