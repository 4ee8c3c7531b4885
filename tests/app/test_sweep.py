"""Sweep resumption: a finished point is reused only if it was made from the same CNN weights, preset and pursuit."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from pymodel.app import sweep

POINT = {"scenario": "default", "seed": 0, "epoch_us": 1000, "cnn_variant": "squeezenet_yolo",
         "duration": 2.0, "width": 640, "height": 480, "preset": "chase"}


def _store(out: Path, row: dict) -> None:
    (out / "points").mkdir(parents=True, exist_ok=True)
    (out / "points" / f"{sweep.point_key(POINT)}.json").write_text(json.dumps(row))


def test_weights_digest_sees_tensors_not_metadata(tmp_path: Path) -> None:
    """Re-shipping a checkpoint re-measures its metadata: its sweep points stay valid. A changed
    tensor makes them stale."""
    import torch

    from pymodel.cnn.detector import save_weights, weights_digest
    from pymodel.cnn.models import build_model

    torch.manual_seed(0)
    model = build_model("squeezenet_yolo")
    save_weights(tmp_path / "a.pt", "squeezenet_yolo", model, {"cpu_ms": 5.0})
    save_weights(tmp_path / "b.pt", "squeezenet_yolo", model, {"cpu_ms": 6.3, "machine": "other"})
    assert (tmp_path / "a.pt").read_bytes() != (tmp_path / "b.pt").read_bytes()
    assert weights_digest(tmp_path / "a.pt") == weights_digest(tmp_path / "b.pt")
    with torch.no_grad():
        model.head.bias[1] += 1e-3
    save_weights(tmp_path / "c.pt", "squeezenet_yolo", model, {"cpu_ms": 5.0})
    assert weights_digest(tmp_path / "c.pt") != weights_digest(tmp_path / "a.pt")


def test_point_with_same_inputs_is_reused(tmp_path: Path) -> None:
    inputs = sweep.point_inputs(POINT)
    _store(tmp_path, {**POINT, "fused_hit_rate": 0.5, "inputs": inputs})
    assert sweep.finished_row(POINT, tmp_path, inputs)["fused_hit_rate"] == 0.5


@pytest.mark.parametrize("recorded", [None, "weights:0123456789abcdef preset:[]"])
def test_point_from_other_inputs_is_stale(tmp_path: Path, recorded: str | None) -> None:
    row = {**POINT, "fused_hit_rate": 0.5}
    if recorded is not None:
        row["inputs"] = recorded
    _store(tmp_path, row)
    assert sweep.finished_row(POINT, tmp_path, sweep.point_inputs(POINT)) is None


def test_truncated_point_file_runs_again(tmp_path: Path) -> None:
    (tmp_path / "points").mkdir()
    (tmp_path / "points" / f"{sweep.point_key(POINT)}.json").write_text('{"scenario": "def')
    assert sweep.finished_row(POINT, tmp_path, sweep.point_inputs(POINT)) is None


def test_inputs_follow_weights_and_preset() -> None:
    assert sweep.point_inputs(POINT) != sweep.point_inputs({**POINT, "cnn_variant": "googlenet_yolo"})
    assert sweep.point_inputs(POINT) != sweep.point_inputs({**POINT, "preset": "authors"})
    assert sweep.point_inputs(POINT) == sweep.point_inputs(dict(POINT))


def test_inputs_follow_the_evaluation_version(monkeypatch) -> None:
    from pymodel.app import report

    before = sweep.point_inputs(POINT)
    monkeypatch.setattr(report, "EVALUATION_VERSION", report.EVALUATION_VERSION + 1)
    assert sweep.point_inputs(POINT) != before  # the same chase scored another way: the point is stale


def test_inputs_follow_the_hold_derived_from_the_cnn_latency(monkeypatch) -> None:
    from pymodel.cnn import latency

    before = sweep.point_inputs(POINT)
    assert "hold:64" in before  # squeezenet_yolo: 1 ms latency, the preset's hold stands
    monkeypatch.setattr(latency, "fpga_latency_ms", lambda variant: 200.0)
    assert "hold:216" in sweep.point_inputs(POINT)  # a slower CNN: a longer hold, so the point is stale


def test_inputs_follow_the_scenario_definition(monkeypatch) -> None:
    """A changed scenario field (here the simulator's camera mount) or simulator version makes the
    stored point stale."""
    from pymodel.sim import scenario

    before = sweep.point_inputs(POINT)
    assert sweep.point_inputs({**POINT, "scenario": "far"}) != before
    real_load = scenario.load_scenario

    def rigid(name):
        sc = real_load(name)
        return replace(sc, predator=replace(sc.predator, camera_mount="rigid"))

    monkeypatch.setattr(scenario, "load_scenario", rigid)
    assert sweep.point_inputs(POINT) != before
    # and so does a new simulator version (a chase that flies differently from the same fields)
    import pymodel.sim

    monkeypatch.setattr(scenario, "load_scenario", real_load)
    assert sweep.point_inputs(POINT) == before
    monkeypatch.setattr(pymodel.sim, "SIMULATOR_VERSION", pymodel.sim.SIMULATOR_VERSION + 1)
    assert sweep.point_inputs(POINT) != before


def test_pursuit_is_part_of_key_and_inputs(monkeypatch) -> None:
    from pymodel.app import pursuit, target_track
    from pymodel.app.target_track import TrackGains

    track = {**POINT, "pursuit": "track"}
    # the authors' pursuit keeps the key and inputs of points stored before the option existed
    assert sweep.point_key({**POINT, "pursuit": "authors"}) == sweep.point_key(POINT)
    assert sweep.point_inputs({**POINT, "pursuit": "authors"}) == sweep.point_inputs(POINT)
    assert sweep.point_key(track) == sweep.point_key(POINT) + "_track"
    before = sweep.point_inputs(track)
    assert '"standoff_m": 4.5' in before
    assert '"acquire_score": 0.4' in before and "acquire_score" not in sweep.point_inputs(POINT)
    monkeypatch.setitem(pursuit.PURSUITS, "track", {**pursuit.PURSUITS["track"], "standoff_m": 3.0})
    assert sweep.point_inputs(track) != before  # retuned pursuit settings: the stored point is stale
    retuned = sweep.point_inputs(track)
    monkeypatch.setattr(target_track, "TrackGains", lambda: replace(TrackGains(), acquire_score=0.5))
    assert sweep.point_inputs(track) != retuned  # retuned track gains: stale too
    monkeypatch.setattr(target_track, "TrackGains", TrackGains)
    assert sweep.point_inputs(track) == retuned
    monkeypatch.setattr(target_track, "RULES_VERSION", target_track.RULES_VERSION + 1)
    assert sweep.point_inputs(track) != retuned  # new track rules with the same gains: stale too


def test_inputs_follow_the_pursuit_controllers_constants(monkeypatch) -> None:
    from pymodel.app import pursuit
    from pymodel.app.pursuit import PursuitGains

    points = [POINT, {**POINT, "pursuit": "track"}]
    before = [sweep.point_inputs(p) for p in points]
    assert all('"v_back_mps": ' in inputs for inputs in before)
    monkeypatch.setattr(pursuit, "PursuitGains", lambda: replace(PursuitGains(), v_back_mps=9.0))
    after = [sweep.point_inputs(p) for p in points]
    assert all(a != b for a, b in zip(after, before)), "a retuned controller makes every pursuit's points stale"


def test_tables_hold_every_row_and_column(tmp_path: Path) -> None:
    row = {**POINT, "pursuit": "authors", "cnn_latency_ms": 1.064, "fused_hit_rate": 0.98765, "snn_hit_rate": None}
    sweep.write_tables(tmp_path, [row, {**row, "seed": 1}], sweep.sweep_command(["--seeds", "0,1"]))
    md = (tmp_path / "sweep.md").read_text().splitlines()
    assert md[0] == "Command: `python -m pymodel sweep --seeds 0,1`" and md[2] == "| " + " | ".join(sweep.COLUMNS) + " |"
    assert len(md) == 6 and "| 0.988 |" in md[4] and "| n/a |" in md[4]  # floats to 3 digits, missing as n/a
    with open(tmp_path / "sweep.csv") as f:
        assert len(f.read().splitlines()) == 3
    assert sweep.sweep_command([]) == "make sweep"


def test_grid_of_all_scenarios_holds_every_shipped_one_per_seed() -> None:
    from argparse import Namespace

    from pymodel.sim.scenario import shipped_scenarios

    args = Namespace(scenarios="all", seeds="0,1", epoch_us="1000", variants="googlenet_yolo", duration=10.0,
                     width=640, height=480, preset="chase", pursuit="track")
    points = sweep.grid(args)
    assert len(shipped_scenarios()) >= 7
    assert sorted((p["scenario"], p["seed"]) for p in points) == sorted(
        (sc, s) for sc in shipped_scenarios() for s in (0, 1))
    assert {p["duration"] for p in points} == {10.0}
    assert len({sweep.point_key(p) for p in points}) == len(points)


def test_a_point_runs_writes_its_row_and_is_then_reused(tmp_path: Path) -> None:
    # a 0.3 s chase on 160 x 120 frames: the row a sweep stores, read back as finished
    p = {"scenario": "default", "seed": 0, "epoch_us": 1000, "cnn_variant": "squeezenet_yolo", "duration": 0.3,
         "width": 160, "height": 120, "preset": "chase", "pursuit": "track"}
    row = sweep.run_point(p, str(tmp_path))
    assert (tmp_path / "points" / f"{sweep.point_key(p)}.json").is_file()
    assert row["epochs"] in (300, 301) and 0.0 <= row["fused_hit_rate"] <= 1.0
    assert set(row["track"]) >= {"acquisitions", "switches", "losses", "cnn_picks"}
    assert sweep.finished_row(p, tmp_path, sweep.point_inputs(p)) == json.loads(json.dumps(row))
    authors = sweep.run_point({**p, "pursuit": "authors"}, str(tmp_path))
    assert authors["track"] is None  # no track runs in the authors' pursuit
