"""The diagnosis tool on a hand-made recording: a dense blob (the prey) on sparse background events."""

import numpy as np
import pytest

from pymodel.app import diagnose as D
from pymodel.config import FLOW_FRAC_BITS, SnnConfig
from pymodel.errors import InputError
from pymodel.snn import records as R

W, H, EPOCHS = 120, 80, 40
PREY = (60, 40)  # the blob's centre; its box is PREY +- 6 px


def _recording(cnn_xy=(60, 40), cnn_score=0.6, bad_score=0.2) -> D.Recording:
    """EPOCHS 1 ms epochs: every epoch a 12 x 12 block of 3 events per pixel at PREY (spikes in 1V
    and 1H), plus isolated background events (never above a threshold of 1); a CNN result every
    8 ms alternating between a good box at `cnn_xy` (score `cnn_score`) and a false alarm at the
    image corner (score `bad_score`)."""
    rng = np.random.default_rng(1)
    cfg = SnnConfig(width=W, height=H)
    ev_t, ev_x, ev_y = [], [], []
    for k in range(EPOCHS):
        for rep in range(3):
            yy, xx = np.mgrid[PREY[1] - 6 : PREY[1] + 6, PREY[0] - 6 : PREY[0] + 6]
            ev_t.append(np.full(xx.size, k * 1000 + 100 + rep * 200))
            ev_x.append(xx.ravel())
            ev_y.append(yy.ravel())
        bx, by = rng.integers(0, W, 30), rng.integers(0, H, 30)
        far = (np.abs(bx - PREY[0]) > 30) | (np.abs(by - PREY[1]) > 30)
        bx, by = bx[far], by[far]
        # spaced out so no line neuron gets two of them
        bx, by = bx[::3] // 13 * 13, by[::3] // 13 * 13
        ev_t.append(np.full(bx.size, k * 1000 + 900))
        ev_x.append(bx)
        ev_y.append(by)
    events = np.zeros(
        sum(a.size for a in ev_t), dtype=[("t", "<i8"), ("x", "<u2"), ("y", "<u2"), ("p", "u1")]
    )
    events["t"], events["x"], events["y"] = np.concatenate(ev_t), np.concatenate(ev_x), np.concatenate(ev_y)
    events["p"] = 1
    events = events[np.argsort(events["t"], kind="stable")]
    t_cnn = np.arange(500, EPOCHS * 1000, 8000)
    good = np.arange(t_cnn.size) % 2 == 0
    cx = np.where(good, cnn_xy[0], 5)
    cy = np.where(good, cnn_xy[1], 5)
    score = np.where(good, cnn_score, bad_score)
    cnn = R.cnn_records(t_cnn, cx, cy, np.full(t_cnn.size, 144), np.round(score * 65536).astype(int))
    rec = R.merge(R.event_records(events), cnn, R.tick_records([EPOCHS * 1000]))
    steps = np.arange(0, EPOCHS * 1000 + 1, 5000)
    box = np.tile([PREY[0] - 6, PREY[1] - 6, PREY[0] + 6, PREY[1] + 6], (steps.size, 1)).astype(float)
    return D.Recording(
        "synthetic",
        100,
        cfg,
        rec,
        np.zeros((0, H, W), np.uint8),
        steps,
        np.tile(PREY, (steps.size, 1)).astype(float),
        np.ones(steps.size, bool),
        box,
        np.arange(1, EPOCHS + 1) * 1000,
        np.tile([1.0, *PREY], (EPOCHS, 1)),
        {"events_in": 1},
    )


def test_save_and_load_round_trip(tmp_path):
    rec = _recording()
    D.save(rec, tmp_path / "r.npz")
    back = D.load(tmp_path / "r.npz")
    assert back.snn_cfg == rec.snn_cfg and back.scenario == "synthetic" and back.stats == rec.stats
    assert np.array_equal(back.records, rec.records) and np.array_equal(back.truth_box, rec.truth_box)


def test_analyze_finds_the_blob_and_attributes_phases():
    out = D.analyze(_recording(), calib_every=1)
    snn = out["snn"]
    assert snn["hit_rate"] == pytest.approx(1.0) and snn["sources"]["on_prey"] == pytest.approx(1.0)
    assert snn["err_px"]["p50"] < 10
    # every epoch has a CNN lock (the first result arrives in epoch 0) and an SNN position inside
    # the authors' 122 px gate even of the corner false alarm: the SNN sets every fused output
    phases = out["fused"]["phases"]
    assert set(phases) == {"snn_gated"} and phases["snn_gated"]["hit"] == 1.0
    cal = out["calibration"]
    assert cal["epochs_sampled"] == EPOCHS
    assert cal["theta_v"] == 1.0 and cal["theta_h"] == 1.0  # no ego-motion: the depth term alone
    assert cal["bg_v_p99"] <= 1.0 and cal["bg_spike_v"] == 0.0  # isolated background events never spike
    assert cal["prey_v_max"] == 15.0  # 3 events x 12 rows, saturated at the 4-bit counter's 15
    assert cal["epochs_prey_s2_exceeds_bg"] == 1.0
    assert cal["oracle_window_hit"] == 1.0 and cal["oracle_window_chance"] < 0.9  # the window is cut at the border


