#!/usr/bin/env python3
"""Yosys synthesis estimate for Xilinx 7-series: resource counts of a top against xc7z035 and the paper.

Runs `synth_xilinx -family xc7 -top TOP -flatten -noiopad` on every rtl/*.v (the generated
snn_config.vh on the include path) and turns `stat -json` into the five figures the paper reports:
RAMB36, RAMB18, DSP48, FF and LUT. There is no Vivado on this machine, so these are estimates:
Yosys 0.23 infers block RAM and DSPs like Vivado, but its LUT count is typically 20-30 % off and
it reports no timing (docs/rtl_tools.md). Outputs, written atomically into --out:
  util.json   summary figures, the device totals, the paper's figures and Yosys' cell counts
  util.md     the same as a table (also printed)
  yosys.log   the full Yosys log;  stat.json  the raw `stat -json`
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# the top users deploy: snn_top behind its AXI4-Lite register block (rtl/snn_axil_top.v)
DEFAULT_TOP = "snn_axil_top"

# xc7z035 programmable logic (AMD DS190, Zynq-7000 overview: Z-7035)
DEVICE = "xc7z035"
DEVICE_TOTALS = {"ramb36": 500, "ramb18": 1000, "dsp": 900, "ff": 343_800, "lut": 171_900}
# Lele et al. 2022, section 3.4 (the whole SNN + fusion design on the xc7z035)
PAPER = {"ramb36": 375, "dsp": 1, "ff": 1_073, "lut": 1_782}

FF_CELLS = ("FDRE", "FDSE", "FDCE", "FDPE", "LDCE", "LDPE")
LUT_CELLS = ("LUT1", "LUT2", "LUT3", "LUT4", "LUT5", "LUT6", "INV")  # INV becomes a LUT1 in Vivado
# LUT-based memories and shift registers, in the LUTs (SLICEM LUT6) each one occupies
LUTRAM_CELLS = {
    "RAM32X1S": 1, "RAM64X1S": 1, "RAM128X1S": 2, "RAM256X1S": 4,
    "RAM32X1D": 2, "RAM64X1D": 2, "RAM128X1D": 4, "RAM32M": 4, "RAM64M": 4,
    "SRL16E": 1, "SRLC16E": 1, "SRLC32E": 1,
}


def summarise(cells: dict[str, int]) -> dict[str, int]:
    """The paper's five figures (+ a split of LUTs into logic and memory) from Yosys cell counts."""
    lut_logic = sum(cells.get(c, 0) for c in LUT_CELLS)
    lut_mem = sum(n * cells.get(c, 0) for c, n in LUTRAM_CELLS.items())
    ramb36 = cells.get("RAMB36E1", 0)
    ramb18 = cells.get("RAMB18E1", 0)
    return {
        "ramb36": ramb36,
        "ramb18": ramb18,
        "ramb36_equiv": ramb36 + (ramb18 + 1) // 2,
        "dsp": cells.get("DSP48E1", 0),
        "ff": sum(cells.get(c, 0) for c in FF_CELLS),
        "lut": lut_logic + lut_mem,
        "lut_logic": lut_logic,
        "lut_mem": lut_mem,
        "carry4": cells.get("CARRY4", 0),
    }


def _pct(used: int, total: int) -> str:
    return f"{100.0 * used / total:.2f} %"


