"""cocotb testbench of threshold_unit against pymodel.snn.thresholds (docs/fixed_point.md 4).

Transactions: (sum_yaw, sum_pitch, n_imu, speed), random with seeds plus the corners (n = 0 keeps
the previous means, extreme sums, negative values that truncate toward zero, saturating F). The
scoreboard checks the means, F_V, F_H, every entry of both threshold tables and the latency.
"""

from __future__ import annotations

import os
import random

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import RisingEdge

from pymodel.gen import load_config
from pymodel.snn.fifo_model import THR_LATENCY
from pymodel.snn.thresholds import f_values, trunc_div
from verif.common.cfg_ports import drive_cfg_ports


def s16(v: int) -> int:
    return v - 65536 if v >= 32768 else v


@cocotb.test()
async def random_epochs(dut):
    cfg = load_config(os.environ["SNN_CONFIG"])
    rng = random.Random(int(os.environ.get("SNN_SEED", "1")))
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    for name in ("start", "sum_yaw", "sum_pitch", "n_imu", "speed"):
        getattr(dut, name).value = 0
    assert len(drive_cfg_ports(dut, cfg)) == 5, "threshold_unit: gains and depth LUT ports"
    dut.rst.value = 1
    await RisingEdge(dut.clk)
    dut.rst.value = 0
    await RisingEdge(dut.clk)
    cases = [(0, 0, 0, 0), (-7, 7, 2, -1), (-32768 * 3, 32767 * 3, 3, 32767), (5, -5, 0, -32768),
             (-(2**31), 2**31 - 1, 65536, 1000), (123456, -654321, 0, 2000), (-1, -1, 1, -1)]
    for _ in range(40):
        n = rng.choice([0, 1, 2, 3, 5, 10, rng.randrange(1, 5000)])
        lo, hi = -32768 * max(n, 1), 32767 * max(n, 1)
        cases.append((rng.randint(lo, hi), rng.randint(lo, hi), n, rng.randint(-32768, 32767)))
    mean_y = mean_p = 0
    lut = cfg.depth_lut
    errors = []
    for sy, sp, n, spd in cases:
        dut.sum_yaw.value = sy & 0xFFFFFFFF
        dut.sum_pitch.value = sp & 0xFFFFFFFF
        dut.n_imu.value = n
        dut.speed.value = spd & 0xFFFF
        dut.start.value = 1
        await RisingEdge(dut.clk)
        dut.start.value = 0
        lat = 0  # edges after the start edge until done is seen (done is high after edge lat - 1)
        while True:
            await RisingEdge(dut.clk)
            lat += 1
            if int(dut.done.value):
                break
        if n:
            mean_y, mean_p = trunc_div(sy, n), trunc_div(sp, n)
        f_v, f_h = f_values(cfg, mean_y, mean_p, spd)
        got = {"mean_yaw": s16(int(dut.mean_yaw.value)), "mean_pitch": s16(int(dut.mean_pitch.value)),
               "f_v": int(dut.f_v.value), "f_h": int(dut.f_h.value), "latency": lat - 1}
        want = {"mean_yaw": mean_y, "mean_pitch": mean_p, "f_v": f_v, "f_h": f_h, "latency": THR_LATENCY}
        if got != want:
            errors.append(f"case {(sy, sp, n, spd)}: {got} != {want}")
        cb = cfg.counter_bits
        for name, f in (("thv_flat", f_v), ("thh_flat", f_h)):
            flat = int(getattr(dut, name).value)
            for q, term in enumerate(lut):
                th = min((f + term) >> 8, cfg.counter_max)
                if (flat >> (q * cb)) & ((1 << cb) - 1) != th:
                    errors.append(f"case {(sy, sp, n, spd)}: {name}[{q}] != {th}")
    assert not errors, f"{len(errors)} errors, first: {errors[0]}"
    dut._log.info("%d threshold transactions exact, latency %d", len(cases), THR_LATENCY)
