"""RTL figures of the SNN core (snn_top), measured in a full-size Verilator simulation.

A 640 x 480 synthetic stream (4 epochs of 20k+ events each, dense background) runs back to back
through snn_top under Verilator (the same run as verif/snn_top's full-size test, which also checks
it bit for bit). Reported:
- rtl_cycles_per_event: clocks per record while the core is taking records (the run's span minus
  the epoch closes, over the records; 1.0 means one event per clock, the paper needs 65);
- rtl_epoch_end_cycles: clocks of one epoch close with events (layers 2-4, fusion, the array
  clear and the result handshake), and rtl_epoch_end_cycles_empty for an epoch without events;
- rtl_max_outputs_per_s_at_83mhz: 83.33 MHz / rtl_epoch_end_cycles (paper: 264 outputs/s);
- verilator_cycles_per_s: simulated clocks per CPU second of the simulator process (cocotb
  testbench included, so this is the verification speed, not the bare model's);
- verilator_replay_cycles_per_s: the same for `make sim`'s replay harness on the same stream
  (verif/snn_top/snn_replay_tb.v: records from a source in the simulator, a build that makes only
  the harness's ports visible to VPI), which passes the same checks.
synth_* figures come from benchmarks/bench_synth.py (scripts/synth.py).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

CLOCK_HZ = 1e9 / 12.0  # the paper's 12 ns clock


def run() -> dict[str, float | int | str]:
    from pymodel.config import SnnConfig
    from pymodel.snn import fifo_model
    from verif.common.rtl_sim import results, run_tb
    from verif.replay import run_replay
    from verif.snn_top.test_snn_top import TB_DIR, full_vectors

    cfg = SnnConfig()
    vec = full_vectors()
    with tempfile.TemporaryDirectory() as tmp:
        metrics_path = Path(tmp) / "metrics.json"
        xml = run_tb(block="snn_top", toplevel="snn_top", tb_module="tb_snn_top", tb_dir=TB_DIR, cfg=cfg,
                     sim="verilator", run_tag="bench",
                     env={"SNN_VECTORS": str(vec), "SNN_MODE": "ready", "SNN_METRICS": str(metrics_path)})
        if results(xml) != (1, 0):
            raise RuntimeError("the full-size snn_top run failed its checks (see verif/snn_top)")
        m = json.loads(metrics_path.read_text())
        replay_metrics = Path(tmp) / "replay_metrics.json"
        if results(run_replay(vec, "verilator", "bench", Path(tmp), env={"SNN_METRICS": str(replay_metrics)})) != (1, 0):
            raise RuntimeError("the full-size replay harness run failed its checks (see verif/snn_top)")
        r = json.loads(replay_metrics.read_text())
    close = int(m["close_cycles_full"])
    return {
        "rtl_cycles_per_event": round(float(m["cycles_per_record"]), 4),
        "rtl_epoch_end_cycles": close,
        "rtl_epoch_end_cycles_empty": fifo_model.close_cycles(cfg, True),
        "rtl_max_outputs_per_s_at_83mhz": round(CLOCK_HZ / close, 1),
        "rtl_bench_events_per_epoch_min": int(m["events_per_epoch_min"]),
        "verilator_cycles_per_s": round(m["edges"] / m["sim_cpu_s"], 1),
        "verilator_replay_cycles_per_s": round(r["edges"] / r["sim_cpu_s"], 1),
        "verilator_sim_clocks": int(m["edges"]),
    }


if __name__ == "__main__":
    print(json.dumps(run(), indent=1))
