"""Cycle-level model of the RTL's input FIFO and record service: which records get dropped.

A sensor cannot be stalled, so the hardware drops a record that finds its input FIFO full
(docs/fixed_point.md 9). Whether that happens depends on when records arrive and how long the core
is busy, so the golden model needs the RTL's exact service times to reproduce its drop decisions.
This module is that timing, clock for clock (rtl/record_fifo.v, rtl/snn_top.v; docs/rtl.md):

- FIFO: on a rising edge a record is written iff it is offered and the block RAM holds fewer than
  `fifo_depth` records (the count before the edge); the output register loads the oldest stored
  record iff it is empty or being taken; capacity is therefore fifo_depth + 1.
- Service: while the controller runs, it takes one record per clock. Before taking a record in
  time mode, it checks whether the record's t reached the open epoch's end; if so it closes the
  epoch instead (the record stays at the head). In count mode it closes right after the record that
  completes the epoch, or after a TICK. A close decided on edge e occupies the core until edge
  e + 1 + close_cycles (the first edge it can take a record again).
- close_cycles(cfg, empty) is the measured constant of snn_top (asserted by verif/snn_top): an
  epoch without layer-1 events skips the raster scan of the counters (they are all zero).

The result stream is assumed to be always ready (a stalled result sink stalls the core and is not
modelled); the RTL tests that use backpressure do not overload the FIFO.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from pymodel.config import COORD_BITS, RecordKind, SnnConfig


def geometry(cfg: SnnConfig) -> dict[str, int]:
    """Block geometry of the banked memories (mirror of rtl/snn_geometry.vh): the smallest divisor
    in [span, 2 span) with a power-of-two quotient, else span with the last block padded."""

    def pick(n: int, span: int) -> int:
        best = span
        for d in range(2 * span - 1, span - 1, -1):
            q = n // d
            if n % d == 0 and q & (q - 1) == 0:
                best = d
        return best

    br, bc = pick(cfg.height, cfg.span), pick(cfg.width, cfg.span)
    nrb, ncb = -(-cfg.height // br), -(-cfg.width // bc)
    return {"br": br, "bc": bc, "nrb": nrb, "ncb": ncb, "nwords": nrb * ncb}


# threshold_unit: start edge -> done pulse (2 x 32-step dividers, 4 multiplies, sums, tables)
THR_LATENCY = 40


def tracker_latency(cfg: SnnConfig) -> int:
    """epoch_tracker's fixed latency (its header: 1 + (2*L4_SQ_BITS+1) + 1 + (2*COORD_BITS+1))."""
    n = max(cfg.row_bins, cfg.col_bins)
    sq_bits = 1 if n <= 2 else math.ceil(math.log2(n))
    return 1 + (2 * sq_bits + 1) + 1 + (2 * COORD_BITS + 1)


def scan_cycles(cfg: SnnConfig) -> int:
    """Extra clocks of a full epoch-end scan over the empty-epoch fast path."""
    return geometry(cfg)["nwords"] + max(cfg.row_bins, cfg.col_bins) + 4


def close_cycles(cfg: SnnConfig, empty: bool) -> int:
    """Clocks the core spends on one epoch close (S_CLOSE .. result handshake, result sink ready)."""
    base = 1 + THR_LATENCY + 2 + tracker_latency(cfg) + 2
    return base if empty else base + scan_cycles(cfg)


def init_cycles(cfg: SnnConfig) -> int:
    """Clocks after reset before the core takes records (the power-up clear of every memory)."""
    return geometry(cfg)["nwords"] + 4


@dataclass
class FifoTrace:
    accepted: np.ndarray  # bool per record: written into the FIFO
    take_edge: np.ndarray  # int64 per record: edge on which the core took it (-1: dropped)
    close_edges: np.ndarray  # int64 per epoch close: the edge the close was decided
    close_empty: np.ndarray  # bool per epoch close
    end_edge: int  # first edge at which everything was served

    def dropped_by_kind(self, records: np.ndarray) -> dict[str, int]:
        names = {v: k.lower() for k, v in vars(RecordKind).items() if k.isupper()}
        out = {name: 0 for name in names.values()}
        kinds, counts = np.unique(records["kind"][~self.accepted], return_counts=True)
        for k, n in zip(kinds.tolist(), counts.tolist()):
            out[names.get(k, f"kind{k}")] = n
        return out


