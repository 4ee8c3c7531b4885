"""cocotb testbench of snn_axil_top: the register block through AXI4-Lite (cocotbext-axi) and the core.

Environment (set by test_snn_axil_top.py): SNN_BUILD_CONFIG (JSON of the build's SnnConfig: the
reset values), SNN_VECTORS (vectors made with a NON-default run-time configuration of that build),
SNN_VECTORS_DEFAULT (vectors of the build configuration itself, time mode), SNN_SKIP_CONFIG=1
(negative control: the run-time configuration is not written, so runtime_config must fail). Three
tests:
- registers: reset values of every register, read-back with byte strobes, SLVERR for unmapped
  offsets, read-only registers, refused values and writes while APPLY is pending; SOFT_RESET loads
  the shadow set into the core.
- runtime_config: the run-time configuration of SNN_VECTORS is written through AXI, SOFT_RESET,
  then the stream is checked bit for bit against the golden model (tb_snn_top's scoreboard), the
  status registers against the core's counters, and CLEAR_COUNTERS.
- apply_at_boundary: EPOCH_US is written and applied while epoch 2 is open: epoch 2 keeps the old
  length and is bit-exact, epoch 3 on has the new one, APPLY stays pending until that boundary.
"""

from __future__ import annotations

import itertools
import json
import logging
import os
import random

import cocotb
from cocotb.triggers import RisingEdge
from cocotbext.axi import AxiLiteBus, AxiLiteMaster, AxiResp

from pymodel import regmap
from pymodel.config import SnnConfig
from pymodel.snn.vectors import read_vectors
from verif.common.snn_io import compare_epoch
from verif.snn_top.tb_snn_top import (
    RecordDriver,
    ResultMonitor,
    reset_snn_top,
    stream_and_check,
    wait_init_done,
)

OKAY, SLVERR = AxiResp.OKAY, AxiResp.SLVERR


def build_cfg() -> SnnConfig:
    return SnnConfig.from_dict(json.loads(os.environ["SNN_BUILD_CONFIG"]), "SNN_BUILD_CONFIG")


class Regs:
    """32-bit register access by name over AXI4-Lite."""

    def __init__(self, dut, cfg: SnnConfig):
        self.axil = AxiLiteMaster(AxiLiteBus.from_prefix(dut, "s_axil"), dut.clk, dut.rst)
        logging.getLogger(f"cocotb.{dut._name}.s_axil").setLevel(logging.WARNING)  # one line per access
        self.clk = dut.clk
        self.by_name = {r.name: r for r in regmap.all_registers(cfg)}

    def off(self, name: str) -> int:
        return self.by_name[name].offset

    async def write(self, off: int, value: int):
        return (await self.axil.write(off, (value & 0xFFFFFFFF).to_bytes(4, "little"))).resp

    async def read(self, off: int) -> tuple[int, AxiResp]:
        r = await self.axil.read(off, 4)
        return int.from_bytes(r.data, "little"), r.resp

    async def get(self, name: str) -> int:
        value, resp = await self.read(self.off(name))
        assert resp == OKAY, f"read {name}: {resp}"
        return value

    async def put(self, name: str, value: int) -> None:
        resp = await self.write(self.off(name), value)
        assert resp == OKAY, f"write {name} = {value:#x}: {resp}"

    async def configure(self, run: SnnConfig) -> None:
        """Every writable run-time register and DEPTH_LUT entry for `run`, then SOFT_RESET."""
        for name, value in regmap.runtime_values(run).items():
            if self.by_name[name].access == "RW":
                await self.put(name, value)
            else:  # fixed in this build: it must already hold the value
                assert await self.get(name) == value, f"{name} is read only here and differs from the run"
        for q, term in enumerate(run.depth_lut):
            await self.put(f"DEPTH_LUT_{q}", term)
        await self.soft_reset()

    async def soft_reset(self) -> None:
        """SOFT_RESET, then wait until the core's reset is surely over (init_done is low from then)."""
        await self.put("CTRL", regmap.CTRL_SOFT_RESET)
        for _ in range(regmap.SOFT_RESET_CYCLES + 3):
            await RisingEdge(self.clk)


async def _start(dut, cfg: SnnConfig) -> Regs:
    await reset_snn_top(dut, cfg)
    regs = Regs(dut, cfg)
    await wait_init_done(dut)
    return regs


def _legal(r: regmap.Reg, rng: random.Random) -> int:
    if r.name.startswith("CNN_PERIOD"):
        return 1 << rng.randrange(0, 17)
    return rng.randrange(1, 1 << r.width)


