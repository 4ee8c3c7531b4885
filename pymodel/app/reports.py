"""`python -m pymodel reports`: a markdown table of chosen keys from several `sim` report.json files.

The README's and the docs' tables of chases are printed by this command from the runs' reports,
so no figure is copied by hand. A column is a report key; a dotted key reads a nested one
(`pursuit.mode`). A key that a report lacks (an older report) prints as "n/a". `--mean-by KEY`
appends one row per value of KEY with the mean of every float column over the reports of that
value (how the pursuits were compared over many chases).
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
    p.add_argument("--mean-by", default=None, metavar="KEY",
                   help="append per value of KEY (dotted) a row of the means of the float columns")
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


def markdown_table(rows: list[list[Any]], columns: list[str], digits: int = 3) -> str:
    def cell(v: Any) -> str:
        if v is None:
            return "n/a"
        if isinstance(v, float):
            return f"{v:.{digits}f}"
        return str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + " --- |" * len(columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def mean_rows(reports: list[dict[str, Any]], columns: list[str], by: str) -> list[list[Any]]:
    """One row per value of ``by`` (in order of appearance): the group's value in the ``by`` column,
    "mean of N" in the first other column that is not averaged, the mean of each column whose
    values in the group are all floats, and "" elsewhere."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in reports:
        groups.setdefault(str(lookup(r, by)), []).append(r)
    rows = []
    for value, group in groups.items():
        row: list[Any] = []
        for c in columns:
            vals = [lookup(r, c) for r in group]
            if c == by:
                row.append(value)
            elif all(isinstance(v, float) for v in vals):
                row.append(sum(vals) / len(vals))
            else:
                row.append(None)
        label = next((i for i, c in enumerate(columns) if c != by and row[i] is None), None)
        rows.append(["" if v is None else v for v in row])
        if label is not None:
            rows[-1][label] = f"mean of {len(group)}"
    return rows


def main(args: argparse.Namespace) -> int:
    try:
        reports = [read_report(Path(p)) for p in args.reports]
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    columns = [c.strip() for c in args.columns.split(",") if c.strip()]
    rows = [[lookup(r, c) for c in columns] for r in reports]
    if args.mean_by:
        rows += mean_rows(reports, columns, args.mean_by)
    print(markdown_table(rows, columns, args.digits))
    return 0
