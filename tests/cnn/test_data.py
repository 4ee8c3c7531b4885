"""The COCO reader: boxes converted and clipped, bad files named with field and problem."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from pymodel.cnn.data import load_frames, read_coco, scale_boxes
from pymodel.errors import InputError


def write_set(root, anns, size=(64, 48), n=2, images=None):
    (root / "images").mkdir(parents=True, exist_ok=True)
    ims = images if images is not None else [
        {"id": k, "file_name": f"images/{k:06d}.png", "width": size[0], "height": size[1]} for k in range(n)]
    for k in range(n):
        img = np.zeros((size[1], size[0], 3), np.uint8)
        img[..., 0] = 200  # red in RGB -> stored as BGR by cv2
        cv2.imwrite(str(root / "images" / f"{k:06d}.png"), img[..., ::-1])
    doc = {"images": ims, "annotations": anns, "categories": [{"id": 1, "name": "drone"}]}
    (root / "annotations.json").write_text(json.dumps(doc))
    return root


def test_read_and_clip(tmp_path):
    anns = [{"id": 1, "image_id": 0, "category_id": 1, "bbox": [10, 4, 20, 10]},
            {"id": 2, "image_id": 0, "category_id": 1, "bbox": [-10, 40, 20, 20]},  # clipped
            {"id": 3, "image_id": 1, "category_id": 1, "bbox": [70, 10, 5, 5]},  # fully outside
            {"id": 4, "image_id": 1, "category_id": 2, "bbox": [1, 1, 5, 5]}]  # not a drone
    ds = read_coco(write_set(tmp_path, anns))
    assert (ds.width, ds.height, len(ds)) == (64, 48, 2)
    np.testing.assert_allclose(ds.boxes[0], [[20, 9, 20, 10], [5, 44, 10, 8]])
    assert ds.boxes[1].shape == (0, 4)
    assert ds.dropped == {"other_category": 1, "empty_after_clip": 1, "clipped": 1}
    frames = load_frames(ds, (24, 32))
    assert frames.shape == (2, 24, 32, 3) and frames.dtype == np.uint8
    assert frames[0, 0, 0].tolist() == [200, 0, 0], "frames come back as RGB"
    np.testing.assert_allclose(scale_boxes(ds.boxes, 0.5, 0.5)[0][0], [10, 4.5, 10, 5])


@pytest.mark.parametrize(
    ("anns", "where"),
    [([{"image_id": 0, "bbox": [1, 2, 3]}], "annotations[0].bbox"),
     ([{"image_id": 7, "bbox": [1, 2, 3, 4]}], "annotations[0].image_id"),
     ([{"image_id": 0, "bbox": [1, 2, -3, 4]}], "annotations[0].bbox"),
     ([{"bbox": [1, 2, 3, 4]}], "annotations[0]")],
)
def test_bad_annotations_named(tmp_path, anns, where):
    with pytest.raises(InputError) as ei:
        read_coco(write_set(tmp_path, anns))
    assert ei.value.where == where and "annotations.json" in ei.value.source


def test_missing_and_mixed_sizes(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_coco(tmp_path / "nothing")
    ims = [{"id": 0, "file_name": "images/000000.png", "width": 64, "height": 48},
           {"id": 1, "file_name": "images/000001.png", "width": 32, "height": 48}]
    with pytest.raises(InputError, match="several sizes"):
        read_coco(write_set(tmp_path, [], images=ims))


def test_image_size_mismatch(tmp_path):
    ims = [{"id": k, "file_name": f"images/{k:06d}.png", "width": 80, "height": 60} for k in range(2)]
    ds = read_coco(write_set(tmp_path, [], images=ims))  # files are 64 x 48
    with pytest.raises(InputError, match="annotations say 80 x 60"):
        load_frames(ds)


def test_ensure_generated_reuses_a_set_and_is_quiet_when_asked(tmp_path, capfd):
    from pymodel.cnn.data import MANIFEST, ensure_generated

    out = ensure_generated(tmp_path / "set", 2, seed=1, width=48, height=36, scenarios="hall", progress=False)
    assert "export" not in capfd.readouterr().err  # `cnn train-all --quiet` shows no export bar
    assert len(read_coco(out)) == 2
    stamp = (out / MANIFEST).stat().st_mtime_ns
    assert ensure_generated(out, 2, seed=1, width=48, height=36, scenarios="hall", progress=False) == out
    assert (out / MANIFEST).stat().st_mtime_ns == stamp  # same parameters: not generated again