@cocotb.test()
async def registers(dut):
    cfg = build_cfg()
    regs = await _start(dut, cfg)
    rng = random.Random(5)
    errors: list[str] = []
    status_now = {"STATUS": regmap.STATUS_INIT_DONE | regmap.STATUS_IDLE}
    for r in regmap.all_registers(cfg):  # reset values
        value, resp = await regs.read(r.offset)
        want = status_now.get(r.name, r.reset)
        if resp != OKAY or value != want:
            errors.append(f"{r.name} @ {r.offset:#05x}: read {value:#x} {resp}, want {want:#x} OKAY")
    mapped = {r.offset for r in regmap.all_registers(cfg)}
    for off in (0x088, 0x0F0, 0x120, 0x3FC, regmap.DEPTH_LUT_BASE + 4 * len(cfg.depth_lut), 0xFFC):
        assert off not in mapped
        value, resp = await regs.read(off)
        if resp != SLVERR or value != 0:
            errors.append(f"unmapped read {off:#05x}: {value:#x} {resp}, want 0 SLVERR")
        if (resp := await regs.write(off, 0x1234)) != SLVERR:
            errors.append(f"unmapped write {off:#05x}: {resp}, want SLVERR")
    for r in regmap.all_registers(cfg):  # read-only registers refuse writes and keep their value
        if r.access != "RO":
            continue
        before, _ = await regs.read(r.offset)
        resp = await regs.write(r.offset, ~before)
        after, _ = await regs.read(r.offset)
        if resp != SLVERR or after != before:
            errors.append(f"RO {r.name}: write gave {resp}, value {before:#x} -> {after:#x}")
    written: dict[str, int] = {}
    for r in regmap.all_registers(cfg):  # read-write: read-back, bits above the width ignored
        if r.access != "RW":
            continue
        v = _legal(r, rng)
        high = (
            0
            if r.width == 32 or r.name.startswith("CNN_PERIOD")
            else (rng.randrange(1, 1 << (32 - r.width)) << r.width)
        )
        resp = await regs.write(r.offset, v | high)
        got = await regs.get(r.name)
        if resp != OKAY or got != v:
            errors.append(f"RW {r.name}: wrote {v | high:#x} ({resp}), read {got:#x}, want {v:#x}")
        written[r.name] = v
    # byte strobes: one byte of GATE_PX_SQ
    gate = regs.off("GATE_PX_SQ")
    await regs.put("GATE_PX_SQ", 0x11223344)
    resp = (await regs.axil.write(gate + 2, bytes([0xAB]))).resp
    if resp != OKAY or await regs.get("GATE_PX_SQ") != 0x11AB3344:
        errors.append(f"byte strobe: {resp}, GATE_PX_SQ = {await regs.get('GATE_PX_SQ'):#x}, want 0x11ab3344")
    written["GATE_PX_SQ"] = 0x11AB3344
    # refused values change nothing
    for name, bad in (
        ("EPOCH_US", 0),
        ("EPOCH_EVENTS", 0),
        ("CNN_PERIOD_FAR", 3),
        ("CNN_PERIOD_NEAR", 0),
        ("CNN_PERIOD_FAR", 1 << 17),
    ):
        resp = await regs.write(regs.off(name), bad)
        if resp != SLVERR or await regs.get(name) != written[name]:
            errors.append(f"refused value {name} = {bad:#x}: {resp}, now {await regs.get(name):#x}")
    # the core still runs the reset set; APPLY is pending while no epoch closes (no records)
    core = dut.u_core
    if int(core.cfg_gate_px_sq.value) != cfg.gate_px_sq:
        errors.append("a shadow write reached the core without APPLY")
    await regs.put("CTRL", regmap.CTRL_APPLY)
    for name in ("CTRL", "STATUS"):
        if not await regs.get(name) & regmap.STATUS_APPLY_PENDING:
            errors.append(f"{name} bit 2 (apply pending) not set after APPLY")
    if (resp := await regs.write(regs.off("HOLD_COUNT"), 1)) != SLVERR:
        errors.append(f"write while APPLY pending: {resp}, want SLVERR")
    if await regs.get("HOLD_COUNT") != written["HOLD_COUNT"]:
        errors.append("a refused write while APPLY pending changed HOLD_COUNT")
    # SOFT_RESET loads the shadow set, clears the pending APPLY and restarts the core
    await regs.soft_reset()
    await wait_init_done(dut)
    if await regs.get("CTRL") != 0:
        errors.append("CTRL not 0 after SOFT_RESET")
    for name, value in written.items():
        if name.startswith("DEPTH_LUT_"):
            q = int(name.rsplit("_", 1)[1])
            got = (int(core.cfg_depth_lut.value) >> (q * 9)) & 0x1FF
        else:
            got = int(getattr(core, f"cfg_{name.lower()}").value)
        if got != value:
            errors.append(f"after SOFT_RESET the core's cfg_{name.lower()} = {got:#x}, want {value:#x}")
    for msg in errors[:20]:
        dut._log.error(msg)
    assert not errors, f"{len(errors)} register errors, first: {errors[0]}"
    dut._log.info(
        "registers: %d mapped, reset values, strobes, SLVERR cases and SOFT_RESET load ok", len(mapped)
    )


