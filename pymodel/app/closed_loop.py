"""The closed loop, per simulation step: simulator -> event emulator -> SNN golden model -> fusion ->
pursuit controller -> predator commands.

The SNN is fed the merged record stream of docs/fixed_point.md: the emulated events, the 1 kHz IMU
samples (raw int16: gyro z is yaw, gyro y is pitch), the flight controller's forward speed, the
depth camera's maps (DEPTH markers), the CNN results and a timer TICK at the end of every step so
each step's epochs close on time. The CNN runs on the frame camera's latest frame whenever the
fusion asks for it (confirm on demand or periodically) and is idle; its result enters the stream
after the CNN's latency (the FPGA estimate of pymodel.cnn.latency unless set). The result is the
detector's top box, or, with the track pursuit, `target_track.fusion_box`: the running track's
pick among the frame's boxes (down to its `gate_score`, so the fusion's threshold is lowered to
that), else the top box above the preset's threshold, else no box. Everything the SNN saw is
kept, so the RTL can replay exactly the same stream.
"""

from __future__ import annotations

import bisect
import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from tqdm import tqdm

from pymodel.app import pass_turn
from pymodel.app.baselines import CNN_ONLY_SCORE_THRESHOLD
from pymodel.app.pursuit import PursuitGains, PursuitState, pursuit_command
from pymodel.app.target_track import (
    Fix,
    TrackGains,
    TrackState,
    fusion_box,
    track_other_box,
    track_step,
)
from pymodel.config import SCORE_BITS, Phase, RecordKind, SnnConfig
from pymodel.snn import records as R
from pymodel.snn.event_model import EventModel
from pymodel.snn.pipeline import SnnResult, concat_results
from pymodel.snn.thresholds import depth_to_code

# the paper's design-space study found the GoogLeNet-backbone detector best when fused
DEFAULT_CNN_VARIANT = "googlenet_yolo"
FRESH_PHASES = (Phase.CNN, Phase.SNN_CONFIRMED, Phase.SNN_GATED)  # epochs with a new position


@dataclass(frozen=True)
class ChaseSettings:
    width: int = 640
    height: int = 480
    epoch_us: int = 1000
    cnn_variant: str = DEFAULT_CNN_VARIANT
    cnn_latency_ms: float | None = None  # None: the FPGA estimate of the variant
    emulator_preset: str = "authors"
    duration_s: float | None = None  # None: the scenario's
    video_every: int = 4  # keep every n-th step's RGB (half size) for the video
    depth_hz: float = 30.0  # depth camera rate (a depth render costs as much as an RGB render)
    truth_boxes: bool = False  # segmentation box every step (the metrics use the projected centre)
    snn_overrides: tuple[tuple[str, Any], ...] = ()
    turn_compensation: bool = True  # pursuit: held positions corrected by the gyro yaw since their image
    search_after_s: float = 1.0  # pursuit: hover this long without a position before searching
    # pursuit: speed set-point slew, m/s^2 (0: none). Every step of the set-point pitches the airframe
    # (and a rigidly mounted camera); off with the authors' speed law (docs/closed_loop.md), 4 with the standoff
    speed_slew_mps2: float = 0.0
    # pursuit: the fastest forward speed, toward a far target (docs/decisions/closed_loop.md: 9 m/s
    # kept the near-fast prey, which flies 6-8 m/s, but pitched the far prey out of the view)
    cruise_speed_mps: float = PursuitGains.v_far_mps
    standoff_m: float = 0.0  # pursuit: hold this range, estimated from the CNN box area (0: the authors' speed law)
    target_track: bool = False  # pursuit: steer by the target track (target_track.py), not every fused position
    # track pursuit: a tracked target nearer than this that leaves the view at its side has flown
    # past; the predator turns after it (pass_turn.py; 0: off)
    pass_range_m: float = 0.0
    progress: bool = True


@dataclass
class CnnCall:
    t_request_us: int
    t_result_us: int
    frame_index: int
    detection: Any  # the Detection sent to the fusion if above its score threshold, else None
    top: Any = None  # the detector's top box above the cache threshold (ChaseLog.detections), or None


