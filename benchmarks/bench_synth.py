"""Benchmark: Yosys resource estimate of the whole RTL design (scripts/synth.py on the deployed top,
snn_axil_top: snn_top behind its AXI4-Lite register block).

Returns the five figures the paper reports (RAMB36, RAMB18, DSP48, FF, LUT) for the default
configuration (rtl/generated/snn_config.vh), plus the same for the layer-4 + fusion block
(epoch_tracker) on its own. Writes build/synth/util.{json,md} like `make synth`.
"""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _synth_module():
    spec = importlib.util.spec_from_file_location("synth_script", REPO / "scripts" / "synth.py")
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def run() -> dict[str, float | int | str]:
    synth = _synth_module()
    t0 = time.perf_counter()
    top = synth.run(synth.DEFAULT_TOP, REPO / "build" / "synth", quiet=True)["summary"]
    t_top = time.perf_counter() - t0
    trk_files = [REPO / "rtl" / f for f in ("epoch_tracker.v", "continuity.v", "fusion.v", "sum_sq_seq.v")]
    trk = synth.run("epoch_tracker", REPO / "build" / "synth" / "epoch_tracker", files=trk_files,
                    quiet=True)["summary"]
    return {
        "synth_top": synth.DEFAULT_TOP,
        "synth_ramb36": top["ramb36"],
        "synth_ramb18": top["ramb18"],
        "synth_ramb36_equiv": top["ramb36_equiv"],
        "synth_dsp": top["dsp"],
        "synth_ff": top["ff"],
        "synth_lut": top["lut"],
        "synth_seconds": round(t_top, 1),
        "synth_tracker_dsp": trk["dsp"],
        "synth_tracker_ff": trk["ff"],
        "synth_tracker_lut": trk["lut"],
    }


if __name__ == "__main__":
    print(json.dumps(run(), indent=1))
