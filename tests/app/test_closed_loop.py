"""A short closed-loop chase end to end (small frames), and its RTL replay."""

import dataclasses

import numpy as np
import pytest

from pymodel.app.closed_loop import ChaseSettings, run_chase
from pymodel.app.presets import PRESETS, preset_overrides
from pymodel.app.report import evaluate
from pymodel.app.rtl_check import check_against_rtl, cut_stream
from pymodel.cnn.detector import Detection, Detector
from pymodel.config import RecordKind
from pymodel.snn.event_model import EventModel

# the preset `make sim` runs (its gate, score threshold, confirm count and hold are not the defaults)
SETTINGS = ChaseSettings(width=160, height=120, duration_s=0.3, progress=False, cnn_latency_ms=4.0,
                         snn_overrides=preset_overrides("chase"))


@pytest.fixture(scope="module")
def chase():
    from pymodel.cnn import load_detector
    from pymodel.sim import load_scenario

    detector = load_detector(SETTINGS.cnn_variant)
    return run_chase(load_scenario("default"), 0, SETTINGS, detector), detector


@pytest.fixture(scope="module")
def tracked(chase):
    """The same chase with the track pursuit, at 320 x 240: at 160 x 120 the 8 m prey is about 4 px
    wide, and googlenet_yolo (trained at 640 x 480) scores it below the track's 0.4 acquisition score
    in most frames."""
    from pymodel.app.pursuit import PURSUITS
    from pymodel.sim import load_scenario

    _, detector = chase
    return run_chase(load_scenario("default"), 0,
                     dataclasses.replace(SETTINGS, width=320, height=240, **PURSUITS["track"]), detector)


@pytest.fixture(scope="module")
def tracked_eval(chase, tracked):
    """evaluate() of the tracked chase: (metrics, tracks)."""
    return evaluate(tracked, chase[1])


def test_stream_is_complete_and_ordered(chase):
    log, _ = chase
    rec = log.records
    assert np.all(np.diff(rec["t"].astype(np.int64)) >= 0)
    kinds = np.bincount(rec["kind"], minlength=6)
    assert kinds[RecordKind.EVENT] > 1000  # the emulator sees the moving scene
    assert 290 <= kinds[RecordKind.IMU] <= 300  # 1 kHz over 0.3 s
    assert kinds[RecordKind.DEPTH] == len(log.depth_maps) >= 9  # the 30 Hz depth camera
    n = len(log.result.epochs)  # 1 ms epochs, each step closed by its TICK, + the last partial one
    assert n in (300, 301) and log.result.epochs["epoch"].tolist() == list(range(n))
    assert log.stats["open_epoch_layer1_events"] == 0  # nothing left unreported