@dataclass
class ChaseLog:
    settings: ChaseSettings
    snn_cfg: SnnConfig
    records: np.ndarray
    depth_maps: np.ndarray  # (n, H, W) uint8 nearness codes, indexed by DEPTH lane0
    result: SnnResult
    step_t_us: np.ndarray
    truth_xy: np.ndarray  # (n_steps, 2) projected prey centre
    truth_in_view: np.ndarray  # centre in the image and not occluded (pymodel.sim.chase.Truth.in_view)
    truth_occluded: np.ndarray  # a scene geom on the sight line to the prey's centre
    truth_box: list  # per step: (x0, y0, x1, y1) or None
    prey_distance_m: np.ndarray
    predator_pos: np.ndarray  # (n_steps, 3)
    prey_pos: np.ndarray
    commands: np.ndarray  # (n_steps, 3) v, yaw rate, climb
    # (n_steps + 1, 2) the target track's last accepted fix after each step, like step_t_us (NaN: no track)
    track_xy: np.ndarray
    frames: list[tuple[int, np.ndarray]]  # 30 Hz frame camera: (exposure end t_us, RGB)
    video: list[tuple[int, np.ndarray]]  # subsampled event-camera RGB, half size
    cnn_calls: list[CnnCall]
    # frame index -> top-1 detection above min(the fusion's, the CNN-only baseline's score threshold):
    # a cache shared with the baselines, which apply their own threshold to it
    detections: dict[int, Any]
    stats: dict[str, Any] = field(default_factory=dict)

    def epoch_truth(self) -> tuple[np.ndarray, np.ndarray]:
        """Ground truth at each epoch end: interpolated prey centre, and whether it is in view."""
        t = self.result.epochs["t_end"].astype(np.float64)
        x = np.interp(t, self.step_t_us, self.truth_xy[:, 0])
        y = np.interp(t, self.step_t_us, self.truth_xy[:, 1])
        idx = np.clip(np.searchsorted(self.step_t_us, t, side="left"), 0, len(self.step_t_us) - 1)
        return np.stack([x, y], axis=1), self.truth_in_view[idx]


def score_q(score: float) -> int:
    return int(min((1 << SCORE_BITS) - 1, max(0, round(score * (1 << SCORE_BITS)))))


def detection_record(t_us: int, det) -> np.ndarray:
    if det is None:
        return R.cnn_records([t_us], [0], [0], [0], [0])
    return R.cnn_records([t_us], [int(round(det.cx))], [int(round(det.cy))], [int(round(det.w * det.h))],
                         [score_q(det.score)])


def top_box_records(log: ChaseLog) -> np.ndarray:
    """The chase's record stream with every CNN result holding the detector's top box, as the
    authors' fusion would have received it (the target track may have sent another box)."""
    rec = log.records.copy()
    at = np.flatnonzero(rec["kind"] == RecordKind.CNN)
    calls = log.cnn_calls[: len(at)]  # results enter the stream in the order of their calls
    if len(calls) != len(at) or any(c.t_result_us != int(rec["t"][j]) for j, c in zip(at, calls)):
        raise RuntimeError("the chase's CNN records do not match its CNN calls")
    for j, call in zip(at, calls):
        rec[j] = detection_record(call.t_result_us, call.top)[0]
    return rec


