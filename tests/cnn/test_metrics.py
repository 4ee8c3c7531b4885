"""AP50 and top-1 statistics on cases worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pymodel.cnn.metrics import (
    average_precision,
    by_frame_edge,
    by_prey_size,
    by_top1_score,
    reachable_recall,
    top1_stats,
)

GT = [np.array([[50.0, 50.0, 20.0, 20.0]]), np.array([[100.0, 80.0, 30.0, 30.0]]), np.zeros((0, 4))]


def test_perfect_detections_ap_one():
    dets = [np.array([[50, 50, 20, 20, 0.9]]), np.array([[100, 80, 30, 30, 0.8]]), np.zeros((0, 5))]
    assert average_precision(GT, dets) == pytest.approx(1.0)


def test_false_positive_ranked_first():
    # ranking FP (0.95), TP, TP: precision 1/2 at recall 1/2, 2/3 at recall 1; the envelope is 2/3 throughout
    dets = [np.array([[50, 50, 20, 20, 0.9]]), np.array([[100, 80, 30, 30, 0.8]]),
            np.array([[10, 10, 5, 5, 0.95]])]
    assert average_precision(GT, dets) == pytest.approx(2 / 3)


def test_duplicate_is_false_positive_and_low_iou_misses():
    dets = [np.array([[50, 50, 20, 20, 0.9], [51, 50, 20, 20, 0.85]]),
            np.array([[100, 80, 6, 6, 0.8]]), np.zeros((0, 5))]
    # TP, FP (duplicate), FP (IoU 0.04): recall reaches only 1/2 at precision 1
    assert average_precision(GT, dets) == pytest.approx(0.5)


def test_reachable_recall_is_the_share_of_prey_boxed_at_any_score():
    # the same ranking as above: only the first prey is boxed at IoU >= 0.5, whatever the scores
    dets = [np.array([[50, 50, 20, 20, 0.9], [51, 50, 20, 20, 0.85]]),
            np.array([[100, 80, 6, 6, 0.8]]), np.zeros((0, 5))]
    assert reachable_recall(GT, dets) == pytest.approx(0.5)
    assert reachable_recall(GT, dets, 0.03) == pytest.approx(1.0)  # the 6 x 6 box counts at IoU 0.04
    # a prey boxed only below a false alarm: AP falls, the reachable recall does not
    ranked = [np.array([[50, 50, 20, 20, 0.1]]), np.array([[100, 80, 30, 30, 0.2]]), np.array([[10, 10, 5, 5, 0.9]])]
    assert reachable_recall(GT, ranked) == 1.0 and average_precision(GT, ranked) < 1.0
    assert math.isnan(reachable_recall([np.zeros((0, 4))], [np.zeros((0, 5))]))


def test_no_detections_and_no_ground_truth():
    assert average_precision(GT, [np.zeros((0, 5))] * 3) == 0.0
    assert math.isnan(average_precision([np.zeros((0, 4))], [np.zeros((0, 5))]))


def test_top1_hit_miss_alarm():
    dets = [np.array([[55, 45, 4, 4, 0.5], [200, 200, 20, 20, 0.1]]),  # top-1 centre inside: hit
            np.array([[130, 80, 30, 30, 0.9]]),  # centre 30 px right, outside the box: not a hit
            np.array([[10, 10, 5, 5, 0.2]])]  # no prey, box above 0.15: false alarm
    st = top1_stats(GT, dets, 0.15)
    assert (st.hit_rate, st.miss_rate, st.false_alarm_rate) == (0.5, 0.0, 1.0)
    st = top1_stats(GT, dets, 0.6)
    assert (st.hit_rate, st.miss_rate, st.false_alarm_rate) == (0.0, 0.5, 0.0)
    assert (st.n_with_prey, st.n_without_prey) == (2, 1)


def test_by_prey_size_bins_frames_by_the_short_side_in_full_frame_pixels():
    # GT short sides 20 and 30 px; at px_scale 0.25 (a 4x larger input) they count as 5 and 7.5 px
    dets = [np.array([[50, 50, 20, 20, 0.9]]), np.array([[130, 80, 30, 30, 0.8]]), np.array([[9, 9, 5, 5, 0.99]])]
    rows = by_prey_size(GT, dets, 0.15, px_scale=0.25)
    assert [r["short_side_px"] for r in rows] == [[0.0, 6.0], [6.0, 15.0], [15.0, 40.0], [40.0, None]]
    assert [r["n_frames"] for r in rows] == [1, 1, 0, 0]  # the prey-free frame is in no bin
    assert rows[0]["ap50"] == pytest.approx(1.0) and rows[0]["hit_rate"] == 1.0
    assert rows[1]["ap50"] == 0.0 and rows[1]["hit_rate"] == 0.0  # 30 px off: IoU 0, centre outside
    assert math.isnan(rows[2]["ap50"]) and math.isnan(rows[3]["hit_rate"])
    assert [r["n_frames"] for r in by_prey_size(GT, dets, 0.15)] == [0, 0, 2, 0]  # 20 and 30 px


def test_by_prey_size_puts_a_box_on_a_bin_edge_in_the_bin_above_after_rescaling():
    # a 448 x 336 input (googlenet_yolo's until 2026-12-21): a 6 x 15 px box becomes 4.2 x 10.5, and 4.2 * 640 / 448 is 5.999...
    sx = 448 / 640
    gt = [np.array([[100 * sx, 100 * sx, 6 * sx, 15 * sx]])]
    rows = by_prey_size(gt, [np.zeros((0, 5))], 0.15, px_scale=640 / 448)
    assert [r["n_frames"] for r in rows] == [0, 1, 0, 0]


def test_by_frame_edge_keeps_a_box_on_the_margin_cut_after_rescaling():
    # 1 px from the left border in 640 x 480 pixels, seen at a 448 x 336 input: 0.7000000000000002 > 0.7
    sx = 448 / 640
    gt = [np.array([[(1 + 3 / 2) * sx, 100 * sx, 3 * sx, 10 * sx]])]
    rows = by_frame_edge(gt, [np.zeros((0, 5))], 0.15, (448, 336), margin_px=1.0 * sx)
    assert [r["n_frames"] for r in rows] == [1, 0]


def test_by_frame_edge_splits_prey_cut_by_the_border_from_prey_inside():
    # in a 120 x 100 frame, GT 0 (x 40..60) is inside, GT 1 (x 85..115) is within 5 px of the right edge
    dets = [np.array([[50, 50, 20, 20, 0.9]]), np.array([[100, 80, 8, 8, 0.8]]), np.zeros((0, 5))]
    rows = by_frame_edge(GT, dets, 0.15, frame_wh=(120.0, 100.0), margin_px=5.0)
    assert [(r["prey"], r["n_frames"]) for r in rows] == [("frame edge", 1), ("inside", 1)]
    assert rows[0]["ap50"] == 0.0 and rows[0]["hit_rate"] == 1.0  # centre inside the box, IoU 0.07
    assert rows[1]["ap50"] == pytest.approx(1.0) and rows[1]["hit_rate"] == 1.0
    # a 1 px margin: x 115 is 5 px from the edge, so both prey count as inside
    assert [r["n_frames"] for r in by_frame_edge(GT, dets, 0.15, (120.0, 100.0))] == [0, 2]


def test_by_top1_score_bins_the_top_box_and_counts_it_right_only_inside_a_true_box():
    dets = [np.array([[55, 45, 4, 4, 0.45], [200, 200, 20, 20, 0.9]]),  # top box (0.9) off the prey: wrong
            np.array([[100, 80, 30, 30, 0.45]]),  # right
            np.array([[10, 10, 5, 5, 1.0]])]  # no prey: wrong, in the last bin although its score is 1.0
    rows = by_top1_score(GT, dets, edges=(0.0, 0.4, 0.5, 1.0))
    assert [r["score"] for r in rows] == [[0.0, 0.4], [0.4, 0.5], [0.5, 1.0]]
    assert [r["n_frames"] for r in rows] == [0, 1, 2] and [r["n_with_prey"] for r in rows] == [0, 1, 1]
    assert math.isnan(rows[0]["precision"]) and rows[1]["precision"] == 1.0 and rows[2]["precision"] == 0.0
    assert sum(r["n_frames"] for r in by_top1_score(GT, [np.zeros((0, 5))] * 3)) == 0  # no box: no bin
