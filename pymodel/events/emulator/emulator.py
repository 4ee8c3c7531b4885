"""DvsEmulator: a stateful event camera fed one frame at a time (the closed loop's sensor)."""

from __future__ import annotations

import math

import numpy as np

from pymodel.errors import InputError
from pymodel.events.emulator import kernel
from pymodel.events.emulator.luma import FrameDecoder, check_frame
from pymodel.events.emulator.params import PRESETS, EmulatorParams, validate
from pymodel.events.types import EVENT_DTYPE, empty_events

# Longest frame interval sorted by counting sort (one counter per microsecond); longer ones use argsort.
_COUNTING_SORT_MAX_US = 1 << 22
_NEVER = -(1 << 62)


def resolve_params(preset: str | EmulatorParams) -> EmulatorParams:
    if isinstance(preset, EmulatorParams):
        return validate(preset)
    if isinstance(preset, str) and preset in PRESETS:
        return PRESETS[preset]
    raise InputError(
        "DvsEmulator",
        "preset",
        f"unknown preset {preset!r}; choose one of {sorted(PRESETS)} or pass an EmulatorParams",
    )


class DvsEmulator:
    """A DVS pixel array of ``width`` x ``height`` pixels.

    ``process(frame, t_us)`` advances every pixel from the previous frame time to ``t_us`` and returns
    the events of that interval (EVENT_DTYPE, sorted by time, all with t in (previous t, t_us]). The
    first call only sets the pixel state and returns no events. Deterministic: the same seed, frames
    and times give the same events (the threshold mismatch, leak phases and noise all come from it).
    """

    def __init__(self, width: int, height: int, preset: str | EmulatorParams = "clean", seed: int = 0):
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 1 <= int(v) <= 65535:
                raise InputError("DvsEmulator", name, f"must be an integer in 1..65535, got {v!r}")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
            raise InputError("DvsEmulator", "seed", f"must be a non-negative integer, got {seed!r}")
        self.width, self.height = int(width), int(height)
        self.params = resolve_params(preset)
        self.seed = int(seed)
        p = self.params
        n = self.width * self.height
        gen = np.random.default_rng(self.seed)
        # fixed-pattern threshold mismatch, one draw per pixel and polarity
        self.thr_on = np.maximum(p.thr_on + p.thr_sigma * gen.standard_normal(n), p.thr_min).astype(
            np.float32
        )
        self.thr_off = np.maximum(p.thr_off + p.thr_sigma * gen.standard_normal(n), p.thr_min).astype(
            np.float32
        )
        leak_hz = np.maximum(p.leak_rate_hz * (1.0 + p.leak_jitter * gen.standard_normal(n)), 0.0)
        # reference drift [ln units / us]; float32 like the thresholds (less to read per pixel and frame)
        self.leak = (leak_hz * self.thr_on * 1e-6).astype(np.float32)
        self._leak_phase = gen.random(n)  # desynchronises leak events (v2e does the same)
        self._rng = np.array([gen.integers(0, 2**63, dtype=np.uint64)], dtype=np.uint64)
        self._decoder = FrameDecoder(self.width, self.height, p.encoding, p.log_floor)
        self.lin_prev = np.zeros(n, np.float32)
        self.x_prev = np.zeros(n, np.float32)
        self.lp = np.zeros(n, np.float64)
        self.ref = np.zeros(n, np.float64)
        self.last_t = np.full(n, _NEVER, np.int64)
        self.next_noise = np.full(n, np.inf, np.float64)
        self._buf_t = np.empty(max(4096, n // 8), np.int64)
        self._buf_pix = np.empty(self._buf_t.size, np.int32)
        self._buf_p = np.empty(self._buf_t.size, np.uint8)
        self.counters = np.zeros(kernel.N_COUNTERS, np.int64)
        self._flags = np.zeros(n, np.uint8)
        self._noise_due = np.zeros(n, np.uint8)
        self._heap_t = np.empty(0, np.float64)  # shot-noise candidate heap (built when noise is on)
        self._heap_p = np.empty(0, np.int32)
        self._heap_n = 0
        self._due = np.empty(0, np.int32)
        self._nX = np.zeros(n, np.float32)
        self._nL1 = np.zeros(n, np.float64)
        self._nL = np.zeros(n, np.float64)
        self._active = np.empty(n, np.int32)
        self.t_prev: int | None = None
        self.t_origin = 0  # time origin of the leak drift and noise clocks (first frame time)
        self.frames = 0

    # -- public -------------------------------------------------------------------------------------
    def process(self, frame: np.ndarray, t_us: int) -> np.ndarray:
        """Feed one frame taken at ``t_us`` (integer microseconds, strictly increasing)."""
        where = f"frame {self.frames} (t_us={t_us!r})"
        frame = check_frame(frame, self.width, self.height, "DvsEmulator.process", where)
        if isinstance(t_us, bool) or not isinstance(t_us, int | np.integer):
            raise InputError(
                "DvsEmulator.process", where, f"t_us must be an integer (us), got {type(t_us).__name__}"
            )
        t_us = int(t_us)
        if self.t_prev is not None and t_us <= self.t_prev:
            raise InputError(
                "DvsEmulator.process",
                where,
                f"frame times must increase strictly: {t_us} after {self.t_prev}",
            )
        self.frames += 1
        if self.t_prev is None:
            self._init_state(frame, t_us)
            return empty_events()
        t0, self.t_prev = self.t_prev, t_us
        return self._step(frame, t0, t_us)

    @property
    def stats(self) -> dict[str, int]:
        """Running totals since construction: events by kind and noise candidates lost to refractoriness."""
        c = self.counters
        return {
            "frames": self.frames,
            "events_on_signal": int(c[kernel.N_ON]),
            "events_off_signal": int(c[kernel.N_OFF]),
            "events_noise": int(c[kernel.N_NOISE]),
            "noise_suppressed_refractory": int(c[kernel.N_NOISE_REFRACTORY]),
            "pixel_updates_active": int(c[kernel.N_ACTIVE]),
            "pixel_substeps_active": int(c[kernel.N_SUBSTEPS]),
            "pixels_pending": self.pending_pixels(),
        }

    def pending_pixels(self) -> int:
        """Pixels whose difference has crossed a threshold that they have not fired yet (held back by the
        refractory period or still to come from the low-pass): the crossings a stream ending now would
        leave in the sensor. Not lost while the emulator runs: they fire in a later frame."""
        if self.t_prev is None:
            return 0
        d = self.lp - (self.ref - self.leak * float(self.t_prev - self.t_origin))
        return int(np.count_nonzero((d >= self.thr_on) | (d <= -self.thr_off)))

    # -- internals ----------------------------------------------------------------------------------
    def _init_state(self, frame: np.ndarray, t_us: int) -> None:
        p = self.params
        kernel.init_light(*self._decoder(frame), self.lin_prev, self.x_prev, p.log_floor)
        x = self.x_prev
        self.lp[:] = x
        # with leak on, start each pixel at a random point of its leak cycle (else all leak in step);
        # ref holds the reference with the leak drift removed (relative to t_origin = this frame)
        self.ref[:] = x - (self._leak_phase * self.thr_on if p.leak_rate_hz > 0 else 0.0)
        self.t_prev = t_us
        self.t_origin = t_us
        if p.shot_noise_rate_hz > 0:
            rate = p.shot_noise_rate_hz * 1e-6
            u = np.random.default_rng([self.seed, 1]).random(self.lp.size)
            self.next_noise[:] = -np.log1p(-u) / rate
            n = self.lp.size
            self._heap_t = np.empty(n, np.float64)
            self._heap_p = np.empty(n, np.int32)
            self._due = np.empty(n, np.int32)
            self._heap_n = kernel.noise_heap_build(self.next_noise, self._heap_t, self._heap_p)

    def _grow(self) -> None:
        m = self._buf_t.size * 2
        self._buf_t = np.resize(self._buf_t, m)
        self._buf_pix = np.resize(self._buf_pix, m)
        self._buf_p = np.resize(self._buf_p, m)

    def _step(self, frame: np.ndarray, t0: int, t1: int) -> np.ndarray:
        p = self.params
        codes, light = self._decoder(frame)
        cutoff_w = 2.0 * math.pi * p.cutoff_hz
        a_full = cutoff_w / 275.0 * float(t1 - t0) * 1e-6  # the same expression as in kernel.fire
        kind, j = kernel.lowpass_kind(a_full * (255.0 + 20.0))
        org = self.t_origin
        n_due = 0
        if self._heap_n:
            self._heap_n, n_due = kernel.noise_heap_take(
                self._heap_t, self._heap_p, self._heap_n, float(t1 - org), self._due, self._noise_due
            )
        kernel.quiet_pass(
            codes,
            light,
            self.lin_prev,
            self.x_prev,
            self.lp,
            self.ref,
            self._noise_due,
            self.thr_on,
            self.thr_off,
            self.leak,
            self._flags,
            self._nX,
            self._nL1,
            self._nL,
            float(t0 - org),
            float(t1 - org),
            a_full,
            kind,
            j,
            p.min_substeps,
            p.events_per_substep,
            p.log_floor,
        )
        m = kernel.compact(self._flags, self._active)
        i, n = 0, 0
        while True:
            i, n = kernel.fire(
                self._active,
                m,
                codes,
                light,
                self._nX,
                self._nL1,
                self._nL,
                self.lin_prev,
                self.x_prev,
                self.lp,
                self.ref,
                self.last_t,
                self.next_noise,
                self.thr_on,
                self.thr_off,
                self.leak,
                self._rng,
                np.int64(t0),
                np.int64(t1),
                np.int64(org),
                p.refractory_us,
                p.min_substeps,
                p.max_substeps,
                p.events_per_substep,
                cutoff_w,
                p.log_floor,
                p.shot_noise_rate_hz * 1e-6,
                p.shot_noise_bright_fraction,
                self._buf_t,
                self._buf_pix,
                self._buf_p,
                n,
                i,
                self.counters,
            )
            if i >= m:
                break
            self._grow()
        if n_due:
            self._heap_n = kernel.noise_heap_put_back(
                self._heap_t, self._heap_p, self._heap_n, self._due, n_due, self.next_noise, self._noise_due
            )
        self.counters[kernel.N_ACTIVE] += m
        out = np.empty(n, EVENT_DTYPE)
        if n == 0:
            return out
        dt = t1 - t0
        if dt <= _COUNTING_SORT_MAX_US:
            kernel.sort_into(
                self._buf_t,
                self._buf_pix,
                self._buf_p,
                n,
                np.int64(t0),
                dt,
                self.width,
                out["t"],
                out["x"],
                out["y"],
                out["p"],
            )
        else:
            order = np.argsort(self._buf_t[:n], kind="stable")
            kernel.copy_into(
                order,
                self._buf_t,
                self._buf_pix,
                self._buf_p,
                np.int64(t0),
                self.width,
                out["t"],
                out["x"],
                out["y"],
                out["p"],
            )
        return out