@cocotb.test()
async def runtime_config(dut):
    cfg = build_cfg()
    vec = read_vectors(os.environ["SNN_VECTORS"])
    run = vec.config
    regmap.check_runtime(cfg, run)
    regs = await _start(dut, cfg)
    if os.environ.get("SNN_SKIP_CONFIG") == "1":  # negative control: the build's values stay active
        await regs.soft_reset()
    else:
        await regs.configure(run)
    await stream_and_check(dut, dut.u_core, vec)  # waits for init, streams, checks every epoch
    core = dut.u_core
    stat = {r.name: r for r in regmap.registers(cfg) if r.offset >= 0x100}
    errors = []
    for name in stat:
        got = await regs.get(name)
        want = int(getattr(core, f"st_{name.lower()}").value)
        if got != want:
            errors.append(f"{name} reads {got}, the core's counter is {want}")
    if await regs.get("EPOCHS") != len(vec.epochs) or await regs.get("EVENTS_IN") == 0:
        errors.append(
            f"EPOCHS {await regs.get('EPOCHS')} (want {len(vec.epochs)}), EVENTS_IN "
            f"{await regs.get('EVENTS_IN')}"
        )
    await regs.put("CTRL", regmap.CTRL_CLEAR_COUNTERS)
    for name in stat:
        if (v := await regs.get(name)) != 0:
            errors.append(f"{name} = {v} after CLEAR_COUNTERS")
    assert not errors, f"{len(errors)} status errors, first: {errors[0]}"
    dut._log.info(
        "run-time configuration through AXI4-Lite: %d epochs bit-exact, status registers ok", len(vec.epochs)
    )


@cocotb.test()
async def apply_at_boundary(dut):
    cfg = build_cfg()
    vec = read_vectors(os.environ["SNN_VECTORS_DEFAULT"])
    assert vec.config == cfg and cfg.epoch_mode == "time"
    regs = await _start(dut, cfg)
    drv = RecordDriver(dut, vec, itertools.repeat(1), respect_ready=True)
    mon = ResultMonitor(dut, cfg, itertools.repeat(1), dut.u_core)
    new_us = cfg.epoch_us // 2 + 3
    edge = 0
    core = dut.u_core

    async def run_until(cond, limit: int = 200_000) -> None:
        nonlocal edge
        start = edge
        while not cond():
            await RisingEdge(dut.clk)
            edge += 1
            drv.step(edge)
            mon.step(edge)
            assert edge - start < limit, "timeout"

    # epoch 2 open and half fed, the rest held back: it cannot close while the host writes
    drv.hold_t = 2 * cfg.epoch_us + cfg.epoch_us // 2
    await run_until(
        lambda: (
            int(core.st_epochs.value) == 2
            and not drv.offering
            and int(dut.st_idle.value)
            and drv.items[drv.pos][0] == "rec"
        )
    )
    await regs.put("EPOCH_US", new_us)
    await regs.put("CTRL", regmap.CTRL_APPLY)
    assert await regs.get("CTRL") & regmap.STATUS_APPLY_PENDING, "APPLY not pending inside epoch 2"
    assert await regs.get("EPOCH_US") == new_us, "shadow EPOCH_US not read back"
    assert int(core.cfg_epoch_us.value) == cfg.epoch_us, "EPOCH_US reached the core before the boundary"
    assert int(core.st_epochs.value) == 2, "epoch 2 closed while the host was writing"
    drv.hold_t = None
    await run_until(lambda: int(core.st_epochs.value) >= 3)  # the handshake edge of epoch 2
    assert int(core.cfg_epoch_us.value) == new_us, "EPOCH_US not applied at the boundary after epoch 2"
    await run_until(lambda: not drv.offering)
    assert not await regs.get("CTRL") & regmap.STATUS_APPLY_PENDING, "APPLY still pending after the boundary"
    await run_until(lambda: drv.done and int(dut.st_idle.value))
    for _ in range(3):
        await RisingEdge(dut.clk)
        mon.step(edge)
    t_end = [int(got["t_end"]) for got, *_ in mon.items]
    want = [
        cfg.epoch_us * (k + 1) if k < 3 else 3 * cfg.epoch_us + (k - 2) * new_us for k in range(len(t_end))
    ]
    assert len(t_end) >= 6 and t_end == want, f"epoch ends {t_end}, want {want}"
    errors = []
    for k in range(3):  # the epochs before the boundary are the golden ones of the old configuration
        got, hr, hc, _ = mon.items[k]
        errors += compare_epoch(got, vec.epochs[k], (hr, hc), (vec.hist_rows[k], vec.hist_cols[k]))
    assert not errors, f"epochs before the boundary differ: {errors[:3]}"
    dut._log.info("EPOCH_US %d -> %d applied at the end of epoch 2: ends %s", cfg.epoch_us, new_us, t_end[:6])
