"""Build and run a cocotb testbench of the SNN core RTL (snn_top and its blocks).

Like cocotb_run.py, but the include path also holds rtl/ (snn_geometry.vh) and the source list
of the whole core is defined once here. One build directory per simulator and configuration,
serialised by a file lock (pytest-xdist), one run directory per test.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from cocotb_tools.check_results import get_results
from cocotb_tools.runner import Verilator, get_runner

from pymodel.config import SnnConfig
from verif.common.cocotb_run import BUILD, LINT_WAIVERS, RTL, cfg_tag, include_dir

CORE_FILES = (
    "snn_top.v", "record_fifo.v", "line_integrator.v", "depth_memory.v", "threshold_unit.v",
    "epoch_scan.v", "epoch_tracker.v", "continuity.v", "fusion.v", "sum_sq_seq.v",
)


def _tool_env() -> None:
    venv_bin = str(Path(sys.executable).parent)
    if os.environ.get("PATH", "").split(os.pathsep)[0] != venv_bin:
        os.environ["PATH"] = venv_bin + os.pathsep + os.environ.get("PATH", "")
    os.environ.pop("VERILATOR_ROOT", None)
    # The wheel's verilated.mk leaves CFG_CXXFLAGS_PCH_I empty, which breaks the parallel (split)
    # build of large models such as snn_top ("Vtop__pch.h.fast: linker input file not found").
    if "CFG_CXXFLAGS_PCH_I" not in os.environ.get("MAKEFLAGS", ""):
        os.environ["MAKEFLAGS"] = (os.environ.get("MAKEFLAGS", "") + " CFG_CXXFLAGS_PCH_I=-include").strip()


REPLAY_CFLAGS = "-O2"  # C++ optimisation of the ports-only (replay) Verilator models


class PortsOnlyVerilator(Verilator):
    """cocotb's Verilator runner without --public-flat-rw: VPI sees the top-level ports only, and
    Verilator may optimise everything inside (the flag made the snn_top model several times slower).
    The runner has no option for it, so the build command is filtered (cocotb_tools 2.1)."""

    def _build_command(self):
        return [[a for a in cmd if a != "--public-flat-rw"] for cmd in super()._build_command()]


def run_tb(
    *,
    block: str,
    toplevel: str,
    tb_module: str,
    tb_dir: Path,
    cfg: SnnConfig,
    sim: str,
    run_tag: str,
    rtl_files: Sequence[str] = CORE_FILES,
    env: Mapping[str, str] | None = None,
    parameters: Mapping[str, int] | None = None,
    plusargs: Sequence[str] = (),
    ports_only: bool = False,
) -> Path:
    """Build once per (block, cfg, sim) and run `tb_module`; returns the results XML path.

    `rtl_files` are names in rtl/ or absolute paths (testbench-only Verilog under verif/).
    `ports_only`: a Verilator build whose VPI sees the toplevel's ports only (PortsOnlyVerilator).
    """
    _tool_env()
    if str(tb_dir) not in sys.path:
        sys.path.insert(0, str(tb_dir))
    base = BUILD / block / cfg_tag(cfg)
    inc = include_dir(block, cfg)
    ports_only = ports_only and sim == "verilator"  # Icarus has no such flag to leave out
    build_args: list[str] = []
    if sim == "verilator":
        build_args = [str(LINT_WAIVERS), "-Wno-fatal", "--x-assign", "fast", "--x-initial", "fast"]
        if ports_only:  # a long-replay model: worth a slower C++ compile (-Os is Verilator's default)
            build_args += ["-CFLAGS", REPLAY_CFLAGS]
    # the build directory is keyed by the RTL's content and the flags: a change means a fresh build
    digest = hashlib.sha1()
    for f in sorted(rtl_files) + ["snn_geometry.vh"]:
        digest.update((RTL / f).read_bytes())
    digest.update(repr(sorted((parameters or {}).items())).encode())
    digest.update(repr(build_args[1:]).encode())  # (the waiver file's path differs between clones)
    build_dir = base / f"{sim}{'_ports' if ports_only else ''}_{digest.hexdigest()[:8]}"
    build_dir.mkdir(parents=True, exist_ok=True)
    runner = PortsOnlyVerilator() if ports_only else get_runner(sim)
    with open(base / f".{sim}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        runner.build(
            sources=[RTL / f for f in rtl_files], includes=[inc, RTL], hdl_toplevel=toplevel,
            build_dir=build_dir, build_args=build_args, timescale=("1ns", "1ps"),
            parameters=dict(parameters or {}),
        )
    run_dir = build_dir / f"run_{run_tag}"
    run_dir.mkdir(parents=True, exist_ok=True)
    xml = run_dir / "results.xml"
    xml.unlink(missing_ok=True)
    try:
        runner.test(
            test_module=tb_module, hdl_toplevel=toplevel, build_dir=build_dir, test_dir=run_dir,
            extra_env=dict(env or {}), results_xml=str(xml), plusargs=list(plusargs),
        )
    except SystemExit:
        # under pytest the runner exits on a failed cocotb test; the caller reads the results
        if not xml.exists():
            raise
    return xml


def results(xml: Path) -> tuple[int, int]:
    """(tests, failed) of a cocotb results file."""
    return get_results(xml)