def test_oracle_window_follows_the_strongest_spikes_inside_the_window():
    cfg = SnnConfig()
    s2 = np.zeros((cfg.height, cfg.width), bool)
    s2[200:206, 300:306] = True  # 36 spikes on the prey at (303, 203)
    hit, chance = D.oracle_window_hit(cfg, s2, 303.0, 203.0)
    assert hit and chance == pytest.approx((10 / 20) ** 2)  # 10 of the 20 bin centres per axis are hits
    s2[150:160, 380:400] = True  # 200 background spikes about 85 px to the right, inside the window: they win
    assert not D.oracle_window_hit(cfg, s2, 303.0, 203.0)[0]
    s2[:, :] = False
    s2[0:20, 0:40] = True  # outside the window: ignored, nothing left to pick
    assert D.oracle_window_hit(cfg, s2, 303.0, 203.0) == (False, chance)


def test_prey_image_flow_against_the_ego_motion_flow():
    # the recording's prey is still and there is no IMU: no epoch where it outruns the (zero) ego flow
    out = D.analyze(_recording(), calib_every=0)
    assert out["prey_flow_h_px"] == 0.0 and out["f_h_px"] == 0.0 and out["prey_faster_than_ego"] == 0.0
    # 2 px per 1 ms epoch to the right, 0.5 px up; ego flow F_H 1 px, F_V 1 px in the second half only
    n = 10
    truth = np.stack([100 + 2.0 * np.arange(n), 50 - 0.5 * np.arange(n)], axis=1)
    one_px = 1 << FLOW_FRAC_BITS
    f_h = np.full(n, one_px)
    f_v = np.where(np.arange(n) >= 5, one_px, 0)
    flow = D.prey_image_flow(truth, np.ones(n, bool), f_v, f_h)
    assert flow["prey_flow_h_px"] == 2.0 and flow["prey_flow_v_px"] == 0.5
    assert flow["prey_faster_than_ego"] == 1.0  # 2 px > F_H in every epoch
    slow = D.prey_image_flow(truth / 4, np.ones(n, bool), f_v, f_h)  # 0.5 px, 0.125 px per epoch
    assert slow["prey_faster_than_ego"] == pytest.approx(4 / 9)  # only vertically, while F_V is 0
    in_view = np.arange(n) < 3  # pairs (0, 1), (1, 2) only
    assert D.prey_image_flow(truth / 4, in_view, f_v, f_h)["prey_faster_than_ego"] == 1.0
    assert np.isnan(D.prey_image_flow(truth, np.zeros(n, bool), f_v, f_h)["prey_flow_h_px"])


def test_false_alarms_pull_the_fused_output_unless_the_threshold_rejects_them():
    rec = _recording()
    base = {"gate_px_sq": 0, "confirm_count": 250}  # the SNN cannot replace the CNN's positions
    rows = D.sweep([rec], {"cnn_score_threshold": [0.15, 0.4]}, base)
    by_thr = {r["cnn_score_threshold"]: r for r in rows}
    # at 0.15 every second CNN result is the corner false alarm (8 ms of misses each time)
    assert by_thr[0.15]["fused"] < 0.7
    # at 0.4 it is rejected: the lock lapses and the fused output holds the good position
    assert by_thr[0.4]["fused"] > 0.95
    assert by_thr[0.4]["cnn_stream"] < by_thr[0.4]["fused"]  # the CNN stream alone is not held over
    table = D.mean_table(rows, ["cnn_score_threshold"])
    assert table[0]["cnn_score_threshold"] == 0.4


def test_cnn_scores_table_separates_good_and_false_boxes():
    rows = D.cnn_scores([_recording()])
    low = next(r for r in rows if r["score_lo"] == 0.15)
    high = next(r for r in rows if r["score_lo"] == 0.6)  # Q0.16 of 0.6 is 0.600006
    assert low["boxes"] == 2 and low["precision"] == 0.0  # results 1 and 3 of 5 are false alarms
    assert high["boxes"] == 3 and high["precision"] == 1.0
    assert low["recall_above_lo"] == 1.0


def test_parse_grid_types_and_errors():
    grid = D.parse_grid(["gate_px_sq=0,900", "binary_map=true,false", "polarity=on", "flow_margin=2"])
    assert grid == {
        "gate_px_sq": [0, 900],
        "binary_map": [True, False],
        "polarity": ["on"],
        "flow_margin": [2.0],
    }
    with pytest.raises(InputError, match="no_such_field"):
        D.parse_grid(["no_such_field=1"])
    with pytest.raises(InputError, match="int"):
        D.parse_grid(["gate_px_sq=abc"])


def test_analyze_set_overrides_are_checked(tmp_path, capsys):
    from pymodel.cli import main

    D.save(_recording(), tmp_path / "r.npz")
    assert main(["diagnose", "analyze", str(tmp_path / "r.npz"), "--set", "epoch_us=abc"]) == 2
    assert "--set: epoch_us=abc: values must be int" in capsys.readouterr().err
    assert main(["diagnose", "analyze", str(tmp_path / "r.npz"), "--set", "epoch_us=0"]) == 2
    assert "epoch_us" in capsys.readouterr().err
    assert main(["diagnose", "analyze", str(tmp_path / "r.npz"), "--calib-every", "0",
                 "--set", "epoch_us=2000"]) == 0
    assert '"epochs"' in capsys.readouterr().out