def fusion_hold_for(cfg: SnnConfig, cnn_latency_us: int) -> int:
    """Epochs a held fused position must last for a CNN fix to survive until the next can arrive.

    A request finds the CNN busy and is dropped until the running inference ends, so two results
    are at most the latency plus one request period apart. A shorter hold drops every CNN fix
    before the next one (resnet_retina: 84 ms against the 64-epoch hold), a longer one is kept.
    """
    interval = -(-cnn_latency_us // cfg.effective_epoch_us) + max(cfg.cnn_period_far, cfg.cnn_period_near)
    return min(max(cfg.fusion_hold_max_epochs, interval), (1 << 16) - 1)


def snn_config_for(settings: ChaseSettings, sim, cnn_latency_us: int = 0) -> SnnConfig:
    """The SNN configuration matching the simulator's sensors (size, IMU scale), with the preset,
    and a fusion hold long enough for the CNN's result interval (`fusion_hold_for`)."""
    fields = {
        "width": settings.width, "height": settings.height, "epoch_us": settings.epoch_us,
        "gyro_lsb_per_dps": float(sim.imu_spec.gyro_lsb_per_dps),
    }
    fields.update(dict(settings.snn_overrides))
    cfg = SnnConfig(**fields)
    if settings.target_track:  # the fusion takes the track's low-score picks; the closed loop holds 0.15 elsewhere
        cfg = cfg.replace(cnn_score_threshold=min(cfg.cnn_score_threshold, TrackGains().gate_score))
    return cfg.replace(fusion_hold_max_epochs=fusion_hold_for(cfg, cnn_latency_us))


def run_chase(scenario, seed: int, settings: ChaseSettings = ChaseSettings(), detector=None) -> ChaseLog:
    """Run one closed-loop chase and keep everything the evaluation and the RTL replay need."""
    from pymodel.events.emulator import DvsEmulator
    from pymodel.sim import ChaseSim

    if settings.duration_s is not None:
        scenario = dataclasses.replace(scenario, duration_s=settings.duration_s)
    sensors = dataclasses.replace(
        scenario.sensors, depth_every=max(1, round(scenario.sensors.render_hz / settings.depth_hz)),
        box_every=scenario.sensors.box_every if settings.truth_boxes else 0)
    scenario = dataclasses.replace(scenario, sensors=sensors)
    if detector is None:
        from pymodel.cnn import load_detector

        detector = load_detector(settings.cnn_variant)
    if settings.cnn_latency_ms is not None:
        latency_us = int(round(settings.cnn_latency_ms * 1000))
    else:
        from pymodel.cnn.latency import fpga_latency_ms

        latency_us = int(round(fpga_latency_ms(detector.variant) * 1000))

    sim = ChaseSim(scenario, settings.width, settings.height, seed=seed)
    cfg = snn_config_for(settings, sim, latency_us)
    model = EventModel(cfg)
    emu = DvsEmulator(settings.width, settings.height, preset=settings.emulator_preset, seed=seed)
    gains = PursuitGains(near_area_px=cfg.near_area_px, search_after_s=settings.search_after_s,
                         speed_slew_mps2=settings.speed_slew_mps2, v_far_mps=settings.cruise_speed_mps,
                         standoff_m=settings.standoff_m)
    track_gains, track = TrackGains(), TrackState()
    step_s = 1.0 / scenario.sensors.render_hz
    speed_lsb = cfg.speed_lsb_per_mps

    obs = sim.reset()
    pstate = PursuitState(v_cmd=float(obs.v_forward_mps))
    t_origin = obs.t_us
    emu.process(obs.rgb, obs.t_us)
    depth_maps: dict[int, np.ndarray] = {}
    chunks: list[np.ndarray] = []
    results: list[SnnResult] = []
    frames: list[tuple[int, np.ndarray]] = []
    frame_times: list[int] = []
    video: list[tuple[int, np.ndarray]] = []
    cnn_calls: list[CnnCall] = []
    detections: dict[int, Any] = {}
    frame_boxes: dict[int, list] = {}  # frame index -> its boxes above the cache threshold, best first
    picks = 0  # CNN results for which the target track picked a box other than the top one
    pass_gains, passed = pass_turn.PassGains(range_m=settings.pass_range_m), pass_turn.PassState()
    pending: list[tuple[int, Any, int, Any]] = []  # (t_result, detection, frame time, top box) not yet in the stream
    busy_until = -1
    requests = dropped_requests = 0
    last_depth_t = None
    fused = (False, 0.0, 0.0)
    area = 0.0
    # predator yaw integrated from the gyro (rad, + left), and its value when the fused position's
    # image was taken: the pursuit turns a held position into the target's current bearing
    imu_dt = 1.0 / scenario.sensors.imu_hz
    cache_threshold = min(cfg.cnn_score_threshold, CNN_ONLY_SCORE_THRESHOLD)
    # boxes outside a running track's gate (or with none) reach the fusion above the preset's threshold
    box_threshold = dict(settings.snn_overrides).get("cnn_score_threshold", SnnConfig.cnn_score_threshold)
    yaw_t: list[int] = [0]
    yaw_cum: list[float] = [0.0]

    def box_fix(b, frame_t: int) -> Fix:  # a CNN box as the track sees it, with the gyro yaw of its frame
        return Fix(b.cx, b.cy, frame_t / 1e6, float(np.interp(frame_t, yaw_t, yaw_cum)), b.score, b.w * b.h)

    fix_yaw = 0.0
    last_cnn_frame_t = 0
    last_cnn = None  # the last CNN result in the stream (a Detection or None)
    log_t, log_xy, log_view, log_occ, log_box, log_dist, log_pred, log_prey, log_cmd = ([] for _ in range(9))
    cnn_cpu_s = 0.0
    wall = {"sim_s": 0.0, "emulator_s": 0.0, "snn_s": 0.0}

    def remember(o) -> None:
        tr = o.truth
        log_t.append(o.t_us - t_origin)
        log_xy.append(tr.prey_center_px)
        log_view.append(tr.in_view)
        log_occ.append(tr.occluded)
        log_box.append(tr.prey_box_px)
        log_dist.append(tr.prey_distance_m)
        log_pred.append(tr.predator.pos)
        log_prey.append(tr.prey.pos)
        if o.frame_rgb is not None:
            frames.append((int(o.frame_t_us - t_origin), o.frame_rgb))
            frame_times.append(frames[-1][0])

    remember(obs)
    log_track = [(np.nan, np.nan)]
    if obs.depth_m is not None:  # the depth camera's first map, before any event
        last_depth_t = obs.depth_t_us
        depth_maps[0] = depth_to_code(obs.depth_m, cfg)
        chunks.append(R.depth_records([0], [0]))
        model.feed(chunks[-1], depth_maps)
    n_steps = sim.n_steps
    bar = tqdm(total=n_steps, desc="chase", unit="step", disable=not settings.progress, leave=False)
    for step in range(n_steps):
        passing = settings.target_track and pass_turn.turning(passed, track, (obs.t_us - t_origin) / 1e6)
        if settings.target_track and track.active and track.fix is not None:
            f = track.fix
            steer, steer_yaw, steer_area = (True, f.x, f.y), f.image_yaw_rad, track.area_px
        elif passing:  # no position: the pursuit turns toward the side the near target left the view
            steer, steer_yaw, steer_area = (False, 0.0, 0.0), yaw_cum[-1], 0.0
        else:  # no track (or the authors' pursuit): the last fused position steers
            steer, steer_yaw, steer_area = fused, fix_yaw, area
        turned = yaw_cum[-1] - steer_yaw if settings.turn_compensation else 0.0
        pstate, cmd = pursuit_command(gains, pstate, steer[0], steer[1], steer[2], steer_area,
                                      cfg.width, cfg.height, cfg.f_px, turned, step_s, passed.side if passing else 0.0)
        log_cmd.append((cmd.v_forward_mps, cmd.yaw_rate_rps, cmd.climb_rate_mps))
        c0 = time.perf_counter()
        obs = sim.step(cmd)
        c1 = time.perf_counter()
        t_now = obs.t_us - t_origin
        remember(obs)
        if step % settings.video_every == 0:
            video.append((t_now, obs.rgb[::2, ::2].copy()))
        ev = emu.process(obs.rgb, obs.t_us)
        c2 = time.perf_counter()
        parts = [R.event_records(ev, t0=t_origin)]
        if obs.imu.size:
            raw = obs.imu["gyro_raw"]
            parts.append(R.imu_records(obs.imu["t_us"] - t_origin, raw[:, 2], raw[:, 1]))
            yaw_t.append(t_now)
            yaw_cum.append(yaw_cum[-1] + float(np.sum(obs.imu["gyro_rps"][:, 2])) * imu_dt)
        parts.append(R.vel_records([t_now], [int(np.clip(round(obs.v_forward_mps * speed_lsb), -32768, 32767))]))
        due = [p for p in pending if p[0] <= t_now]
        pending = [p for p in pending if p[0] > t_now]
        for t_res, det, frame_t, top_box in due:
            parts.append(detection_record(t_res, det))
            last_cnn_frame_t, last_cnn = frame_t, det
            if settings.target_track and top_box is not None and top_box is not det:
                other = box_fix(top_box, frame_t)
                if pass_turn.admits(pass_gains, gains, passed, track, other, t_now / 1e6, cfg.f_px):
                    track = track_other_box(track_gains, track, other, cfg.width, cfg.height, cfg.f_px)
        # the timer closes this step's epochs; a new depth map comes after it, so the marker never
        # closes an epoch (the host rewrites the depth memory between closes: docs/fixed_point.md)
        parts.append(R.tick_records([t_now]))
        if obs.depth_m is not None and obs.depth_t_us != last_depth_t:
            last_depth_t = obs.depth_t_us
            idx = len(depth_maps)
            depth_maps[idx] = depth_to_code(obs.depth_m, cfg)
            parts.append(R.depth_records([t_now], [idx]))
        chunk = R.merge(*parts)
        chunks.append(chunk)
        res = model.feed(chunk, depth_maps)
        results.append(res)
        c3 = time.perf_counter()
        wall["sim_s"] += c1 - c0
        wall["emulator_s"] += c2 - c1
        wall["snn_s"] += c3 - c2
        for e in res.epochs:
            if not e["cnn_request"]:
                continue
            requests += 1
            t_req = int(e["t_end"])
            fi = bisect.bisect_right(frame_times, t_req) - 1  # the latest frame taken by then
            if busy_until > t_req or fi < 0:
                dropped_requests += 1
                continue
            if fi not in detections:
                c0 = time.perf_counter()
                frame_boxes[fi] = detector.boxes_above(frames[fi][1], cache_threshold)
                cnn_cpu_s += time.perf_counter() - c0
                detections[fi] = frame_boxes[fi][0] if frame_boxes[fi] else None
            # the record carries the box and its score: the fusion applies its own threshold (a box
            # at or below it clears the lock exactly like no box), and a replay with another
            # threshold sees what the detector said
            top = raw = detections[fi]
            if settings.target_track:  # the box the fusion gets with the track (target_track.fusion_box)
                boxes = [b for b in frame_boxes[fi] if b.score > track_gains.gate_score]
                fixes = [box_fix(b, frames[fi][0]) for b in boxes]
                i = fusion_box(track_gains, track, fixes, box_threshold, cfg.width, cfg.height, cfg.f_px)
                raw = None if i is None else boxes[i]
                picks += bool(i)
            det = raw if raw is not None and raw.score > cfg.cnn_score_threshold else None
            t_res = t_req + latency_us
            busy_until = t_res
            pending.append((t_res, raw, frames[fi][0], top if settings.target_track else None))
            cnn_calls.append(CnnCall(t_req, t_res, fi, det, top))
        new_fix = None
        if res.epochs.size:
            last = res.epochs[-1]
            fused = (bool(last["fused_valid"]), float(last["fused_x"]), float(last["fused_y"]))
            fresh = np.flatnonzero(np.isin(res.epochs["phase"], FRESH_PHASES))
            if fresh.size:  # the image of a CNN fix is older than the events of an SNN fix
                e = res.epochs[fresh[-1]]
                cnn_fix = e["phase"] == Phase.CNN and last_cnn is not None
                fix_yaw = float(np.interp(last_cnn_frame_t, yaw_t, yaw_cum)) if cnn_fix else yaw_cum[-1]
                new_fix = Fix(float(e["fused_x"]), float(e["fused_y"]),
                              (last_cnn_frame_t if cnn_fix else int(e["t_end"])) / 1e6, fix_yaw,
                              float(last_cnn.score) if cnn_fix else None,
                              float(last_cnn.w * last_cnn.h) if cnn_fix else 0.0)
        if settings.target_track:
            if not pass_turn.admits(pass_gains, gains, passed, track, new_fix, t_now / 1e6, cfg.f_px):
                new_fix = None  # too far to be the prey that just flew past
            track = track_step(track_gains, track, new_fix, t_now / 1e6, cfg.width, cfg.height, cfg.f_px)
            passed, track = pass_turn.observe(pass_gains, gains, track_gains, passed, track, t_now / 1e6,
                                              cfg.width, cfg.f_px)
        log_track.append((track.fix.x, track.fix.y) if track.active and track.fix is not None else (np.nan, np.nan))
        for c in reversed(cnn_calls):
            if c.t_result_us <= t_now:
                if c.detection is not None:
                    area = float(c.detection.w * c.detection.h)
                break
        bar.update(1)
    bar.close()
    sim.close()
    # events at exactly the last step's time open one more epoch: close it too (nothing unreported)
    if model.stats["open_epoch_layer1_events"]:
        chunks.append(R.tick_records([(t_now // cfg.epoch_us + 1) * cfg.epoch_us]))
        results.append(model.feed(chunks[-1], depth_maps))

    records = R.merge(*chunks) if chunks else R.empty_records(0)
    maps = np.stack([depth_maps[i] for i in range(len(depth_maps))]) if depth_maps else \
        np.zeros((0, cfg.height, cfg.width), np.uint8)
    result = concat_results(results, cfg)
    stats = dict(result.stats)
    stats.update({
        "cnn_variant": detector.variant, "cnn_latency_us": latency_us, "cnn_requests": requests,
        "cnn_requests_dropped_busy": dropped_requests, "cnn_inferences": len(cnn_calls),
        "cnn_cpu_s": cnn_cpu_s, **wall, "emulator": dict(emu.stats) if hasattr(emu, "stats") else {},
        "track": {**{k: getattr(track, k) for k in ("acquisitions", "switches", "losses", "accepted", "rejected")},
                  "cnn_picks": picks, "pass_turns": passed.turns},
        "sim": dict(getattr(sim, "stats", {})),
    })
    return ChaseLog(
        settings=settings, snn_cfg=cfg, records=records, depth_maps=maps, result=result,
        step_t_us=np.asarray(log_t, np.int64), truth_xy=np.asarray(log_xy, np.float64),
        truth_in_view=np.asarray(log_view, bool), truth_occluded=np.asarray(log_occ, bool), truth_box=log_box,
        prey_distance_m=np.asarray(log_dist),
        predator_pos=np.asarray(log_pred), prey_pos=np.asarray(log_prey),
        commands=np.asarray(log_cmd, np.float64).reshape(-1, 3), track_xy=np.asarray(log_track, np.float64),
        frames=frames, video=video,
        cnn_calls=cnn_calls, detections=detections, stats=stats,
    )
