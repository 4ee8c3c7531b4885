"""Replay a golden vector directory through the RTL top (snn_top) and report the comparison.

This is the entry point `make sim` uses (pymodel/app/rtl_check.py). The records go back to back
into snn_top with an always-ready result sink, from a source in the simulator
(verif/snn_top/snn_replay_tb.v, which keeps the rules of tb_snn_top's cocotb driver; test_snn_top
checks that both give the same accept and result edges), and the cocotb test tb_snn_replay then
checks the log exactly as tb_snn_top does: every epoch and both histograms bit for bit, every epoch
close timed against pymodel.snn.fifo_model. The build is for the vector directory's own configuration.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

from pymodel.snn.vectors import read_vectors
from verif.common.cocotb_run import failure_messages
from verif.common.rtl_sim import CORE_FILES, results, run_tb
from verif.common.snn_io import write_replay_plan

TB_DIR = Path(__file__).resolve().parent / "snn_top"
REPLAY_BLOCK = "snn_replay"  # its builds are under build/verif/snn_replay/<config>/
REPLAY_FILES = (*CORE_FILES, str(TB_DIR / "snn_replay_tb.v"))


def run_replay(vec_dir: str | Path, sim: str, run_tag: str, work: Path, env: dict[str, str] | None = None) -> Path:
    """Write the item file of `vec_dir` into `work`, run tb_snn_replay on it; returns the results XML."""
    vec = read_vectors(vec_dir)
    if vec.arrival is not None:
        raise ValueError(f"{vec_dir}: arrival.bin asks for a clock-exact sensor replay, which the harness "
                         "does not do (verif/snn_top/tb_snn_top.py does)")
    plan, log = work / "plan.hex", work / "replay.log"
    write_replay_plan(vec, plan)
    return run_tb(block=REPLAY_BLOCK, toplevel="snn_replay_tb", tb_module="tb_snn_replay", tb_dir=TB_DIR,
                  cfg=vec.config, sim=sim, run_tag=run_tag, rtl_files=REPLAY_FILES, ports_only=True,
                  env={"SNN_VECTORS": str(Path(vec_dir).resolve()), "SNN_REPLAY_LOG": str(log), **(env or {})},
                  plusargs=[f"+REPLAY_PLAN={plan}", f"+REPLAY_LOG={log}", f"+REPLAY_EPOCHS={len(vec.epochs)}"])


def replay_vectors(vec_dir: str | Path, sim: str = "verilator") -> dict[str, Any]:
    """Run the vectors through snn_top under `sim`; returns bit_exact, epochs_compared,
    first_mismatch (None when exact), cycles_per_event (clocks per record while taking records)
    and epoch_end_cycles (clocks of the longest epoch close)."""
    vec = read_vectors(vec_dir)
    with tempfile.TemporaryDirectory() as tmp:
        metrics_path = Path(tmp) / "metrics.json"
        xml = run_replay(vec_dir, sim, f"replay_{Path(vec_dir).name}", Path(tmp),
                         env={"SNN_METRICS": str(metrics_path)})
        tests, failed = results(xml)
        metrics = json.loads(metrics_path.read_text()) if metrics_path.exists() else {}
    exact = tests == 1 and failed == 0
    messages = [] if exact else failure_messages(xml)
    return {
        "bit_exact": exact,
        "epochs_compared": len(vec.epochs),
        "first_mismatch": None if exact else (messages[0][:2000] if messages else "the testbench did not finish"),
        "cycles_per_event": metrics.get("cycles_per_record"),
        "epoch_end_cycles": metrics.get("close_cycles_full"),
        "sim_wall_s": metrics.get("sim_wall_s"),
        "results_xml": str(xml),
    }
