"""cocotb testbench of snn_top against a golden vector directory (docs/vectors.md).

Environment (set by test_snn_top.py): SNN_VECTORS (vector directory), SNN_MODE ("ready": back to
back records, sink always ready; "idle": idle cycles on the input and backpressure on the result
sink from fixed patterns; "stress": both random from SNN_SEED), SNN_CORRUPT=1 (corrupt one expected
value: the scoreboard must report exactly that mismatch). A vector directory with arrival.bin is
replayed clock-exactly, ignoring s_rec_ready, and the RTL's drops must equal the FIFO model's.

One coroutine steps the clock and calls the driver, the sink and the monitor once per edge (cheaper
than three coroutines at 640 x 480); the monitor turns result beats into transactions and the
scoreboard compares them with the expected epochs, field by field and bin by bin.
"""

from __future__ import annotations

import itertools
import json
import os
import random
import time
from collections.abc import Iterator
from dataclasses import dataclass

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import RisingEdge

from pymodel.config import RecordKind
from pymodel.snn import fifo_model
from pymodel.snn.records import tick_records
from pymodel.snn.vectors import read_vectors
from verif.common.cfg_ports import drive_cfg_ports
from verif.common.snn_io import (
    compare_epoch,
    decode_hist,
    decode_result,
    depth_beats,
    driver_plan,
    pack_records,
)

IDLE_PATTERN = [1, 1, 0, 1, 0, 0, 1, 1, 1, 0]  # 1 = offer a record this clock
READY_PATTERN = [1, 0, 0, 1, 1, 0, 1, 0]


class Scoreboard:
    """Compares each received epoch with the expected one; collects every mismatch."""

    def __init__(self, vec, corrupt: bool):
        self.epochs = vec.epochs.copy()
        self.hist_rows = vec.hist_rows.copy()
        self.hist_cols = vec.hist_cols.copy()
        self.corrupted: str | None = None
        if corrupt:
            e = len(self.epochs) // 2
            self.epochs["n_spikes_v"][e] += 1
            self.corrupted = f"epoch {int(self.epochs['epoch'][e])}: n_spikes_v"
        self.n = 0
        self.errors: list[str] = []

    def check(self, got, hist_r, hist_c) -> None:
        if self.n >= len(self.epochs):
            self.errors.append(f"unexpected extra epoch result {int(got['epoch'])}")
            return
        e = self.n
        self.errors += compare_epoch(got, self.epochs[e], (hist_r, hist_c), (self.hist_rows[e], self.hist_cols[e]))
        self.n += 1


class RecordDriver:
    """Offers records (and writes depth maps at DEPTH markers when the core is idle)."""

    def __init__(self, dut, vec, pattern: Iterator[int], respect_ready: bool):
        self.dut, self.vec, self.cfg = dut, vec, vec.config
        self.pattern, self.respect_ready = pattern, respect_ready
        self.items = driver_plan(vec)
        self.pos = 0
        self.offering = False
        self.beats: list[tuple[int, int, int]] = []
        self.beat_pos = 0
        self.accept_edges: list[int] = []
        self.last_accept = -10
        self.valid_driven = False
        self.hold_t: int | None = None  # if set, offer no record with t >= hold_t (a test pauses here)

    @property
    def done(self) -> bool:
        return self.pos >= len(self.items) and not self.offering

    def step(self, edge: int) -> None:
        """Called right after a rising edge: account for what the DUT took, set the next inputs."""
        dut = self.dut
        if self.offering:
            if self.respect_ready and not int(dut.s_rec_ready.value):
                return  # not taken: keep offering the same record
            self.offering = False
            self.accept_edges.append(edge)
            self.last_accept = edge
            self.pos += 1
        if self.beats:
            if self.beat_pos < len(self.beats):
                self._beat()
                return
            dut.dw_valid.value = 0
            self.beats = []
            self.pos += 1
        if self.valid_driven:
            dut.s_rec_valid.value = 0
            self.valid_driven = False
        if self.pos >= len(self.items):
            return
        what, arg = self.items[self.pos]
        if what == "depth":
            if edge - self.last_accept >= 3 and int(dut.st_idle.value):
                self.beats = depth_beats(self.vec.depth_maps[arg], self.cfg)
                self.beat_pos = 0
                self._beat()
            return
        if self.hold_t is not None and (arg >> 3) & 0xFFFFFFFF >= self.hold_t:
            return
        # a host with flow control: offer only when the FIFO surely has room on the next edge
        # (level is the count before the last edge; at most one record was added since)
        if int(dut.st_fifo_level.value) <= self.cfg.fifo_depth - 2 and next(self.pattern):
            dut.s_rec_valid.value = 1
            dut.s_rec_data.value = arg
            self.offering = True
            self.valid_driven = True

    def _beat(self) -> None:
        r, cb, codes = self.beats[self.beat_pos]
        self.dut.dw_valid.value = 1
        self.dut.dw_row.value = r
        self.dut.dw_cblk.value = cb
        self.dut.dw_codes.value = codes
        self.beat_pos += 1


