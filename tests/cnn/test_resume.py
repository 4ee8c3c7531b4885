"""A training that is paused or interrupted continues to the same weights, bit for bit, as one without
a break; a state of other settings is not continued, and a broken one is named."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import cv2
import pytest
import torch
from test_train import VARIANT, squares, state

from pymodel.cli import main
from pymodel.cnn import kernels, pipeline
from pymodel.cnn.train import Resume, TrainConfig, TrainingPaused, train_model
from pymodel.errors import InputError

# four short epochs with a mining scan at the start of the third: the pauses below fall before it
# (the resumed run mines) and after it (the resumed run must get the mined spots back; the low
# mining score gives every frame its three spots, where this young model has no box above 0.05)
CFG = TrainConfig(epochs=4, batch_size=8, seed=5, hard_negative_p=0.5, mine_every=2, mine_min_score=0.001)


def same_weights(a: torch.nn.Module, b: torch.nn.Module) -> bool:
    sa, sb = state(a), state(b)
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)


def test_paused_twice_the_training_ends_with_the_weights_of_one_run(tmp_path):
    imgs, boxes = squares(24, 6)
    whole, h_whole = train_model(VARIANT, imgs, boxes, CFG, progress=False)
    resume = Resume(tmp_path / "state.pt", "key")
    for done in (1, 3):
        with pytest.raises(TrainingPaused) as paused:
            train_model(VARIANT, imgs, boxes, CFG, progress=False, resume=resume, stop=lambda d, at=done: d == at)
        assert paused.value.epochs_done == done and resume.path.is_file()
    pieces, h_pieces = train_model(VARIANT, imgs, boxes, CFG, progress=False, resume=resume,
                                   stop=lambda d: d in (1, 3))  # asked again only after epochs 3 and 4 ran
    assert same_weights(whole, pieces)
    assert h_pieces["epoch_loss"] == h_whole["epoch_loss"]
    assert h_pieces["mined_per_frame"] == h_whole["mined_per_frame"] == [3.0]
    assert [p.name for p in tmp_path.iterdir()] == ["state.pt"], "no temporary file is left behind"


# the same in a process on the portable kernels (the long trainings a pause is for), printing the verdict
PORTABLE_PROBE = r"""
import sys, tempfile
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from test_resume import CFG, same_weights
from test_train import VARIANT, squares
from dataclasses import replace
from pymodel.cnn.train import Resume, TrainingPaused, train_model

cfg = replace(CFG, kernels="portable", epochs=3)
imgs, boxes = squares(24, 6)
whole, _ = train_model(VARIANT, imgs, boxes, cfg, progress=False)
resume = Resume(Path(tempfile.mkdtemp()) / "state.pt", "key")
try:
    train_model(VARIANT, imgs, boxes, cfg, progress=False, resume=resume, stop=lambda d: d == 2)
except TrainingPaused:
    pieces, _ = train_model(VARIANT, imgs, boxes, cfg, progress=False, resume=resume)
    print("same" if same_weights(whole, pieces) else "differ")
"""


def test_a_paused_training_on_the_portable_kernels_ends_with_the_weights_of_one_run():
    env = {k: v for k, v in os.environ.items() if k not in kernels.PORTABLE_ENV}
    proc = subprocess.run([sys.executable, "-c", PORTABLE_PROBE, str(Path(__file__).parent)],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().splitlines()[-1] == "same"


def test_a_state_of_other_settings_is_not_continued(tmp_path, capsys):
    imgs, boxes = squares(24, 6)
    path = tmp_path / "state.pt"
    with pytest.raises(TrainingPaused):  # a state of another seed: continued, it would give other weights
        train_model(VARIANT, imgs, boxes, replace(CFG, seed=6), progress=False, resume=Resume(path, "a"),
                    stop=lambda d: True)
    other, _ = train_model(VARIANT, imgs, boxes, CFG, progress=False, resume=Resume(path, "b"))
    assert "training starts over" in capsys.readouterr().out
    whole, _ = train_model(VARIANT, imgs, boxes, CFG, progress=False)
    assert same_weights(other, whole)


def test_a_broken_state_is_named(tmp_path):
    imgs, boxes = squares(12, 6)
    path = tmp_path / "state.pt"
    path.write_bytes(b"not a state")
    with pytest.raises(InputError, match="not a readable training state") as err:
        train_model(VARIANT, imgs, boxes, CFG, progress=False, resume=Resume(path, "k"))
    assert str(path) in str(err.value)


def write_squares_set(root: Path, n: int, seed: int) -> Path:
    """A COCO folder of the test squares at the variant's input size (no resizing on loading)."""
    imgs, boxes = squares(n, seed)
    (root / "images").mkdir(parents=True)
    images, anns = [], []
    for k, (img, bx) in enumerate(zip(imgs, boxes, strict=True)):
        name = f"images/{k:06d}.png"
        cv2.imwrite(str(root / name), img[..., ::-1])
        images.append({"id": k, "file_name": name, "width": img.shape[1], "height": img.shape[0]})
        anns += [{"id": len(anns) + 1, "image_id": k, "category_id": 1,
                  "bbox": [float(cx - w / 2), float(cy - h / 2), float(w), float(h)]} for cx, cy, w, h in bx]
    doc = {"images": images, "annotations": anns, "categories": [{"id": 1, "name": "drone"}]}
    (root / "annotations.json").write_text(json.dumps(doc))
    return root


def test_train_all_jobs_pause_at_the_deadline_and_reuse_continues(tmp_path):
    paths = {name: write_squares_set(tmp_path / "data" / name, n, seed)
             for name, n, seed in (("train", 24, 6), ("heldout", 6, 7), ("check", 6, 8))}
    cfg = replace(CFG, epochs=2)
    whole = tmp_path / "whole"
    whole.mkdir()
    rec = pipeline.train_variant(VARIANT, paths, whole, cfg, progress=False)
    paused_dir = tmp_path / "paused"
    paused_dir.mkdir()
    job = (VARIANT, paths, paused_dir, cfg, False, False, time.time() - 1.0)  # past its deadline: one epoch
    paused = pipeline._train_job(job)["paused"]
    assert paused.epochs_done == 1 and paused.path == pipeline.state_path(paused_dir, VARIANT)
    assert not (paused_dir / f"{VARIANT}.pt").exists()
    resumed = pipeline._train_job(job[:5] + (True, None))  # --reuse, no time limit
    assert not paused.path.exists(), "the state goes once the weights are kept"
    assert pipeline.weights_match(whole / f"{VARIANT}.pt", paused_dir / f"{VARIANT}.pt")
    assert resumed["train"]["epoch_loss"] == rec["train"]["epoch_loss"]


def test_the_cli_exits_75_on_a_pause(tmp_path, monkeypatch, capsys):
    def pause(*_args, **_kwargs):
        raise TrainingPaused(VARIANT, 1, 4, tmp_path / "s.pt")

    monkeypatch.setattr(pipeline, "train_all", pause)
    assert main(["cnn", "train-all", "--out", str(tmp_path), "--time-limit", "1", "--quiet"]) == 75
    assert "run the same command with --reuse to continue" in capsys.readouterr().err
