"""`pymodel reports`: the table of chase reports the README and docs print."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pymodel.app import reports
from pymodel.cli import main


def _write(folder: Path, report: dict) -> Path:
    folder.mkdir(parents=True)
    (folder / "report.json").write_text(json.dumps(report))
    return folder


def test_table_reads_folders_files_and_dotted_keys(tmp_path: Path, capsys) -> None:
    a = _write(tmp_path / "a", {"scenario": "hall", "fused_hit_rate": 0.99612, "pursuit": {"mode": "track"}})
    b = _write(tmp_path / "b", {"scenario": "far", "fused_hit_rate": 0.5})  # older report: no pursuit key
    assert main(["reports", str(a), str(b / "report.json"), "--columns", "scenario,pursuit.mode,fused_hit_rate"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "| scenario | pursuit.mode | fused_hit_rate |",
        "| --- | --- | --- |",
        "| hall | track | 0.996 |",
        "| far | n/a | 0.500 |",
    ]


def test_mean_by_groups_float_columns(tmp_path: Path, capsys) -> None:
    runs = [("t1", "track", 1.0, 0.5), ("t2", "track", 0.5, 1.0), ("a1", "authors", 0.25, 0.5)]
    folders = [_write(tmp_path / name, {"scenario": name, "seed": 100, "pursuit": {"mode": mode},
                                        "fused_hit_rate": fused, "prey_in_view_fraction": view})
               for name, mode, fused, view in runs]
    assert main(["reports", *map(str, folders), "--mean-by", "pursuit.mode",
                 "--columns", "scenario,seed,pursuit.mode,fused_hit_rate,prey_in_view_fraction"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[-2:] == [
        "| mean of 2 |  | track | 0.750 | 0.750 |",  # ints (the seed) are not averaged
        "| mean of 1 |  | authors | 0.250 | 0.500 |",
    ]
    # a group where a float column is missing in one report leaves that cell empty
    (tmp_path / "t2" / "report.json").write_text(json.dumps({"scenario": "t2", "pursuit": {"mode": "track"}}))
    assert main(["reports", str(folders[0]), str(folders[1]), "--mean-by", "pursuit.mode",
                 "--columns", "scenario,pursuit.mode,fused_hit_rate"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "| mean of 2 | track |  |"


def test_lookup_stops_at_a_non_object() -> None:
    assert reports.lookup({"pursuit": "authors"}, "pursuit.mode") is None
    assert reports.lookup({"a": {"b": {"c": 3}}}, "a.b.c") == 3


@pytest.mark.parametrize("content, problem", [(None, "cannot read the report"), ("{\"scenario\": ", "not valid JSON"),
                                              ("[1, 2]", "JSON object")])
def test_bad_report_names_the_file(tmp_path: Path, capsys, content: str | None, problem: str) -> None:
    f = tmp_path / "report.json"
    if content is not None:
        f.write_text(content)
    assert main(["reports", str(f)]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and problem in err
