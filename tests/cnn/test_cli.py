"""``python -m pymodel cnn ...``: the sub-commands run and bad input ends with a named error, exit 2."""

from __future__ import annotations

import json

import torch

from pymodel.cli import main
from pymodel.cnn.detector import save_weights
from pymodel.cnn.models import build_model


def test_latency_command(capsys):
    assert main(["cnn", "latency", "--variant", "squeezenet_yolo"]) == 0
    rec = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert rec["variant"] == "squeezenet_yolo" and rec["macs"] > 0 and rec["cpu_ms_1thread"] > 0
    assert rec["fpga_epochs_est"] >= 1


def test_eval_missing_data_is_named(tmp_path, capsys):
    torch.manual_seed(0)
    w = tmp_path / "w.pt"
    save_weights(w, "squeezenet_yolo", build_model("squeezenet_yolo"), {})
    code = main(["cnn", "eval", "--variant", "squeezenet_yolo", "--weights", str(w),
                 "--data", str(tmp_path / "nope"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert "annotations.json" in err and "not found" in err


def test_detect_unreadable_image(tmp_path, capsys):
    torch.manual_seed(0)
    w = tmp_path / "w.pt"
    save_weights(w, "squeezenet_yolo", build_model("squeezenet_yolo"), {})
    bad = tmp_path / "x.png"
    bad.write_bytes(b"garbage")
    assert main(["cnn", "detect", "--variant", "squeezenet_yolo", "--weights", str(w), str(bad)]) == 2
    assert "cannot be read as an image" in capsys.readouterr().err


def test_ship_refuses_weights_that_are_not_the_recipes(tmp_path, capsys):
    from pymodel.cnn.detector import WEIGHTS_DIR
    from pymodel.cnn.pipeline import TRAIN_CONFIGS

    other_kernels = "native" if TRAIN_CONFIGS["squeezenet_yolo"].kernels == "portable" else "portable"
    before = {p.name: p.stat().st_mtime_ns for p in WEIGHTS_DIR.iterdir()}
    for extra in (["--seed", "1"], ["--epochs-scale", "0.5"], ["--kernels", other_kernels]):
        code = main(["cnn", "train-all", "--out", str(tmp_path / "out"), "--variant", "squeezenet_yolo",
                     "--ship", "--quiet", *extra])
        assert code == 2
        assert "--ship ships the recipe's weights" in capsys.readouterr().err
    assert not (tmp_path / "out").exists(), "refused before any set was generated"
    assert {p.name: p.stat().st_mtime_ns for p in WEIGHTS_DIR.iterdir()} == before
