"""The shipped weights load and reproduce the AP50 their model card reports, on the check set that
the simulator regenerates here at its fixed seed (full 640 x 480 frames through the public API)."""

from __future__ import annotations

import numpy as np
import pytest

from pymodel.cnn.detector import WEIGHTS_DIR, load_detector, weights_path
from pymodel.cnn.metrics import average_precision
from pymodel.cnn.models import VARIANTS
from pymodel.cnn.pipeline import (
    CHECK_AP50_TOLERANCE,
    DATASETS,
    FRAME_H,
    FRAME_W,
    TRAIN_CONFIGS,
    shipped_metrics,
    trained_alike,
)


@pytest.fixture(scope="module")
def check_set(tmp_path_factory):
    from pymodel.cnn.data import ensure_generated, load_frames, read_coco

    spec = DATASETS["check"]
    root = ensure_generated(tmp_path_factory.mktemp("cnn") / "check", spec.n_frames, spec.seed, FRAME_W, FRAME_H)
    ds = read_coco(root)
    return load_frames(ds), ds.boxes


def test_model_card_and_metrics_present():
    card = WEIGHTS_DIR / "MODEL_CARD.md"
    assert card.is_file(), "pymodel/cnn/weights/MODEL_CARD.md must ship with the weights"
    recs = shipped_metrics()
    assert set(recs) == set(VARIANTS), f"metrics.json must cover every variant, has {sorted(recs)}"
    for v in VARIANTS:
        assert v in card.read_text()
        assert weights_path(v).stat().st_size < 8e6, "each weights file stays a few MB"
        assert tuple(recs[v]["input_hw"]) == VARIANTS[v].input_hw, f"{v}: metrics.json is of another input size"
        assert "matches_shipped" not in recs[v], "a training run's comparison, not a property of the shipped weights"


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_shipped_weights_were_trained_with_the_current_recipe(variant):
    # `make train-cnn` trains TRAIN_CONFIGS on DATASETS: a recipe changed without retraining and
    # shipping would leave weights that the make target no longer reproduces. Settings added since a
    # checkpoint was trained default to the old behaviour, so a missing one reads as its default.
    assert trained_alike(load_detector(variant).meta, variant, TRAIN_CONFIGS[variant])


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_shipped_weights_reproduce_check_ap50(variant, check_set):
    frames, boxes = check_set
    det = load_detector(variant)
    assert det.meta["check"]["ap50"] == shipped_metrics()[variant]["check"]["ap50"]
    dets = []
    for s in range(0, len(frames), 8):
        for ds in det.detect_batch(frames[s:s + 8]):
            dets.append(np.array([tuple(d) for d in ds], float).reshape(-1, 5))
    ap = average_precision(boxes, dets)
    expected = shipped_metrics()[variant]["check"]["ap50"]
    assert abs(ap - expected) <= CHECK_AP50_TOLERANCE, f"{variant}: AP50 {ap:.4f}, model card says {expected:.4f}"


def test_the_model_card_is_generated_from_the_shipped_records():
    from pymodel.cnn.pipeline import model_card

    recs = shipped_metrics()
    assert (WEIGHTS_DIR / "MODEL_CARD.md").read_text() == model_card([recs[v] for v in VARIANTS]), \
        "MODEL_CARD.md is written by pipeline.model_card from metrics.json; regenerate it, do not edit it"


def test_the_model_card_says_which_weights_repeat_on_any_cpu():
    from pymodel.cnn.pipeline import model_card

    card = model_card([shipped_metrics()[v] for v in VARIANTS])
    limits = card[card.index("## Limits"):]
    portable = [line for line in limits.splitlines() if "trained on the portable kernels" in line]
    native = [line for line in limits.splitlines() if "trained on the machine's own kernels" in line]
    for v in VARIANTS:
        kind = shipped_metrics()[v]["train"]["config"].get("kernels", "native")
        assert any(v in line for line in (portable if kind == "portable" else native)), (v, kind)
        assert not any(v in line for line in (native if kind == "portable" else portable)), (v, kind)
