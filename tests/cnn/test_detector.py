"""The inference API: input checks, determinism, coordinates of the 640 x 480 frame, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pymodel.cnn.detector import Detection, Detector, load_detector, save_weights
from pymodel.cnn.models import build_model
from pymodel.errors import InputError

VARIANT = "squeezenet_yolo"


@pytest.fixture(scope="module")
def det() -> Detector:
    torch.manual_seed(0)
    model = build_model(VARIANT)
    # a head that fires: raise the objectness bias so random weights give boxes above the floor
    model.head.bias.data[0] = 2.0
    return Detector(VARIANT, model)


@pytest.fixture(scope="module")
def frame() -> np.ndarray:
    return np.random.default_rng(1).integers(0, 256, (480, 640, 3), dtype=np.uint8)


@pytest.mark.parametrize(
    ("bad", "where"),
    [(np.zeros((480, 640), np.uint8), "frame.shape"),
     (np.zeros((480, 640, 4), np.uint8), "frame.shape"),
     (np.zeros((480, 640, 3), np.float32), "frame.dtype"),
     (np.zeros((480, 480, 3), np.uint8), "frame.shape"),  # 1:1, not the trained 4:3
     (np.zeros((9, 12, 3), np.uint8), "frame.shape"),
     ([[0, 0, 0]], "frame")],
)
def test_bad_input_clear_error(det, bad, where):
    with pytest.raises(InputError) as ei:
        det.detect(bad)
    assert ei.value.where == where
    assert str(ei.value).startswith("frame: " + where)


def test_deterministic_and_sorted(det, frame):
    a = det.detect(frame)
    b = det.detect(frame.copy())
    assert a == b, "same frame, same detections"
    assert len(a) > 0 and all(isinstance(d, Detection) for d in a)
    scores = [d.score for d in a]
    assert scores == sorted(scores, reverse=True)
    assert all(0 <= d.cx <= 640 and 0 <= d.cy <= 480 for d in a), "boxes are in 640 x 480 frame pixels"


def test_boxes_do_not_depend_on_the_callers_torch_thread_count(frame):
    # torch's reductions follow its thread count; the detector pins one thread (INFERENCE_THREADS)
    real = load_detector("googlenet_yolo")
    old = torch.get_num_threads()
    try:
        runs = []
        for threads in (1, 2, 3):
            torch.set_num_threads(threads)
            runs.append(real.detect(frame, min_score=0.0)[:20])
            assert torch.get_num_threads() == threads  # restored after the inference
    finally:
        torch.set_num_threads(old)
    assert len(runs[0]) > 5
    assert runs[1] == runs[0] and runs[2] == runs[0]


def test_frame_coordinates_scale(det, frame):
    """Boxes come back in the caller's pixels: an exact 2x upsample of the network-size frame gives the
    same network input (area filter) and boxes twice as large."""
    import cv2

    small = cv2.resize(frame, (256, 192), interpolation=cv2.INTER_AREA)
    d_small = det.detect(small)  # already at the network input: boxes in 256 x 192 pixels
    d_big = det.detect(np.kron(small, np.ones((2, 2, 1), np.uint8)))  # 512 x 384
    assert len(d_small) == len(d_big) > 0
    for a, b in zip(d_small, d_big, strict=True):
        assert b.cx == pytest.approx(2 * a.cx, rel=1e-3) and b.w == pytest.approx(2 * a.w, rel=1e-3)


def test_top1_threshold(det, frame):
    dets = det.detect(frame)
    best = dets[0]
    assert det.top1(frame, score_threshold=best.score - 1e-6) == best
    assert det.top1(frame, score_threshold=best.score) is None, "strictly above the threshold"
    assert det.top1(frame, score_threshold=1.0) is None


def test_batch_matches_single(det, frame):
    f2 = frame[::-1].copy()
    batch = det.detect_batch([frame, f2])
    assert batch[0] == det.detect(frame) and batch[1] == det.detect(f2)
    with pytest.raises(InputError, match="one size"):
        det.detect_batch([frame, frame[:240, :320]])


def test_checkpoint_round_trip_and_errors(tmp_path, det, frame):
    p = tmp_path / "w.pt"
    save_weights(p, VARIANT, det.model, {"note": "test"})
    again = load_detector(VARIANT, p)
    assert again.meta == {"note": "test"}
    assert again.detect(frame) == det.detect(frame)
    with pytest.raises(InputError, match="holds 'squeezenet_yolo'"):
        load_detector("googlenet_yolo", p)
    with pytest.raises(InputError, match="unknown variant"):
        load_detector("alexnet", p)
    with pytest.raises(InputError, match="not found"):
        load_detector(VARIANT, tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match="not a readable torch checkpoint"):
        load_detector(VARIANT, tmp_path / "junk.pt")


def test_checkpoint_trained_at_another_input_size_is_refused(tmp_path, det):
    p = tmp_path / "w.pt"
    save_weights(p, VARIANT, det.model, {"input_hw": [240, 320]})
    with pytest.raises(InputError, match=r"meta.input_hw.*trained at 240 x 320 \(H x W\), but squeezenet_yolo runs at 192 x 256"):
        load_detector(VARIANT, p)
    save_weights(p, VARIANT, det.model, {"input_hw": [192, 256]})
    assert load_detector(VARIANT, p).input_hw == (192, 256)


def test_checkpoint_carries_its_regression_radius(tmp_path, det):
    """The radius a checkpoint was trained with is the one its boxes are decoded with."""
    p = tmp_path / "w.pt"
    save_weights(p, VARIANT, det.model, {"train": {"config": {"reg_radius": 1}}})
    assert load_detector(VARIANT, p).model.reg_radius == 1
    save_weights(p, VARIANT, det.model, {})
    assert load_detector(VARIANT, p).model.reg_radius == 0, "a checkpoint from before the setting"
    save_weights(p, VARIANT, det.model, {"train": {"config": {"reg_radius": 3}}})
    with pytest.raises(InputError, match=r"meta.train.config.reg_radius.*must be 0 or 1, got 3"):
        load_detector(VARIANT, p)
