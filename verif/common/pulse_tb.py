"""A cocotb driver + monitor for blocks that take one transaction and answer with a done pulse.

continuity, fusion and epoch_tracker all work once per epoch: the input side is a start pulse (or
a valid/ready handshake for epoch_tracker) with the transaction on the input pins, the output side
a one-cycle done pulse with the result on the output pins. The driver inserts idle cycles between
transactions from a pattern (itertools.cycle, as in verilog-axis tests), the monitor turns done
pulses into dicts for the scoreboard and measures the latency (accepting edge -> done) of each.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import Event, ReadOnly, RisingEdge

from verif.common.cfg_ports import drive_cfg_ports
from verif.common.tracker_golden import Scoreboard

IDLE_PATTERNS: dict[str, Sequence[int]] = {
    "none": [0],  # back to back: a new transaction in the cycle after done (or while busy)
    "some": [0, 3, 1, 0, 7, 2],  # idle cycles inserted before each transaction
}


async def start_clock_and_reset(dut: Any, inputs: Iterable[str], cfg: Any = None) -> None:
    """10 ns clock, every named input at 0, the cfg_* ports from `cfg`, synchronous reset for 3 cycles."""
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    for name in inputs:
        getattr(dut, name).value = 0
    if cfg is not None:
        drive_cfg_ports(dut, cfg)
    dut.rst.value = 1
    for _ in range(3):
        await RisingEdge(dut.clk)
    dut.rst.value = 0
    await RisingEdge(dut.clk)


async def run_transactions(
    dut: Any,
    items: Sequence[Any],
    drive: Callable[[Any, Any], None],
    read: Callable[[Any], dict[str, int]],
    scoreboard: Scoreboard,
    *,
    start: str,
    done: str,
    ready: str | None = None,
    idle: Sequence[int] = (0,),
    timeout_cycles: int = 1000,
) -> list[int]:
    """Drive every item, compare every result; returns the per-transaction latencies in cycles.

    Without `ready` (start/done blocks) the next start waits for the previous done. With `ready`
    the driver raises `start` (valid) right away and holds it until the handshake completes.
    """
    latencies: list[int] = []
    accepted_edges: list[int] = []
    got_done = Event()
    state = {"cycle": 0, "stop": False}

    async def monitor() -> None:
        while not state["stop"]:
            await RisingEdge(dut.clk)
            state["cycle"] += 1
            await ReadOnly()
            if int(getattr(dut, done).value):
                latencies.append(state["cycle"] - accepted_edges[len(latencies)])
                scoreboard.compare(read(dut))
                got_done.set()
            s = int(getattr(dut, start).value)
            if s and (ready is None or int(getattr(dut, ready).value)):
                accepted_edges.append(state["cycle"] + 1)  # sampled on the next rising edge

    mon = cocotb.start_soon(monitor())
    await RisingEdge(dut.clk)  # the monitor is waiting on the same edges before anything is driven
    idle_cycles = itertools.cycle(idle)
    sig_start = getattr(dut, start)
    for item in items:
        for _ in range(next(idle_cycles)):
            await RisingEdge(dut.clk)
        got_done.clear()
        drive(dut, item)
        sig_start.value = 1
        n_accepted = len(accepted_edges)
        waited = 0
        while True:  # the monitor sees the handshake in ReadOnly, before the edge that takes it
            await RisingEdge(dut.clk)
            waited += 1
            if len(accepted_edges) > n_accepted:
                break
            assert waited < timeout_cycles, f"{ready} stayed low for {timeout_cycles} cycles"
        sig_start.value = 0
        if ready is None:
            waited = 0
            while not got_done.is_set():
                await RisingEdge(dut.clk)
                waited += 1
                assert waited < timeout_cycles, f"no {done} within {timeout_cycles} cycles"
    waited = 0
    while scoreboard.seen < len(items):
        await RisingEdge(dut.clk)
        waited += 1
        assert waited < timeout_cycles, f"no {done} within {timeout_cycles} cycles (last transaction)"
    for _ in range(5):  # nothing may follow the last transaction
        await RisingEdge(dut.clk)
    state["stop"] = True
    await RisingEdge(dut.clk)
    mon.cancel()
    scoreboard.check()
    return latencies