class ResultMonitor:
    """Turns result handshakes into (epoch record, row histogram, column histogram, edge).

    `core` is the snn_top instance whose st_epoch_end_cycles is read (the DUT itself, or the core
    inside snn_axil_top, where the counter is a register).
    """

    def __init__(self, dut, cfg, ready: Iterator[int], core=None):
        self.dut, self.cfg, self.ready = dut, cfg, ready
        self.core = dut if core is None else core
        self.items: list[tuple[np.void, np.ndarray, np.ndarray, int]] = []
        self.close_cycles: list[int] = []
        self._pending_cycles = False
        self._ready = 0

    def step(self, edge: int) -> None:
        dut = self.dut
        if self._pending_cycles:
            self.close_cycles.append(int(self.core.st_epoch_end_cycles.value))
            self._pending_cycles = False
        if self._ready and int(dut.m_res_valid.value):
            got = decode_result(int(dut.m_res_data.value))
            hr = decode_hist(int(dut.dbg_hist_rows.value), self.cfg.row_bins)
            hc = decode_hist(int(dut.dbg_hist_cols.value), self.cfg.col_bins)
            self.items.append((got, hr, hc, edge))
            self._pending_cycles = True
        r = next(self.ready)
        if r != self._ready:
            dut.m_res_ready.value = r
            self._ready = r


async def reset_snn_top(dut, cfg, clock_impl: str = "py") -> None:
    """Clock, idle inputs (those `dut` has), the cfg_* ports of a bare snn_top (or of the replay
    harness) from `cfg`, 3 clocks of reset.

    `clock_impl` "gpi" toggles the clock in cocotb's C++ layer instead of a Python task: no Python
    per clock, but cocotb then needs inertial writes to be race-free, so it is for the replay
    harness, whose test writes only rst and go (test_file_source_equals_cocotb_driver checks that
    its edges equal the driver's), not for the driver, which writes on every clock."""
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns", impl=clock_impl).start())
    for name in ("s_rec_valid", "s_rec_data", "dw_valid", "dw_row", "dw_cblk", "dw_codes", "m_res_ready",
                 "st_clear", "go"):
        if hasattr(dut, name):
            getattr(dut, name).value = 0
    drive_cfg_ports(dut, cfg)
    dut.rst.value = 1
    for _ in range(3):
        await RisingEdge(dut.clk)
    dut.rst.value = 0


async def wait_init_done(dut) -> int:
    """Clocks until st_init_done: the block-RAM clear after reset."""
    n = 0
    while not int(dut.st_init_done.value):
        await RisingEdge(dut.clk)
        n += 1
    return n


@cocotb.test()
async def run_vectors(dut):
    vec = read_vectors(os.environ["SNN_VECTORS"])
    await reset_snn_top(dut, vec.config)
    await stream_and_check(dut, dut, vec)


async def stream_and_check(dut, core, vec) -> None:
    """Stream the vector directory into `dut` (after reset) and check every epoch and status counter.

    `core` is the snn_top whose status counters are read (dut itself, or snn_axil_top's u_core).
    Environment: SNN_MODE, SNN_SEED, SNN_CORRUPT (module docstring).
    """
    cfg = vec.config
    mode = os.environ.get("SNN_MODE", "ready")
    seed = int(os.environ.get("SNN_SEED", "0"))
    rng = random.Random(seed)
    init = await wait_init_done(dut)
    assert int(core.st_block_rows.value) == fifo_model.geometry(cfg)["br"], "BR of RTL and model differ"
    assert int(core.st_block_cols.value) == fifo_model.geometry(cfg)["bc"], "BC of RTL and model differ"
    dut._log.info("init clear took %d edges (model %d)", init, fifo_model.init_cycles(cfg))

    drop_mode = vec.arrival is not None
    if mode == "ready" or drop_mode:
        in_pat: Iterator[int] = itertools.repeat(1)
        ready_pat: Iterator[int] = itertools.repeat(1)
    elif mode == "idle":
        in_pat, ready_pat = itertools.cycle(IDLE_PATTERN), itertools.cycle(READY_PATTERN)
    else:
        in_pat = iter(lambda: int(rng.random() < 0.7), 2)
        ready_pat = iter(lambda: int(rng.random() < 0.5), 2)
    mon = ResultMonitor(dut, cfg, ready_pat, core)
    edge = 0
    accept_edges: list[int] | None = None
    wall = cpu = 0.0
    if drop_mode:
        await _drive_arrivals(dut, vec, mon)
    else:
        drv = RecordDriver(dut, vec, in_pat, respect_ready=True)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        timeout = replay_timeout(vec)
        while not (drv.done and len(mon.items) >= len(vec.epochs) and int(dut.st_idle.value)):
            await RisingEdge(dut.clk)
            edge += 1
            drv.step(edge)
            mon.step(edge)
            assert edge < timeout, f"timeout: {len(mon.items)} of {len(vec.epochs)} epochs after {edge} edges"
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        accept_edges = drv.accept_edges
    for _ in range(3):
        await RisingEdge(dut.clk)
        mon.step(edge)
    observed = Observed(mon.items, mon.close_cycles, accept_edges, edge, wall, cpu)
    check_observed(dut, core, vec, "drop" if drop_mode else mode, observed)


