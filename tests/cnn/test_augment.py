"""Training crops keep boxes consistent with the pixels they cut out."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pymodel.cnn.train import TrainConfig, augment, crop_boxes, crop_offset, mine_false_alarms


def test_crop_boxes_shift_clip_and_drop():
    boxes = np.array([[50.0, 40.0, 20.0, 10.0],  # inside
                      [102.0, 40.0, 10.0, 10.0],  # centre inside, right part cut at 105
                      [10.0, 10.0, 4.0, 4.0]])  # centre outside: dropped
    got = crop_boxes(boxes, y0=20, x0=25, crop=(64, 80))
    np.testing.assert_allclose(got[0], [25, 20, 20, 10])
    # second box spans x 97..107 in the frame -> 72..82 in the crop, clipped to 72..80
    np.testing.assert_allclose(got[1], [76, 20, 8, 10])
    assert len(got) == 2


def test_crop_boxes_keep_cut_keeps_the_visible_part():
    boxes = np.array([[50.0, 40.0, 20.0, 10.0],  # inside
                      [20.0, 30.0, 16.0, 8.0],  # centre outside (x 12..28 -> -13..3): 3 px visible
                      [23.0, 30.0, 4.0, 4.0],  # x 21..25 -> -4..0: nothing visible, dropped
                      [10.0, 10.0, 4.0, 4.0]])  # wholly outside, dropped
    got = crop_boxes(boxes, y0=20, x0=25, crop=(64, 80), keep_cut=True)
    np.testing.assert_allclose(got, [[25, 20, 20, 10], [1.5, 10, 3, 8]])
    # without keep_cut the cut drone is dropped (its 3 visible pixels become background)
    assert len(crop_boxes(boxes, y0=20, x0=25, crop=(64, 80))) == 1


def test_object_crops_contain_the_drone():
    rng = np.random.default_rng(0)
    box = np.array([[300.0, 200.0, 12.0, 8.0]])
    for _ in range(200):
        y0, x0 = crop_offset((360, 480), (128, 160), box, rng, object_p=1.0)
        assert 0 <= y0 <= 360 - 128 and 0 <= x0 <= 480 - 160
        assert x0 + 4 <= 300 <= x0 + 160 - 4 and y0 + 4 <= 200 <= y0 + 128 - 4


def test_augment_flip_moves_box_with_pixels():
    img = np.full((1, 64, 80, 3), 100, np.uint8)
    img[0, 10:20, 5:15] = 0  # dark square centred at (10, 15)
    cfg = TrainConfig(flip_p=1.0, contrast=0.0, brightness=0.0, crop_hw=None)
    out, boxes = augment(img, [np.array([[10.0, 15.0, 10.0, 10.0]])], np.random.default_rng(0), cfg)
    cx, cy = boxes[0][0, :2]
    assert (cx, cy) == (70.0, 15.0)
    assert out[0, int(cy), int(cx)].max() == 0.0 and out[0, int(cy), 10].min() == 100.0


def test_whole_box_crops_hold_the_box():
    rng = np.random.default_rng(1)
    box = np.array([[300.0, 200.0, 60.0, 40.0]])
    for _ in range(200):
        y0, x0 = crop_offset((480, 640), (128, 160), box, rng, object_p=1.0, whole_box=True)
        assert x0 <= 270 and x0 + 160 >= 330 and y0 <= 180 and y0 + 128 >= 220


def test_scale_jitter_shrinks_pixels_and_boxes_alike():
    """A crop cut twice as large is downscaled to the crop size; its box shrinks by the same factor."""
    img = np.full((1, 480, 640, 3), 200, np.uint8)
    img[0, 200:280, 300:400] = 0  # dark 100 x 80 block, bigger than the crop allows at scale 1
    box = np.array([[350.0, 240.0, 100.0, 80.0]])
    cfg = TrainConfig(flip_p=0.0, contrast=0.0, brightness=0.0, crop_hw=(64, 80), object_crop_p=1.0,
                      whole_box=True, scale_p=0.0, scale_min=0.25)
    out, boxes = augment(img, [box], np.random.default_rng(0), cfg)
    assert out.shape == (1, 64, 80, 3)
    cx, cy, w, h = boxes[0][0]
    assert w <= 80 * 0.9 + 1 and h <= 64 * 0.9 + 1, "a box too large for the crop is shrunk to fit"
    assert w / 100 == pytest.approx(h / 80, rel=0.05)
    dark = out[0, :, :, 0] < 100
    ys, xs = np.nonzero(dark)
    assert abs(xs.mean() + 0.5 - cx) < 1.5 and abs(ys.mean() + 0.5 - cy) < 1.5
    assert abs(dark.sum() - w * h) < 0.1 * w * h, "the box covers the dark block, no more"


def test_hard_negative_crops_hold_the_mined_spot():
    rng = np.random.default_rng(2)
    spots = np.array([[600.0, 20.0], [100.0, 300.0]])
    seen = set()
    for _ in range(200):
        y0, x0 = crop_offset((480, 640), (128, 160), np.zeros((0, 4)), rng, object_p=0.7, spots=spots, spot_p=1.0)
        inside = [k for k, (sx, sy) in enumerate(spots) if x0 + 8 <= sx <= x0 + 152 and y0 + 8 <= sy <= y0 + 120]
        assert 0 <= y0 <= 480 - 128 and 0 <= x0 <= 640 - 160 and inside
        seen.update(inside)
    assert seen == {0, 1}


class _FixedHead(torch.nn.Module):
    """A 'network' whose head map has two confident peaks: at cell (4, 2) and at cell (10, 6)."""

    reg_radius = 0  # what decoding reads off a network of build_model

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = torch.full((x.shape[0], 5, x.shape[2] // 8, x.shape[3] // 8), -10.0)
        out[:, 3:5] = 0.0  # 8 x 8 px boxes
        out[:, 0, 2, 4] = 4.0
        out[:, 0, 6, 10] = 3.0
        out[:, 1:3, 2, 4] = out[:, 1:3, 6, 10] = 0.0  # centre at the cell's middle
        return out


def test_mining_keeps_the_confident_boxes_that_hit_no_drone():
    imgs = np.zeros((2, 64, 128, 3), np.uint8)
    boxes = [np.zeros((0, 4)), np.array([[36.0, 20.0, 8.0, 8.0]])]  # frame 1: a drone on the first peak
    spots = mine_false_alarms(_FixedHead(), imgs, boxes, TrainConfig(mine_per_frame=3, mine_min_score=0.05))
    np.testing.assert_allclose(spots[0], [[36.0, 20.0], [84.0, 52.0]])  # both peaks, best first
    np.testing.assert_allclose(spots[1], [[84.0, 52.0]])  # the drone's peak is not a false alarm
    assert mine_false_alarms(_FixedHead(), imgs, boxes, TrainConfig(mine_per_frame=1))[0].shape == (1, 2)
