"""Training repeats bit for bit, and it learns: the loop, targets, loss and decoding fit together."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from pymodel.cnn.models import VARIANTS
from pymodel.cnn.train import TrainConfig, evaluate, train_model

VARIANT = "squeezenet_yolo"


def squares(n: int, seed: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Textured grey frames with one dark square each (two thirds of them) at a random place and size."""
    h, w = VARIANTS[VARIANT].input_hw
    rng = np.random.default_rng(seed)
    imgs = rng.integers(90, 170, (n, h, w, 3)).astype(np.uint8)
    boxes = []
    for k in range(n):
        if k % 3 == 2:
            boxes.append(np.zeros((0, 4)))
            continue
        s = int(rng.integers(8, 40))
        x0, y0 = int(rng.integers(0, w - s)), int(rng.integers(0, h - s))
        imgs[k, y0:y0 + s, x0:x0 + s] = rng.integers(0, 40, 3)
        boxes.append(np.array([[x0 + s / 2, y0 + s / 2, s, s]], float))
    return imgs, boxes


def state(model: torch.nn.Module) -> dict[str, torch.Tensor]:
    return {k: v.clone() for k, v in model.state_dict().items()}


def test_training_is_deterministic():
    imgs, boxes = squares(32, 0)
    cfg = TrainConfig(epochs=1, batch_size=8, seed=3)
    a, ha = train_model(VARIANT, imgs, boxes, cfg, progress=False)
    b, hb = train_model(VARIANT, imgs, boxes, cfg, progress=False)
    sa, sb = state(a), state(b)
    assert all(torch.equal(sa[k], sb[k]) for k in sa), "same seed and data must give identical weights"
    assert ha["epoch_loss"] == hb["epoch_loss"]
    c, _ = train_model(VARIANT, imgs, boxes, TrainConfig(epochs=1, batch_size=8, seed=4), progress=False)
    sc = state(c)
    assert not all(torch.equal(sa[k], sc[k]) for k in sa), "another seed must change the weights"


@pytest.mark.slow
def test_training_learns_squares():
    imgs, boxes = squares(96, 1)
    cfg = TrainConfig(epochs=16, batch_size=16, lr=4e-3, seed=0, brightness=0.0, contrast=0.0)
    model, hist = train_model(VARIANT, imgs, boxes, cfg, progress=False)
    assert hist["epoch_loss"][-1] < 0.5 * hist["epoch_loss"][0], hist["epoch_loss"]
    test_imgs, test_boxes = squares(30, 2)
    res = evaluate(model, test_imgs, test_boxes, by_size=True)
    assert res["ap50"] > 0.6, res
    assert res["hit_rate"] > 0.7, res
    assert sum(r["n_frames"] for r in res["by_size"]) == res["n_with_prey"]


def test_wrong_input_size_rejected():
    imgs, boxes = squares(16, 0)
    with pytest.raises(ValueError, match="expects"):
        train_model(VARIANT, imgs[:, :64], boxes, TrainConfig(epochs=1), progress=False)


def test_reuse_needs_the_same_recipe_data_and_input_size():
    from dataclasses import asdict, replace

    from pymodel.cnn.pipeline import DATASETS, TRAIN_CONFIGS, trained_alike

    v = "googlenet_yolo"
    cfg = TRAIN_CONFIGS[v]
    meta = {"train": {"config": asdict(cfg)}, "datasets": {k: asdict(d) for k, d in DATASETS.items()},
            "input_hw": list(VARIANTS[v].input_hw)}
    assert trained_alike(meta, v, cfg)
    assert not trained_alike({**meta, "input_hw": [336, 448]}, v, cfg), "a checkpoint of another input size"
    assert not trained_alike(meta, v, replace(cfg, epochs=cfg.epochs + 1))
    assert not trained_alike({**meta, "datasets": {}}, v, cfg)
    older = {k: x for k, x in asdict(cfg).items() if k != "reg_radius"}
    assert trained_alike({**meta, "train": {"config": older}}, v, cfg), "a setting added since reads as its default"
    assert not trained_alike({**meta, "train": {"config": older}}, v, replace(cfg, reg_radius=1))


def test_the_machine_line_names_what_bit_identical_retraining_needs(monkeypatch):
    from pymodel.cnn.pipeline import machine_info

    monkeypatch.delenv("ONEDNN_MAX_CPU_ISA", raising=False)
    monkeypatch.delenv("DNNL_MAX_CPU_ISA", raising=False)
    line = machine_info()
    assert f"torch {torch.__version__} ({torch.backends.cpu.get_cpu_capability()})" in line
    monkeypatch.setenv("ONEDNN_MAX_CPU_ISA", "AVX2")
    assert machine_info().endswith(f"({torch.backends.cpu.get_cpu_capability()}, oneDNN max ISA AVX2)")
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists() and "cpu family" in cpuinfo.read_text():  # x86: the generation, not only the brand
        assert " (family " in line and " model " in line


def test_the_data_fingerprint_sees_one_pixel_one_box_and_where_a_box_belongs():
    from pymodel.cnn.pipeline import data_verdict, set_fingerprint

    imgs, boxes = squares(6, 3)
    ref = set_fingerprint(imgs, boxes)
    assert set_fingerprint(imgs.copy(), [b.copy() for b in boxes]) == ref
    one_pixel = imgs.copy()
    one_pixel[2, 5, 7, 1] ^= 1
    assert set_fingerprint(one_pixel, boxes) != ref
    nudged = [b.copy() for b in boxes]
    nudged[0][0, 0] += 1e-9
    assert set_fingerprint(imgs, nudged) != ref
    # the same boxes, one moved to the next frame: the per-frame counts are part of the fingerprint
    moved = [np.concatenate([boxes[0], boxes[1]]), boxes[1][:0], *boxes[2:]]
    assert set_fingerprint(imgs, moved) != ref

    rec = {"data_sha256": {"train": ref, "check": "c"}}
    assert data_verdict(rec, {"data_sha256": {"train": ref, "check": "c"}}) == "identical"
    assert data_verdict(rec, {"data_sha256": {"train": "x", "check": "c"}}) == "differ (train)"
    assert data_verdict(rec, {}) == "not recorded for the shipped weights"
    assert data_verdict(rec, None) == "not recorded for the shipped weights"