def replay_timeout(vec) -> int:
    """Clocks after which a replay of `vec` is considered hung."""
    cfg = vec.config
    return 200 * len(vec.records) + 50 * fifo_model.close_cycles(cfg, False) * (len(vec.epochs) + 2) \
        + 4 * cfg.height * cfg.width + 10_000


@dataclass
class Observed:
    """What one run showed: result beats (epoch record, row and column histograms, handshake edge),
    the epoch-end cycles read after each, the edges a record was accepted on (back-to-back runs),
    the edges until the end, and the wall and CPU seconds of the streaming."""

    items: list[tuple[np.void, np.ndarray, np.ndarray, int]]
    close_cycles: list[int]
    accept_edges: list[int] | None
    edges: int
    wall_s: float
    cpu_s: float


def check_observed(dut, core, vec, mode: str, obs: Observed) -> None:
    """Every check of a run against the vector directory: epochs and histograms bit for bit, epoch-end
    cycles, the service model edge for edge (back to back), status counters; writes SNN_METRICS.

    `mode` is SNN_MODE ("ready", "idle", "stress") or "drop" for a clock-exact arrival replay.
    """
    cfg = vec.config
    drop_mode = mode == "drop"
    if os.environ.get("SNN_OBSERVED"):  # for tests that compare two runs clock for clock
        with open(os.environ["SNN_OBSERVED"], "w") as f:
            json.dump({"accept_edges": obs.accept_edges, "result_edges": [it[3] for it in obs.items],
                       "close_cycles": obs.close_cycles}, f)
    sb = Scoreboard(vec, os.environ.get("SNN_CORRUPT") == "1")
    for got, hr, hc, _ in obs.items:
        sb.check(got, hr, hc)
    if sb.n != len(vec.epochs):
        sb.errors.append(f"{sb.n} epochs received, {len(vec.epochs)} expected")

    # cycle costs of every epoch close are the model's constants
    want_cycles = [fifo_model.close_cycles(cfg, int(e["n_events"]) == 0) for e in vec.epochs]
    # (exact with an always-ready result sink; backpressure can only add waiting clocks)
    sink_stalls = mode not in ("ready", "drop")
    close_cycles = obs.close_cycles
    bad = [(g, w) for g, w in zip(close_cycles, want_cycles) if (g < w if sink_stalls else g != w)]
    if bad or len(close_cycles) < len(want_cycles) - 1:
        sb.errors.append(f"epoch-end cycles {close_cycles[:8]}..., model {want_cycles[:8]}...")
    if mode == "ready":
        # the service model: replaying the accept edges must give the same result handshake edges
        assert obs.accept_edges is not None
        acc = np.asarray(obs.accept_edges, np.int64)
        driven = _driven_records(vec)
        tr = fifo_model.simulate(driven, acc, cfg)
        model_hs = [int(e) + fifo_model.close_cycles(cfg, bool(em)) for e, em in zip(tr.close_edges, tr.close_empty)]
        got_hs = [it[3] for it in obs.items]
        if model_hs != got_hs:
            sb.errors.append(f"result handshake edges {got_hs[:6]}..., service model {model_hs[:6]}...")
        dut._log.info("records %d, edges %d", len(acc), obs.edges)
        if os.environ.get("SNN_METRICS"):
            # clocks per record while the core was taking records: from the first record after the
            # last depth-map write to the last result, minus the epoch closes, over those records
            depth_at = np.nonzero(driven["kind"] == RecordKind.DEPTH)[0]
            first = int(depth_at[-1]) + 1 if depth_at.size else 0
            span = got_hs[-1] - int(acc[first])
            closing = sum(fifo_model.close_cycles(cfg, bool(em)) + 1
                          for ce, em in zip(tr.close_edges, tr.close_empty) if ce >= acc[first])
            metrics = {
                "records": len(acc), "edges": obs.edges, "sim_wall_s": obs.wall_s, "sim_cpu_s": obs.cpu_s,
                "cycles_per_record": (span - closing) / (len(acc) - first),
                "close_cycles_full": max(close_cycles), "close_cycles_min": min(close_cycles),
                "events_per_epoch_min": int(vec.epochs["n_events"].min()),
            }
            with open(os.environ["SNN_METRICS"], "w") as f:
                json.dump(metrics, f)
    n_ev = int(np.count_nonzero(vec.records["kind"] == RecordKind.EVENT))
    if not drop_mode:
        if int(core.st_events_in.value) != n_ev or int(core.st_records_dropped.value) != 0:
            sb.errors.append(f"status: events_in {int(core.st_events_in.value)} (want {n_ev}), "
                             f"dropped {int(core.st_records_dropped.value)} (want 0)")
    else:
        want = vec.manifest["meta"]["dropped_by_kind"]
        got_ev = int(core.st_events_dropped.value)
        got_all = int(core.st_records_dropped.value)
        if got_ev != want["event"] or got_all != sum(want.values()):
            sb.errors.append(f"drops: events {got_ev}, all {got_all}; model {want}")
        dut._log.info("dropped %d records (%d events), model %s", got_all, got_ev, want)
    if int(core.st_epochs.value) != len(vec.epochs):
        sb.errors.append(f"status: {int(core.st_epochs.value)} epochs, want {len(vec.epochs)}")

    for msg in sb.errors[:20]:
        dut._log.error(msg)
    if sb.corrupted is not None:
        hits = [m for m in sb.errors if m.startswith(sb.corrupted)]
        assert len(sb.errors) == 1 and len(hits) == 1, f"scoreboard missed the corrupted value: {sb.errors[:5]}"
        dut._log.info("scoreboard caught the corrupted value: %s", hits[0])
        return
    assert not sb.errors, f"{len(sb.errors)} mismatches, first: {sb.errors[0]}"
    dut._log.info("%d epochs bit-exact (%d with a layer-3 position)", sb.n, int(vec.epochs["l3_valid"].sum()))