def table(top: str, s: dict[str, int]) -> str:
    """Markdown table: used, xc7z035 total and share, the paper's figure and our ratio to it."""
    rows = [
        ("RAMB36", "ramb36"), ("RAMB18", "ramb18"), ("DSP48", "dsp"), ("FF", "ff"), ("LUT", "lut"),
    ]
    lines = [
        f"Yosys synth_xilinx estimate of `{top}` (no Vivado here: LUTs +-20-30 %, no timing)",
        "",
        f"| resource | used | {DEVICE} total | used / total | paper | used / paper |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for label, key in rows:
        used, total = s[key], DEVICE_TOTALS[key]
        paper = PAPER.get(key)
        ratio = (f"{used / paper:.2f}x" if paper else "-") if paper is not None else "-"
        lines.append(f"| {label} | {used:,} | {total:,} | {_pct(used, total)} | "
                     f"{f'{paper:,}' if paper is not None else '-'} | {ratio} |")
    lines += [
        "",
        f"RAMB36 equivalents (RAMB36 + RAMB18 / 2): {s['ramb36_equiv']:,} of {DEVICE_TOTALS['ramb36']} "
        f"(paper: {PAPER['ramb36']}); LUTs: {s['lut_logic']:,} logic + {s['lut_mem']:,} as memory/SRL; "
        f"CARRY4: {s['carry4']:,}.",
    ]
    return "\n".join(lines) + "\n"


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def yosys_script(files: list[Path], includes: list[Path], top: str, stat_json: Path) -> str:
    incs = " ".join(f"-I{p}" for p in includes)
    reads = "\n".join(f"read_verilog -sv {incs} {f}" for f in files)
    return (
        f"{reads}\n"
        f"synth_xilinx -family xc7 -top {top} -flatten -noiopad\n"
        f"tee -q -o {stat_json} stat -json\n"
        f"stat\n"
    )


def run(top: str = DEFAULT_TOP, out: Path = REPO / "build" / "synth", rtl: Path = REPO / "rtl",
        include: Path | None = None, files: list[Path] | None = None, quiet: bool = False) -> dict:
    """Synthesise `top`, write util.json / util.md / yosys.log / stat.json into `out`; returns util.json.

    Raises RuntimeError with the end of the Yosys log when Yosys is missing or fails.
    """
    include = include or rtl / "generated"
    if shutil.which("yosys") is None:
        raise RuntimeError("yosys not found on PATH (Debian package `yosys`, `make setup`)")
    if not (include / "snn_config.vh").is_file():
        raise RuntimeError(f"{include / 'snn_config.vh'} is missing (run `python -m pymodel gen`)")
    files = files or sorted(rtl.glob("*.v"))
    if not files:
        raise RuntimeError(f"no *.v files in {rtl}")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out, prefix=".synth.") as tmpd:
        tmp = Path(tmpd)
        script = tmp / "synth.ys"
        stat_tmp = tmp / "stat.json"
        script.write_text(yosys_script(files, [include, rtl], top, stat_tmp))
        res = subprocess.run(["yosys", "-q", "-l", str(tmp / "yosys.log"), "-s", str(script)],
                             capture_output=True, text=True)
        log = (tmp / "yosys.log").read_text() if (tmp / "yosys.log").exists() else ""
        if res.returncode != 0 or not stat_tmp.exists():
            tail = "\n".join((log + res.stderr).strip().splitlines()[-25:])
            raise RuntimeError(f"yosys failed on top '{top}' (exit {res.returncode}):\n{tail}")
        stat = json.loads(stat_tmp.read_text())
        os.replace(tmp / "yosys.log", out / "yosys.log")
        os.replace(stat_tmp, out / "stat.json")
    cells = {k: int(v) for k, v in stat["design"].get("num_cells_by_type", {}).items()}
    s = summarise(cells)
    util = {
        "top": top,
        "tool": stat.get("creator", "yosys"),
        "flow": "synth_xilinx -family xc7 -flatten -noiopad",
        "device": DEVICE,
        "summary": s,
        "device_totals": DEVICE_TOTALS,
        "paper": PAPER,
        "cells_by_type": dict(sorted(cells.items())),
        "files": [str(f.relative_to(REPO)) if f.is_relative_to(REPO) else str(f) for f in files],
    }
    md = table(top, s)
    _write_atomic(out / "util.json", json.dumps(util, indent=1) + "\n")
    _write_atomic(out / "util.md", md)
    if not quiet:
        print(md, end="")
    return util


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", default=DEFAULT_TOP, help=f"top module [{DEFAULT_TOP}]")
    ap.add_argument("--out", type=Path, default=REPO / "build" / "synth", help="output folder [build/synth]")
    ap.add_argument("--rtl", type=Path, default=REPO / "rtl", help="folder of the *.v files [rtl/]")
    ap.add_argument("--include", type=Path, default=None, help="folder of snn_config.vh [RTL/generated]")
    ap.add_argument("--quiet", action="store_true", help="do not print the table")
    ap.add_argument("files", nargs="*", type=Path, help="synthesise only these files (default: every *.v)")
    args = ap.parse_args(argv)
    try:
        run(args.top, args.out.resolve(), args.rtl.resolve(), args.include and args.include.resolve(),
            [f.resolve() for f in args.files] or None, args.quiet)
    except RuntimeError as exc:
        print(f"synth: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
