"""Event-driven golden model: one record at a time, the way the hardware works.

Each layer-1 event makes 2 x span saturating counter updates (column c of 1V below the event,
row r of 1H right of it). At an epoch close the counters are compared with the per-pixel
thresholds, ANDed (layer 2), pooled into row/column histograms and reduced by argmax (layer 3),
and the arrays are cleared. Layer 4 and the fusion run on the per-epoch results
(`pymodel.snn.pipeline.finish_epochs`). This module is the contract for the RTL and the HLS C++;
`reference.py` computes the same layers from the paper's per-epoch equations.

Only the neurons an epoch touched are compared and cleared: an event whose span-long window (1V
or 1H) lifts a neuron off 0 puts that window on a list, so every non-zero neuron lies in a listed
window. The close walks the listed windows, compares each neuron and zeroes it; a neuron that
several windows share is seen non-zero once and as 0 after (0 never exceeds a threshold). The cost
is proportional to the events, and the per-event work stays 2 x span contiguous byte updates plus
one flag per window, which the compiler turns into vector code.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from pymodel.config import F_BITS, FLOW_FRAC_BITS, GAIN_SHIFT, RecordKind, SnnConfig
from pymodel.snn.pipeline import L123, EpochPost, SnnResult
from pymodel.snn.records import max_epochs

# indices into the stats vector returned by the kernel
STAT_NAMES = (
    "records", "events_in", "events_invalid", "events_filtered", "events_layer1", "imu", "vel", "cnn",
    "cnn_overwritten", "ticks", "depth", "depth_invalid", "unknown_kind",
)


K_EVENT, K_IMU, K_VEL, K_CNN, K_TICK, K_DEPTH = (
    RecordKind.EVENT, RecordKind.IMU, RecordKind.VEL, RecordKind.CNN, RecordKind.TICK, RecordKind.DEPTH)

# scalar state of the kernel, kept in one int64 vector so the epoch close can be its own function
S_EPOCH, S_N_EPOCHS, S_N_L1, S_SUM_YAW, S_SUM_PITCH, S_N_IMU, S_MEAN_YAW, S_MEAN_PITCH, S_SPEED, \
    S_CNN_PENDING, S_EPOCH_END, S_N_WIN_V, S_N_WIN_H = range(13)
N_STATE = 13
# indices into the parameter vector (see _params)
P_WIDTH, P_HEIGHT, P_SPAN, P_POOL, P_CMAX, P_POL_ON, P_POL_OFF, P_BINARY, P_COMPAT, P_COUNT_MODE, \
    P_EPOCH_US, P_EPOCH_EVENTS, P_K_YAW, P_K_PITCH, P_K_FWD_H, P_K_FWD_V, P_F_MAX, P_DEPTH_SHIFT = range(18)

# Memory layout (for speed only; the arithmetic is the contract's). The kernel sees the counter
# and LUT arrays as flat (C-order) views and indexes them with unsigned integers: no negative-index
# wrap-around code, so the window loops vectorize.
#   cnt_v[c, r]   1V neuron (r, c), stored column-major so an event's span updates are contiguous
#   cnt_h[r, c]   1H neuron (r, c)
#   lut_v/lut_h   LUT[q(r, c)] - LUT_ONE of the depth memory, in the layout of cnt_v / cnt_h: a
#                 neuron's threshold is (F + LUT_ONE + lut) >> FLOW_FRAC_BITS without a table look-up
#                 per neuron. The LUT is UQ1.8 with exp(depth_gain d) in [1, 2) (config-checked), so
#                 its integer bit is always set and the fraction fits a byte
#   win_v/win_h   (row << 16) | column of the events whose 1V / 1H window lifted a neuron off 0 this
#                 epoch. Without decrements a neuron leaves 0 once per epoch, so a list holds at most
#                 H x W entries; with them (authors_compat) a neuron can leave 0 again, and
#                 listed[0 or 1, r, c] (the epoch stamp of the pixel's listing) keeps each window
#                 listed once
#   seen[r, c]    binary-map bit as an epoch stamp (epoch + 1 = seen this epoch): no clearing pass
LUT_ONE = 1 << FLOW_FRAC_BITS


@nb.njit(cache=True, nogil=True, inline="always")
def _integrate(cnt, base, n, w, cmax):
    """Adds w to the n counters cnt[base:base + n], saturating to 0..cmax. True if w > 0 and one
    of them was 0 (it left 0: the window must be listed)."""
    was0 = 0
    for k in range(n):
        i = np.uint64(base + k)
        old = np.int64(cnt[i])
        was0 |= old == 0
        cnt[i] = min(max(old + w, 0), cmax)
    return w > 0 and was0 != 0


@nb.njit(cache=True, nogil=True)
def _load_depth(dm, lut, shift, lut_v, lut_h):
    """A DEPTH record: the new depth memory, stored as its LUT terms in both counter layouts."""
    height, width = dm.shape
    for r in range(height):
        for c in range(width):
            v = lut[dm[r, c] >> shift] - LUT_ONE
            lut_h[np.uint64(r * width + c)] = v
            lut_v[np.uint64(c * height + r)] = v


@nb.njit(cache=True, nogil=True)
def _close_epoch(s, t_end, p, cnt_v, cnt_h, lut_v, lut_h, win_v, win_h, cnn_lanes, out_l123, out_cnn,
                 hist_rows, hist_cols):
    """Epoch end: ego-motion means -> F -> thresholds; layers 2-3 over the listed windows; clear."""
    if s[S_N_IMU] > 0:
        q = abs(s[S_SUM_YAW]) // s[S_N_IMU]
        s[S_MEAN_YAW] = -q if s[S_SUM_YAW] < 0 else q
        q = abs(s[S_SUM_PITCH]) // s[S_N_IMU]
        s[S_MEAN_PITCH] = -q if s[S_SUM_PITCH] < 0 else q
    f_h = min(abs((p[P_K_YAW] * s[S_MEAN_YAW]) >> GAIN_SHIFT) + abs((p[P_K_FWD_H] * s[S_SPEED]) >> GAIN_SHIFT),
              p[P_F_MAX])
    f_v = min(abs((p[P_K_PITCH] * s[S_MEAN_PITCH]) >> GAIN_SHIFT) + abs((p[P_K_FWD_V] * s[S_SPEED]) >> GAIN_SHIFT),
              p[P_F_MAX])
    width, height, span, pool = p[P_WIDTH], p[P_HEIGHT], p[P_SPAN], p[P_POOL]
    e = s[S_N_EPOCHS]
    n_sv = 0
    n_sh = 0
    n_s2 = 0
    # 1H windows first, and layer 2 where a 1H spike meets a 1V spike at the same pixel (the 1V
    # counters are still intact); a neuron is zeroed once compared, so it counts once. A vector
    # pass counts a window's spikes; the scalar pass for layer 2 (a strided 1V read) runs only in
    # windows that have one.
    f_h1 = f_h + LUT_ONE
    f_v1 = f_v + LUT_ONE
    for j in range(s[S_N_WIN_H]):
        r = np.int64(win_h[j] >> 16)
        c0 = np.int64(win_h[j] & 0xFFFF)
        base = r * width + c0
        n = min(span, width - c0)
        n_spikes = 0
        for k in range(n):
            i = np.uint64(base + k)
            n_spikes += cnt_h[i] > (f_h1 + lut_h[i]) >> FLOW_FRAC_BITS
        if n_spikes:
            n_sh += n_spikes
            for k in range(n):
                i = np.uint64(base + k)
                if cnt_h[i] > (f_h1 + lut_h[i]) >> FLOW_FRAC_BITS:
                    c = c0 + k
                    if cnt_v[np.uint64(c * height + r)] > (f_v1 + lut_h[i]) >> FLOW_FRAC_BITS:
                        n_s2 += 1
                        hist_rows[e, r // pool] += 1
                        hist_cols[e, c // pool] += 1
        for k in range(n):
            cnt_h[np.uint64(base + k)] = 0
    # 1V windows
    for j in range(s[S_N_WIN_V]):
        r0 = np.int64(win_v[j] >> 16)
        c = np.int64(win_v[j] & 0xFFFF)
        base = c * height + r0
        for k in range(min(span, height - r0)):
            i = np.uint64(base + k)
            n_sv += cnt_v[i] > (f_v1 + lut_v[i]) >> FLOW_FRAC_BITS
            cnt_v[i] = 0
    s[S_N_WIN_V] = 0
    s[S_N_WIN_H] = 0
    best_r = 0
    for b in range(1, hist_rows.shape[1]):
        if hist_rows[e, b] > hist_rows[e, best_r]:
            best_r = b
    best_c = 0
    for b in range(1, hist_cols.shape[1]):
        if hist_cols[e, b] > hist_cols[e, best_c]:
            best_c = b
    o = out_l123[e]
    o[0] = s[S_EPOCH]
    o[1] = t_end
    o[2] = s[S_N_L1]
    o[3] = n_sv
    o[4] = n_sh
    o[5] = n_s2
    o[6] = f_v
    o[7] = f_h
    o[8] = s[S_MEAN_YAW]
    o[9] = s[S_MEAN_PITCH]
    o[10] = s[S_SPEED]
    o[11] = 1 if n_s2 > 0 else 0
    o[12] = best_c if n_s2 > 0 else 0
    o[13] = best_r if n_s2 > 0 else 0
    out_cnn[e, 0] = s[S_CNN_PENDING]
    for j in range(4):
        out_cnn[e, 1 + j] = cnn_lanes[j]
    s[S_N_EPOCHS] += 1
    s[S_EPOCH] += 1
    s[S_N_L1] = 0
    s[S_SUM_YAW] = 0
    s[S_SUM_PITCH] = 0
    s[S_N_IMU] = 0
    s[S_CNN_PENDING] = 0


@nb.njit(cache=True, nogil=True)
def _kernel(kind, t, lanes, depth_maps, depth_slot, p, lut, s, cnt_v, cnt_h, lut_v, lut_h, seen, listed, win_v,
            win_h, cnn_lanes, out_l123, out_cnn, hist_rows, hist_cols, stats):
    """Apply a chunk of records to the persistent state; returns the number of epochs it closed.
    A DEPTH record's lane0 indexes `depth_slot`, whose entry (-1: no such map) indexes
    `depth_maps` (a chunk-local stack).

    The hot counters live in locals (the compiler cannot keep array elements in registers across
    the stores into the window lists) and are synced with `s` around every epoch close."""
    width, height, span, cmax = p[P_WIDTH], p[P_HEIGHT], p[P_SPAN], p[P_CMAX]
    pol_on, pol_off, binary, compat = p[P_POL_ON], p[P_POL_OFF], p[P_BINARY], p[P_COMPAT]
    count_mode, epoch_us, epoch_events = p[P_COUNT_MODE], p[P_EPOCH_US], p[P_EPOCH_EVENTS]
    s[S_N_EPOCHS] = 0
    epoch_end = s[S_EPOCH_END]
    n_wv, n_wh, n_l1 = s[S_N_WIN_V], s[S_N_WIN_H], s[S_N_L1]
    n_rec = n_ev = n_invalid = n_filtered = n_layer1 = 0
    for i in range(kind.shape[0]):
        k = kind[i]
        ti = np.int64(t[i])
        n_rec += 1
        close = False
        if not count_mode:
            close = ti >= epoch_end
        elif k == K_TICK:
            close = True
        if close:
            s[S_N_WIN_V], s[S_N_WIN_H], s[S_N_L1] = n_wv, n_wh, n_l1
            if not count_mode:
                while ti >= epoch_end:
                    _close_epoch(s, epoch_end, p, cnt_v, cnt_h, lut_v, lut_h, win_v, win_h, cnn_lanes, out_l123,
                                 out_cnn, hist_rows, hist_cols)
                    epoch_end += epoch_us
            else:
                _close_epoch(s, ti, p, cnt_v, cnt_h, lut_v, lut_h, win_v, win_h, cnn_lanes, out_l123, out_cnn,
                             hist_rows, hist_cols)
            n_wv = n_wh = n_l1 = 0
        if k == K_EVENT:
            n_ev += 1
            x = np.int64(lanes[i, 0])
            y = np.int64(lanes[i, 1])
            pol = lanes[i, 2] & 1
            if x >= width or y >= height:
                n_invalid += 1
                continue
            if (pol == 1 and pol_on == 0) or (pol == 0 and pol_off == 0):
                n_filtered += 1
                continue
            n_layer1 += 1
            n_l1 += 1
            w = 1
            if binary:
                stamp = s[S_EPOCH] + 1
                was_seen = seen[y, x] == stamp
                if compat:
                    if pol == 1 and not was_seen:
                        seen[y, x] = stamp
                    elif pol == 0 and was_seen:
                        seen[y, x] = 0
                        w = -1
                    else:
                        w = 0
                elif not was_seen:
                    seen[y, x] = stamp
                else:
                    w = 0
            if w != 0:
                fresh_v = _integrate(cnt_v, x * height + y, min(span, height - y), w, cmax)
                fresh_h = _integrate(cnt_h, y * width + x, min(span, width - x), w, cmax)
                if compat:
                    stamp = s[S_EPOCH] + 1
                    fresh_v = fresh_v and listed[0, y, x] != stamp
                    fresh_h = fresh_h and listed[1, y, x] != stamp
                    if fresh_v:
                        listed[0, y, x] = stamp
                    if fresh_h:
                        listed[1, y, x] = stamp
                # branch-free append (which events lift a neuron off 0 is unpredictable): the slot
                # is always written, the length advances only when the window is fresh
                win_v[np.uint64(n_wv)] = (y << 16) | x
                n_wv += fresh_v
                win_h[np.uint64(n_wh)] = (y << 16) | x
                n_wh += fresh_h
            if count_mode and n_l1 == epoch_events:
                s[S_N_WIN_V], s[S_N_WIN_H], s[S_N_L1] = n_wv, n_wh, n_l1
                _close_epoch(s, ti, p, cnt_v, cnt_h, lut_v, lut_h, win_v, win_h, cnn_lanes, out_l123, out_cnn,
                             hist_rows, hist_cols)
                n_wv = n_wh = n_l1 = 0
        elif k == K_IMU:
            stats[5] += 1
            s[S_SUM_YAW] += np.int64(np.int16(lanes[i, 0]))
            s[S_SUM_PITCH] += np.int64(np.int16(lanes[i, 1]))
            s[S_N_IMU] += 1
        elif k == K_VEL:
            stats[6] += 1
            s[S_SPEED] = np.int64(np.int16(lanes[i, 0]))
        elif k == K_CNN:
            stats[7] += 1
            if s[S_CNN_PENDING]:
                stats[8] += 1
            s[S_CNN_PENDING] = 1
            for j in range(4):
                cnn_lanes[j] = lanes[i, j]
        elif k == K_TICK:
            stats[9] += 1
        elif k == K_DEPTH:
            stats[10] += 1
            m = np.int64(lanes[i, 0])
            slot = depth_slot[m] if m < depth_slot.shape[0] else -1
            if slot >= 0:
                _load_depth(depth_maps[slot], lut, p[P_DEPTH_SHIFT], lut_v, lut_h)
            else:
                stats[11] += 1
        else:
            stats[12] += 1
    s[S_N_WIN_V], s[S_N_WIN_H], s[S_N_L1] = n_wv, n_wh, n_l1
    stats[0] += n_rec
    stats[1] += n_ev
    stats[2] += n_invalid
    stats[3] += n_filtered
    stats[4] += n_layer1
    s[S_EPOCH_END] = epoch_end
    return s[S_N_EPOCHS]


@nb.njit(cache=True, nogil=True)
def _scan(kind, t, lanes):
    """One pass over a chunk for the preallocation: the largest time and the DEPTH lane0s."""
    t_max = 0
    n_depth = 0
    first = last = 0
    for i in range(kind.shape[0]):
        t_max = max(t_max, np.int64(t[i]))
        if kind[i] == K_DEPTH:
            if n_depth == 0:
                first = i
            n_depth += 1
            last = i
    depth_idx = np.empty(n_depth, np.int64)
    j = 0
    for i in range(first, last + 1 if n_depth else 0):
        if kind[i] == K_DEPTH:
            depth_idx[j] = lanes[i, 0]
            j += 1
    return t_max, depth_idx


def _params(cfg: SnnConfig) -> np.ndarray:
    g = cfg.gains
    return np.array(
        [cfg.width, cfg.height, cfg.span, cfg.pool, cfg.counter_max, int(cfg.polarity in ("on", "both")),
         int(cfg.polarity in ("off", "both")), int(cfg.binary_map), int(cfg.authors_compat),
         int(cfg.epoch_mode == "count"), cfg.epoch_us, cfg.epoch_events, g["yaw"], g["pitch"], g["fwd_h"],
         g["fwd_v"], (1 << F_BITS) - 1, 8 - cfg.depth_bits],
        dtype=np.int64,
    )


class EventModel:
    """The persistent state of the pipeline; `feed` applies records in chunks (the closed loop feeds
    each simulation step's records and reads the epochs they closed)."""

    def __init__(self, cfg: SnnConfig):
        self.cfg = cfg
        h, w = cfg.height, cfg.width
        self._p = _params(cfg)
        self._lut = np.asarray(cfg.depth_lut, np.int64)
        self._s = np.zeros(N_STATE, np.int64)
        self._s[S_EPOCH_END] = cfg.epoch_us
        self._cnt_v = np.zeros((w, h), np.uint8)  # 1V, column-major (see the layout note above)
        self._cnt_h = np.zeros((h, w), np.uint8)
        # the depth memory (all far at power-up) as LUT terms, in each counter array's layout
        if not all(LUT_ONE <= v < 2 * LUT_ONE for v in cfg.depth_lut):
            raise ValueError(f"depth LUT {cfg.depth_lut} leaves [{LUT_ONE}, {2 * LUT_ONE}) (see the layout note)")
        self._lut_v = np.full((w, h), cfg.depth_lut[0] - LUT_ONE, np.uint8)
        self._lut_h = np.full((h, w), cfg.depth_lut[0] - LUT_ONE, np.uint8)
        self._seen = np.zeros((h, w), np.int64)  # epoch stamps of the binary map
        self._listed = np.zeros((2, h, w) if cfg.authors_compat else (2, 1, 1), np.int64)
        self._win_v = np.zeros(h * w + 1, np.int32)  # +1: the branch-free append writes one ahead
        self._win_h = np.zeros(h * w + 1, np.int32)
        self._cnn_lanes = np.zeros(4, np.int64)
        self._stats = np.zeros(len(STAT_NAMES), np.int64)
        self.post = EpochPost(cfg)

    @property
    def stats(self) -> dict[str, int]:
        """Counters since construction; `open_epoch_layer1_events` are in the epoch not yet closed
        (a stream that ends without a closing TICK would otherwise lose them silently)."""
        return dict(zip(STAT_NAMES, self._stats.tolist())) | {"open_epoch_layer1_events": int(self._s[S_N_L1])}

    def _bound(self, records: np.ndarray, t_max: int) -> int:
        cfg = self.cfg
        if records.size == 0:
            return 0
        if cfg.epoch_mode == "time":
            start = int(self._s[S_EPOCH_END]) - cfg.epoch_us
            return max(0, (t_max - start) // cfg.epoch_us) + 1
        return max_epochs(records, cfg)

    def feed_layers123(self, records: np.ndarray, depth_maps=None) -> L123:
        """Layers 1-3 for the epochs this chunk closes. `depth_maps[i]` is the map a DEPTH record
        with lane0 = i refers to (an array of maps or a mapping from index to map)."""
        cfg = self.cfg
        records = np.ascontiguousarray(records)
        kinds, times, lanes = records["kind"], records["t"], records["lanes"]
        t_max, depth_idx = _scan(kinds, times, lanes)
        # the maps this chunk's DEPTH records name, stacked; depth_slot[lane0] = index in the stack
        local = np.zeros((0, cfg.height, cfg.width), np.uint8)
        depth_slot = np.zeros(0, np.int64)
        if depth_idx.size:
            have = [int(i) for i in np.unique(depth_idx) if _has_map(depth_maps, int(i))]
            local = np.zeros((len(have), cfg.height, cfg.width), np.uint8)
            for j, i in enumerate(have):
                m = np.asarray(depth_maps[i], np.uint8)
                if m.shape != (cfg.height, cfg.width):
                    raise ValueError(f"depth map {i} is {m.shape}, sensor is {(cfg.height, cfg.width)}")
                local[j] = m
            depth_slot = np.full(int(depth_idx.max()) + 1, -1, np.int64)
            depth_slot[have] = np.arange(len(have))
        n_max = self._bound(records, int(t_max))
        out_l123 = np.zeros((n_max, 14), np.int64)
        out_cnn = np.zeros((n_max, 5), np.int64)
        hist_rows = np.zeros((n_max, cfg.row_bins), np.uint16)
        hist_cols = np.zeros((n_max, cfg.col_bins), np.uint16)
        flat = [a.reshape(-1) for a in (self._cnt_v, self._cnt_h, self._lut_v, self._lut_h)]
        n = _kernel(kinds, times, lanes, local, depth_slot, self._p, self._lut, self._s, *flat, self._seen,
                    self._listed, self._win_v, self._win_h, self._cnn_lanes, out_l123, out_cnn, hist_rows,
                    hist_cols, self._stats)
        return L123(out_l123[:n], out_cnn[:n], hist_rows[:n], hist_cols[:n], self.stats)

    def feed(self, records: np.ndarray, depth_maps=None) -> SnnResult:
        """Layers 1-4 and the fusion for the epochs this chunk closes."""
        return self.post.process(self.feed_layers123(records, depth_maps))


def _has_map(depth_maps, i: int) -> bool:
    if depth_maps is None:
        return False
    if isinstance(depth_maps, np.ndarray):
        return 0 <= i < depth_maps.shape[0]
    return i in depth_maps


def run_layers123(records: np.ndarray, depth_maps: np.ndarray | None, cfg: SnnConfig) -> L123:
    """Layers 1-3 over a whole record stream."""
    return EventModel(cfg).feed_layers123(records, depth_maps)


def run(records: np.ndarray, depth_maps: np.ndarray | None, cfg: SnnConfig) -> SnnResult:
    """The whole event pipeline (layers 1-4 + fusion) over a whole record stream."""
    return EventModel(cfg).feed(records, depth_maps)