def _driven_records(vec) -> np.ndarray:
    """The record sequence the driver actually sent (with the TICKs it put before DEPTH markers)."""
    recs = vec.records
    at = np.nonzero(recs["kind"] == RecordKind.DEPTH)[0]
    if vec.config.epoch_mode != "time" or not at.size:
        return recs
    return np.insert(recs, at, tick_records(recs["t"][at].tolist()))


async def _drive_arrivals(dut, vec, mon: ResultMonitor) -> None:
    """Clock-exact replay of arrival.bin (a sensor: s_rec_ready is ignored)."""
    recs, arrival = vec.records, vec.arrival.astype(np.int64)
    start = 0
    if len(recs) and recs["kind"][0] == RecordKind.DEPTH and int(recs["lanes"][0, 0]) < len(vec.depth_maps):
        for r, cb, codes in depth_beats(vec.depth_maps[int(recs["lanes"][0, 0])], vec.config):
            dut.dw_valid.value, dut.dw_row.value, dut.dw_cblk.value, dut.dw_codes.value = 1, r, cb, codes
            await RisingEdge(dut.clk)
        dut.dw_valid.value = 0
    assert not np.any(recs["kind"][1:] == RecordKind.DEPTH), "arrival replay supports a DEPTH record only first"
    words = pack_records(recs)
    await RisingEdge(dut.clk)
    edge = 0
    i = start
    # edge numbering: the record with arrival a is sampled on local edge a - arrival[0] + 1
    base = int(arrival[0]) - 1 if len(arrival) else 0
    while i < len(recs) or len(mon.items) < len(vec.epochs) or not int(dut.st_idle.value):
        if i < len(recs) and arrival[i] - base == edge + 1:
            dut.s_rec_valid.value = 1
            dut.s_rec_data.value = words[i]
            i += 1
        else:
            dut.s_rec_valid.value = 0
        await RisingEdge(dut.clk)
        edge += 1
        mon.step(edge)
        assert edge < int(arrival[-1] - base) + 10 * fifo_model.close_cycles(vec.config, False) * (len(vec.epochs) + 2) \
            + 100_000, "timeout in arrival replay"
    dut.s_rec_valid.value = 0