def test_cnn_runs_on_request_and_its_result_arrives_after_the_latency(chase):
    log, _ = chase
    ep = log.result.epochs
    assert ep["cnn_request"][0] == 1  # the periodic request at epoch 0
    assert log.cnn_calls and log.cnn_calls[0].t_request_us == int(ep["t_end"][0])
    for call in log.cnn_calls:
        assert call.t_result_us - call.t_request_us == 4000
    applied = np.nonzero(ep["cnn_applied"])[0]
    # results due after the last simulation step never enter the stream (the chase is over)
    arrived = [c.t_result_us for c in log.cnn_calls if c.t_result_us <= int(log.step_t_us[-1])]
    assert len(applied) == len(arrived)
    # a result is applied at the end of the epoch that contains its arrival time
    assert [int(ep["t_end"][i]) for i in applied] == [(t // 1000 + 1) * 1000 for t in arrived]


def test_loop_results_equal_a_replay_of_the_recorded_stream(chase):
    log, _ = chase
    replay = EventModel(log.snn_cfg).feed(log.records, log.depth_maps)
    assert np.array_equal(replay.epochs, log.result.epochs)
    assert np.array_equal(replay.hist_rows, log.result.hist_rows)


def test_deterministic_by_seed(chase):
    from pymodel.sim import load_scenario

    log, detector = chase
    again = run_chase(load_scenario("default"), 0, SETTINGS, detector)
    assert np.array_equal(again.records, log.records)
    assert np.array_equal(again.result.epochs, log.result.epochs)


def test_metrics_cover_every_method(chase):
    log, detector = chase
    metrics, tracks = evaluate(log, detector)
    n = len(log.result.epochs)
    assert metrics["epochs"] == n and metrics["outputs_per_s"] == pytest.approx(1000, rel=0.01)
    _, in_view = log.epoch_truth()
    for name in ("snn", "cnn", "fused", "vibe", "authors"):
        assert 0.0 <= metrics[f"{name}_hit_rate"] <= 1.0
        # the chase rate is the in-view rate scaled by the epochs' in-view share
        assert metrics[f"{name}_chase_hit_rate"] == pytest.approx(metrics[f"{name}_hit_rate"] * in_view.mean())
        assert len(tracks[name].valid) == n


def test_short_rtl_replay_is_bit_exact(chase, tmp_path):
    log, _ = chase
    res = check_against_rtl(log, tmp_path / "vectors", n_epochs=6, sim="icarus")
    assert res["golden_cut_consistent"]
    assert res["rtl_status"] == "ran", res
    assert res["rtl_bit_exact"] is True, res.get("rtl_first_mismatch")
    assert res["rtl_epochs_compared"] == 6
    # the RTL was built for the run's config (the preset's gate), not for the defaults
    from pymodel.snn.vectors import read_vectors
    from verif.common.cocotb_run import BUILD, cfg_tag
    from verif.replay import REPLAY_BLOCK

    assert log.snn_cfg.gate_px_sq == PRESETS["chase"]["gate_px_sq"] != 15000
    assert read_vectors(tmp_path / "vectors").config == log.snn_cfg
    include = (BUILD / REPLAY_BLOCK / cfg_tag(log.snn_cfg) / "include" / "snn_config.vh").read_text()
    assert f"localparam integer GATE_PX_SQ = {log.snn_cfg.gate_px_sq};" in include


def test_held_positions_steer_by_the_turn_since_their_image(chase):
    from pymodel.cnn import load_detector
    from pymodel.sim import load_scenario

    log, _ = chase
    off = run_chase(load_scenario("default"), 0, dataclasses.replace(SETTINGS, turn_compensation=False),
                    load_detector(SETTINGS.cnn_variant))
    # same start, same first command; the compensation changes the commands once a position is held
    assert np.array_equal(off.commands[:1], log.commands[:1])
    assert not np.array_equal(off.commands, log.commands)


def test_cut_stream_closes_the_last_epoch():
    from pymodel.snn import records as R

    rec = R.merge(R.tick_records([500, 2500, 4200]))
    cut = cut_stream(rec, 1000, 3)
    assert cut["t"].tolist() == [500, 2500, 3000]


def test_cruise_speed_caps_the_pursuit_speed(chase):
    log, detector = chase
    from pymodel.sim import load_scenario

    assert log.commands[:, 0].max() > 2.0  # the default cruise speed (5 m/s) toward the small far box
    slow = run_chase(load_scenario("default"), 0, dataclasses.replace(SETTINGS, cruise_speed_mps=2.0), detector)
    assert slow.commands[:, 0].max() <= 2.0 + 1e-9


def test_the_track_pursuit_steers_by_the_target_track_and_slews_its_speed(chase, tracked):
    log, _ = chase
    assert log.stats["track"]["acquisitions"] == 0  # ChaseSettings' defaults: the authors' pursuit, no track
    assert tracked.stats["track"]["acquisitions"] >= 1 and tracked.stats["track"]["accepted"] > 0
    # the authors' law steps to ~5 m/s toward the small far box at once; the track pursuit's set-point
    # moves at most 4 m/s^2 x 5 ms per 200 Hz step
    assert log.commands[:, 0].max() > 4.0
    assert tracked.commands[:, 0].max() > 0 and np.abs(np.diff(tracked.commands[:, 0])).max() <= 4.0 / 200 + 1e-9


def test_the_report_scores_the_target_track_as_a_method(chase, tracked, tracked_eval):
    log, detector = chase
    assert log.track_xy.shape == (len(log.step_t_us), 2) and np.isnan(log.track_xy).all()  # no track
    assert "track_hit_rate" not in evaluate(log, detector)[0]
    metrics, tracks = tracked_eval
    held = np.isfinite(tracked.track_xy[:, 0])
    assert held.any() and not held[0]  # no track before the first step
    t_end = tracked.result.epochs["t_end"]
    last_step = np.searchsorted(tracked.step_t_us, t_end, side="right") - 1
    tr = tracks["track"]
    np.testing.assert_array_equal(tr.valid, held[last_step])  # each epoch end sees the track of its step
    np.testing.assert_array_equal(tr.x[tr.valid], tracked.track_xy[last_step[tr.valid], 0])
    _, in_view = tracked.epoch_truth()
    assert metrics["track_valid_rate"] == pytest.approx(tr.valid[in_view].mean())
    assert 0.0 < metrics["track_hit_rate"] <= metrics["track_valid_rate"]


class WithFalseAlarm:
    """The real detector plus a steady false alarm in the top-left corner, scored above every real
    box, in every frame after the first `after` (so a track can start on the prey before it)."""

    def __init__(self, detector, after: int):
        self.detector, self.after, self.frames = detector, after, 0
        self.variant, self.min_score = detector.variant, detector.min_score

    def detect(self, frame, min_score=None):
        self.frames += 1
        boxes = self.detector.detect(frame, min_score)
        return [Detection(20.0, 20.0, 10.0, 10.0, 0.99)] + boxes if self.frames > self.after else boxes

    boxes_above = Detector.boxes_above  # the real threshold rule, applied to the boxes of `detect`


def test_the_target_track_sends_the_fusion_its_box_not_a_higher_false_alarm(chase):
    from pymodel.app.closed_loop import top_box_records
    from pymodel.app.pursuit import PURSUITS
    from pymodel.sim import load_scenario

    log, detector = chase
    # the authors' pursuit has no track: every CNN record is the detector's top box
    assert log.stats["track"]["cnn_picks"] == 0 and np.array_equal(top_box_records(log), log.records)
    fake = WithFalseAlarm(detector, after=4)
    # the preset's 30 px fusion gate is set for 640 x 480; at 320 x 240 it spans twice the angle, and
    # an SNN position 29 px off the prey passed it and, as a fix in the track's gate, walked the
    # track off the prey (HN8 weights, 2026-12-24). Scaled to this frame, the gate is 15 px.
    scaled = tuple(sorted({**dict(SETTINGS.snn_overrides), "gate_px_sq": 15 ** 2}.items()))
    settings = dataclasses.replace(SETTINGS, width=320, height=240, duration_s=0.5, snn_overrides=scaled,
                                   **PURSUITS["track"])
    tracked = run_chase(load_scenario("default"), 0, settings, fake)
    assert fake.frames > 8 and tracked.stats["track"]["acquisitions"] == 1
    assert tracked.stats["track"]["switches"] == 0 and tracked.stats["track"]["cnn_picks"] > 0
    cnn = tracked.records["kind"] == RecordKind.CNN
    t = tracked.records["t"][cnn].astype(float)
    sent, top = tracked.records["lanes"][cnn, :2], top_box_records(tracked)["lanes"][cnn, :2]
    prey = np.stack([np.interp(t, tracked.step_t_us, tracked.truth_xy[:, i]) for i in (0, 1)], axis=1)
    alarm = np.all(top == (20, 20), axis=1)
    assert alarm.sum() > 10, "the false alarm is the top box of the later frames"
    assert np.all(np.hypot(*(sent - prey).T) < 12), "the fusion received the prey's box every time"
    assert np.array_equal(sent[~alarm], top[~alarm])
    # and the fused output stayed on the prey
    ep = tracked.result.epochs
    fused_xy = np.stack([ep["fused_x"], ep["fused_y"]], axis=1)[ep["fused_valid"].astype(bool)]
    assert fused_xy.size and not np.any(np.all(np.abs(fused_xy - 20) < 3, axis=1))


class NearThenGone:
    """A strong box of a target 2 m away at column `x` of a 320 x 240 frame in the first `frames`
    frames, then none: a near target that leaves the view (or, centred, one that vanishes)."""

    def __init__(self, detector, x: float, frames: int):
        self.x, self.frames, self.calls = x, frames, 0
        self.variant, self.min_score = detector.variant, detector.min_score

    def detect(self, frame, min_score=None):
        self.calls += 1
        side = 0.15 ** 0.5 * (160 / np.tan(np.radians(40))) / 2.0  # the box of a prey 2 m away
        return [Detection(self.x, 120.0, side, side, 0.9)] if self.calls <= self.frames else []

    boxes_above = Detector.boxes_above


def test_a_near_target_leaving_at_the_side_turns_the_track_pursuit_after_it(chase):
    from pymodel.app.pass_turn import PassGains
    from pymodel.app.pursuit import PURSUITS, PursuitGains
    from pymodel.sim import load_scenario

    _, detector = chase
    # a 1 px^2 gate: no SNN position wins over the box inside the CNN's lock, so every new result
    # reaches the track as a CNN fix (the scene's events lie about the fake box)
    snn = tuple({**dict(SETTINGS.snn_overrides), "gate_px_sq": 1}.items())
    settings = dataclasses.replace(SETTINGS, width=320, height=240, duration_s=0.6, snn_overrides=snn,
                                   **PURSUITS["track"])
    right = run_chase(load_scenario("default"), 0, settings, NearThenGone(detector, 290.0, 6))
    assert right.stats["track"]["acquisitions"] == 1 and right.stats["track"]["pass_turns"] == 1
    assert right.stats["track"]["losses"] == 1, "the pass drops the track"
    yaw = right.commands[:, 1]
    turning = np.flatnonzero(yaw == -PursuitGains().pass_yaw_rps)  # right, at once, at 2 rad/s
    assert turning.size > 20 and np.all(np.diff(turning) == 1), "one turn, held"
    t_turn = right.step_t_us[turning[0]] / 1e6
    last_box = max(c.t_result_us for c in right.cnn_calls if c.detection is not None) / 1e6
    assert 0 < t_turn - last_box <= PassGains().exit_s + 0.05, "it starts once the near exit is 0.2 s old"
    centred = run_chase(load_scenario("default"), 0, settings, NearThenGone(detector, 160.0, 6))
    assert centred.stats["track"]["pass_turns"] == 0, "a near target that vanishes in the middle did not pass"
    authors = run_chase(load_scenario("default"), 0, dataclasses.replace(settings, pass_range_m=0.0),
                        NearThenGone(detector, 290.0, 6))
    assert authors.stats["track"]["pass_turns"] == 0 and not np.any(authors.commands[:, 1] == -2.0), "0: off"


def test_the_video_draws_every_output_and_the_track(tracked, tracked_eval, tmp_path):
    import cv2

    from pymodel.app.report import write_video

    _, tracks = tracked_eval
    path = write_video(tmp_path / "chase.mp4", tracked, tracks)
    cap, frames = cv2.VideoCapture(str(path)), []
    while (got := cap.read())[0]:
        frames.append(got[1][..., ::-1])  # BGR -> RGB
    assert len(frames) == len(tracked.video) > 0
    assert frames[0].shape[:2] == tracked.video[0][1].shape[:2]
    # the track's red ring lies at its fix on a frame where the track is held (H.264 blurs the colour)
    t_end = tracked.result.epochs["t_end"]
    shown = [(i, int(np.searchsorted(t_end, t, side="right") - 1)) for i, (t, _) in enumerate(tracked.video)]
    i, e = next((i, e) for i, e in shown if e >= 0 and tracks["track"].valid[e])
    x, y = int(tracks["track"].x[e] / 2), int(tracks["track"].y[e] / 2)
    ring = frames[i][max(y - 6, 0):y + 7, max(x - 6, 0):x + 7].astype(int)
    assert ((ring[..., 0] - ring[..., 1] > 80) & (ring[..., 0] - ring[..., 2] > 80)).any()
