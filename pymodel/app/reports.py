"""`python -m pymodel reports`: a markdown table of chosen keys from several `sim` report.json files.

The README's and the docs' tables of chases are printed by this command from the runs' reports,
so no figure is copied by hand. A column is a report key; a dotted key reads a nested one
(`pursuit.mode`). A key that a report lacks (an older report) prints as "n/a".
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from pymodel.errors import InputError

DEFAULT_COLUMNS = ("scenario", "seed", "pursuit.mode", "fused_hit_rate", "snn_hit_rate", "cnn_hit_rate",
                   "vibe_hit_rate", "authors_hit_rate", "prey_in_view_fraction", "chase_wall_s")


def add_parser(sub) -> None:
    p = sub.add_parser("reports", help="markdown table of keys from sim report.json files")
    p.add_argument("reports", nargs="+", help="report.json files, or the run folders that hold them")
    p.add_argument("--columns", default=",".join(DEFAULT_COLUMNS),
                   help="comma-separated report keys; dotted for nested keys (default: %(default)s)")
    p.add_argument("--digits", type=int, default=3, help="decimals of float cells")
    p.set_defaults(func=main)


def read_report(path: Path) -> dict[str, Any]:
    """The report of a run: ``path`` is its report.json or the folder holding it."""
    f = path / "report.json" if path.is_dir() else path
    try:
        report = json.loads(f.read_text())
    except OSError as exc:
        raise InputError(str(f), "", f"cannot read the report ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(str(f), f"line {exc.lineno}", f"not valid JSON ({exc.msg})") from None
    if not isinstance(report, dict):
        raise InputError(str(f), "", "a report is a JSON object of keys")
    return report


def lookup(report: dict[str, Any], key: str) -> Any:
    """The value at a dotted ``key``, or None when the report lacks it."""
    value: Any = report
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def markdown_table(reports: list[dict[str, Any]], columns: list[str], digits: int = 3) -> str:
    def cell(v: Any) -> str:
        if v is None:
            return "n/a"
        if isinstance(v, float):
            return f"{v:.{digits}f}"
        return str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + " --- |" * len(columns)]
    lines += ["| " + " | ".join(cell(lookup(r, c)) for c in columns) + " |" for r in reports]
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    try:
        reports = [read_report(Path(p)) for p in args.reports]
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(markdown_table(reports, [c.strip() for c in args.columns.split(",") if c.strip()], args.digits))
    return 0
