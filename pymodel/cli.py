"""Command-line entry point: ``python -m pymodel <command> ...``.

Each command lives in its own module, which provides ``add_parser(subparsers)``; the parser it
adds sets ``func(args) -> int`` (the exit code). Only the module of the command being run is
imported, so `--help` and light commands do not pay for torch or MuJoCo.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# command name -> (module that implements it, one-line help for the command list)
COMMANDS: dict[str, tuple[str, str]] = {
    "gen": ("pymodel.gen", "emit the Verilog include and C++ header from the configuration"),
    "vectors": ("pymodel.snn.cli", "write golden test-vector directories for RTL / HLS / equivalence tests"),
    "events": ("pymodel.events.cli", "inspect and convert event files (npz, txt, HDF5, AEDAT4)"),
    "emulate": ("pymodel.events.emulator.cli", "turn frames into DVS events with the emulator"),
    "scene": ("pymodel.sim.cli", "simulator scenarios: list, render, export a CNN dataset"),
    "cnn": ("pymodel.cnn.cli", "train, evaluate and time the CNN drone detectors"),
    "sim": ("pymodel.app.sim", "closed-loop chase + RTL replay + metrics + report (the main job)"),
    "sweep": ("pymodel.app.sweep", "design-space sweep (epoch x CNN x scenario x seed) on Dask"),
    "reports": ("pymodel.app.reports", "markdown table of keys from sim report.json files"),
    "diagnose": ("pymodel.app.diagnose", "short chases: why the SNN / fused output misses, open-loop sweeps"),
}


def _command_of(argv: list[str]) -> str | None:
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


def build_parser(argv: list[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pymodel",
        description="Hybrid event + frame target localisation: golden model, simulator and tools.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    chosen = _command_of(argv)
    for name, (module, help_text) in COMMANDS.items():
        if name == chosen:
            importlib.import_module(module).add_parser(sub)
        else:
            sub.add_parser(name, help=help_text)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(argv).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
