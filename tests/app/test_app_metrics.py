import numpy as np

from pymodel.app.metrics import Track, held, hits, summarize


def test_hit_window_is_100px_centred_on_truth():
    truth = np.array([[100.0, 100.0]] * 5)
    tr = Track(np.array([1, 1, 1, 1, 0], bool), np.array([150.0, 151.0, 50.0, 100.0, 100.0]),
               np.array([150.0, 100.0, 49.0, 100.0, 100.0]))
    assert hits(tr, truth).tolist() == [True, False, False, True, False]


def test_summarize_counts_only_in_view_epochs():
    truth = np.array([[0.0, 0.0], [0.0, 0.0], [500.0, 500.0]])
    tr = Track(np.array([1, 0, 1], bool), np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]))
    s = summarize(tr, truth, np.array([True, True, False]))
    assert s["hit_rate"] == 0.5
    assert s["valid_rate"] == 0.5
    assert s["median_err_px"] == 10.0
    assert np.isnan(summarize(tr, truth, np.zeros(3, bool))["hit_rate"])


def test_chase_hit_rate_counts_out_of_view_epochs_as_misses():
    truth = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [500.0, 500.0]])
    # every output is on the truth, but in epochs 2 and 3 the prey is out of view: misses of the chase
    tr = Track(np.ones(4, bool), np.array([10.0, 0.0, 0.0, 500.0]), np.array([0.0, 0.0, 0.0, 500.0]))
    view = np.array([True, True, False, False])
    s = summarize(tr, truth, view)
    assert s["hit_rate"] == 1.0
    assert s["chase_hit_rate"] == 0.5
    none_in_view = summarize(tr, truth, np.zeros(4, bool))
    assert np.isnan(none_in_view["hit_rate"]) and none_in_view["chase_hit_rate"] == 0.0
    assert np.isnan(summarize(Track(np.zeros(0, bool), np.zeros(0), np.zeros(0)), np.zeros((0, 2)),
                              np.zeros(0, bool))["chase_hit_rate"])


def test_held_returns_latest_output_available_at_query_time():
    t_out = np.array([100, 300])
    tr = held(t_out, np.array([True, False]), np.array([5.0, 7.0]), np.array([6.0, 8.0]),
              np.array([50, 100, 299, 300, 1000]))
    assert tr.valid.tolist() == [False, True, True, False, False]
    assert tr.x.tolist() == [0.0, 5.0, 5.0, 0.0, 0.0]
    empty = held(np.zeros(0), np.zeros(0, bool), np.zeros(0), np.zeros(0), np.array([1, 2]))
    assert not empty.valid.any()
