"""Encoding and decoding must be inverse; IoU and NMS on hand-checked cases."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pymodel.cnn.boxes import decode, detection_loss, encode_targets, giou_loss, iou_cxcywh, nms


def _logit(p: torch.Tensor) -> torch.Tensor:
    return torch.log(p / (1 - p))


def head_from_targets(heat, reg, mask) -> torch.Tensor:
    """The head output a perfect network would produce for these targets."""
    out = torch.zeros(heat.shape[0], 5, *heat.shape[2:])
    out[:, 0] = _logit(heat[:, 0].clamp(1e-3, 1 - 1e-3)) * 1.0
    out[:, 0] = torch.where(mask[:, 0] > 0, torch.full_like(out[:, 0], 6.0), out[:, 0] - 2.0)
    out[:, 1:3] = _logit(reg[:, 0:2].clamp(1e-4, 1 - 1e-4))
    out[:, 3:5] = reg[:, 2:4]
    return out


def test_encode_decode_round_trip():
    boxes = [np.array([[37.3, 21.9, 12.0, 9.0], [150.2, 90.6, 40.0, 30.0]]), np.zeros((0, 4))]
    heat, reg, mask = encode_targets(boxes, (24, 32), 8)
    assert mask[0].sum() == 2 and mask[1].sum() == 0, "one regression cell per box, none for an empty frame"
    assert heat[1].max() == 0, "a frame without the prey has an all-zero heat map"
    dets = decode(head_from_targets(heat, reg, mask), 8, min_score=0.5)
    assert len(dets[1]) == 0
    got = dets[0][np.argsort(dets[0][:, 0])]
    np.testing.assert_allclose(got[:, :4], boxes[0], atol=2e-2)


def test_radius_one_learns_the_box_at_the_3x3_cells_and_decodes_it_from_any():
    """With reg_radius 1 each of the 3 x 3 cells around the centre cell holds the box's target: a
    score peak on a neighbour (as for a drone cut by the frame edge) decodes the true box."""
    box = np.array([[37.3, 21.9, 12.0, 9.0]])
    heat, reg, mask = encode_targets([box], (24, 32), 8, reg_radius=1)
    assert mask.sum() == 9 and heat.eq(1.0).sum() == 1, "nine regression cells, one positive"
    assert float(reg[:, :2][mask.expand(-1, 2, -1, -1) > 0].min()) > 0.0 and float(reg[:, :2].max()) < 1.0
    head = head_from_targets(heat, reg, mask)
    for dj, di in [(0, 0), (-1, 1), (1, -1), (0, 1)]:
        out = head.clone()
        out[:, 0] = -8.0
        out[0, 0, 2 + dj, 4 + di] = 6.0  # the centre cell is (4, 2)
        d = decode(out, 8, min_score=0.5, reg_radius=1)[0]
        np.testing.assert_allclose(d[0, :4], box[0], atol=2e-2, err_msg=f"peak at offset {(di, dj)}")
    wrong = decode(out, 8, min_score=0.5, reg_radius=0)[0]
    assert abs(wrong[0, 0] - box[0, 0]) > 4, "decoding with the other radius misplaces the box"
    lg, _ = detection_loss(head, heat, reg, mask, giou_weight=1.0, reg_radius=1)
    assert float(giou_loss(head, reg, mask, reg_radius=1)) == pytest.approx(0.0, abs=1e-2)
    shifted = head.clone()
    shifted[:, 1] += 1.0
    lb, _ = detection_loss(shifted, heat, reg, mask, giou_weight=1.0, reg_radius=1)
    assert float(lg) < float(lb)


def test_radius_one_near_the_grid_edge_and_between_two_boxes():
    """Cells off the grid are skipped; a cell between two boxes learns the one whose centre cell it
    is, else the one with the nearer centre."""
    heat, reg, mask = encode_targets([np.array([[3.0, 3.0, 6.0, 6.0]])], (6, 8), 8, reg_radius=1)
    assert mask.sum() == 4, "the centre cell (0, 0) has three neighbours on the grid"
    a, b = np.array([10.0, 12.0, 8.0, 8.0]), np.array([27.0, 12.0, 8.0, 8.0])  # centre cells (1, 1), (3, 1)
    heat, reg, mask = encode_targets([np.stack([a, b])], (6, 8), 8, reg_radius=1)
    assert mask[0, 0, 1, 2] == 1
    np.testing.assert_allclose(float(reg[0, 0, 1, 2]) * 3 - 1, 27.0 / 8 - 2, atol=1e-6)  # b is nearer
    heat, reg, mask = encode_targets([np.stack([b, a])], (6, 8), 8, reg_radius=1)
    np.testing.assert_allclose(float(reg[0, 0, 1, 2]) * 3 - 1, 27.0 / 8 - 2, atol=1e-6, err_msg="order does not matter")
    np.testing.assert_allclose(float(reg[0, 0, 1, 1]) * 3 - 1, 10.0 / 8 - 1, atol=1e-6, err_msg="a keeps its centre cell")


def test_decode_sorted_and_floor():
    out = torch.full((1, 5, 6, 8), -8.0)
    out[0, 0, 1, 1] = 2.0  # score 0.88
    out[0, 0, 4, 6] = 0.0  # score 0.5
    out[0, 1:5] = 0.0  # offsets at the cell centre, boxes 8 x 8: no overlap between the two peaks
    d = decode(out, 8, min_score=0.1)[0]
    assert d.shape == (2, 5)
    assert d[0, 4] > d[1, 4], "rows sorted by descending score"
    np.testing.assert_allclose(d[0, :2], [1.5 * 8, 1.5 * 8])
    assert len(decode(out, 8, min_score=0.6)[0]) == 1, "min_score removes the weaker peak"


def test_iou_values():
    a = np.array([[10, 10, 10, 10]])
    assert iou_cxcywh(a, a)[0, 0] == pytest.approx(1.0)
    assert iou_cxcywh(a, np.array([[15, 10, 10, 10]]))[0, 0] == pytest.approx(50 / 150)
    assert iou_cxcywh(a, np.array([[100, 10, 10, 10]]))[0, 0] == 0.0


def test_nms_suppresses_overlap_keeps_separate():
    det = np.array([[10, 10, 10, 10, 0.9], [11, 10, 10, 10, 0.8], [50, 50, 10, 10, 0.7]], float)
    kept = nms(det, 0.5)
    np.testing.assert_array_equal(kept[:, 4], [0.9, 0.7])


def test_loss_lower_for_the_right_answer():
    boxes = [np.array([[60.0, 40.0, 20.0, 16.0]])]
    heat, reg, mask = encode_targets(boxes, (12, 16), 8)
    good = head_from_targets(heat, reg, mask)
    bad = good.clone()
    bad[:, 3:5] += 1.0
    lg, _ = detection_loss(good, heat, reg, mask)
    lb, _ = detection_loss(bad, heat, reg, mask)
    assert float(lg) < float(lb)


def test_giou_term_matches_box_iou():
    """The GIoU term is 1 - IoU for overlapping boxes (hull = union when one box holds the other)."""
    boxes = [np.array([[60.0, 40.0, 16.0, 16.0]])]
    heat, reg, mask = encode_targets(boxes, (12, 16), 8)
    good = head_from_targets(heat, reg, mask)
    assert float(giou_loss(good, reg, mask)) == pytest.approx(0.0, abs=1e-3)
    half = good.clone()
    half[:, 3:5] -= float(np.log(2.0))  # a box of half the width and height, same centre: IoU 1/4
    assert float(giou_loss(half, reg, mask)) == pytest.approx(0.75, abs=1e-3)
    _, parts = detection_loss(half, heat, reg, mask, giou_weight=1.0)
    assert parts["giou"] == pytest.approx(0.75, abs=1e-3)
    empty = encode_targets([np.zeros((0, 4))], (12, 16), 8)
    assert float(giou_loss(good, empty[1], empty[2])) == 0.0, "no box, no GIoU term"