@nb.njit(cache=True, nogil=True)
def _simulate(kind, t, lanes, arrival, depth, count_mode, epoch_us, epoch_events, width, height,
              pol_on, pol_off, c_empty, c_full, accepted, take_edge, close_edges, close_empty):
    n = kind.shape[0]
    queue = np.empty(n, np.int64)  # indices of written records, in order
    q_wr = 0  # records written
    q_ld = 0  # records loaded into the output register
    out_valid = False
    out_idx = 0
    next_act = 0
    epoch_end = epoch_us
    n_l1 = 0
    n_close = 0
    i = 0  # next record to arrive
    e = arrival[0] if n > 0 else 0
    while True:
        ram_count = q_wr - q_ld
        if i >= n and ram_count == 0 and not out_valid and e >= next_act:
            break
        if ram_count == 0 and not out_valid and i < n and arrival[i] > e:
            e = arrival[i]  # nothing to do until the next arrival
            continue
        pop = False
        close = False
        if e >= next_act and out_valid:
            r = out_idx
            if (not count_mode) and t[r] >= epoch_end:
                close = True
            else:
                pop = True
                take_edge[r] = e
                k = kind[r]
                if k == 0:
                    x = lanes[r, 0]
                    y = lanes[r, 1]
                    p = lanes[r, 2] & 1
                    if x < width and y < height and ((p == 1 and pol_on) or (p == 0 and pol_off)):
                        n_l1 += 1
                        if count_mode and n_l1 == epoch_events:
                            close = True
                elif k == 4 and count_mode:
                    close = True
        if close:
            close_edges[n_close] = e
            close_empty[n_close] = n_l1 == 0
            n_close += 1
            next_act = e + 1 + (c_empty if n_l1 == 0 else c_full)
            n_l1 = 0
            if not count_mode:
                epoch_end += epoch_us
        elif pop:
            next_act = e + 1
        push = i < n and arrival[i] == e
        load = ((not out_valid) or pop) and ram_count > 0
        if push:
            if ram_count < depth:
                accepted[i] = True
                queue[q_wr] = i
                q_wr += 1
            i += 1
        if load:
            out_idx = queue[q_ld]
            q_ld += 1
            out_valid = True
        elif pop:
            out_valid = False
        e += 1
    return n_close, e


def simulate(records: np.ndarray, arrival: np.ndarray, cfg: SnnConfig) -> FifoTrace:
    """Replay `records` offered on rising edges `arrival` (strictly increasing) through the RTL timing.

    Edge numbers are relative: edge 0 may be any edge at which the core is idle and running.
    """
    arrival = np.asarray(arrival, np.int64)
    n = records.shape[0]
    if arrival.shape != (n,):
        raise ValueError(f"arrival has shape {arrival.shape}, expected ({n},)")
    if n > 1 and np.any(np.diff(arrival) <= 0):
        raise ValueError("arrival edges must be strictly increasing (one record per clock at most)")
    accepted = np.zeros(n, np.bool_)
    take = np.full(n, -1, np.int64)
    n_max = n + 2 + (int(records["t"].max()) // cfg.epoch_us + 2 if n and cfg.epoch_mode == "time" else 0)
    close_edges = np.zeros(n_max, np.int64)
    close_empty = np.zeros(n_max, np.bool_)
    n_close, end = _simulate(
        records["kind"].astype(np.int64), records["t"].astype(np.int64), records["lanes"].astype(np.int64),
        arrival, cfg.fifo_depth, cfg.epoch_mode == "count", cfg.epoch_us, cfg.epoch_events, cfg.width,
        cfg.height, cfg.polarity in ("on", "both"), cfg.polarity in ("off", "both"),
        close_cycles(cfg, True), close_cycles(cfg, False), accepted, take, close_edges, close_empty,
    )
    return FifoTrace(accepted, take, close_edges[:n_close], close_empty[:n_close], int(end))


def accepted_mask(records: np.ndarray, arrival: np.ndarray, cfg: SnnConfig) -> np.ndarray:
    """The records that the RTL's FIFO takes (the rest are dropped and counted)."""
    return simulate(records, arrival, cfg).accepted
