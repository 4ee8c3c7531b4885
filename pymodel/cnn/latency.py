"""Cost of a detector: MACs, measured CPU latency and a documented FPGA latency model.

FPGA model (docs/cnn.md): a CNN engine on the xc7z035 performs one multiply-accumulate per DSP48E1
per clock on fixed-point data, so a network of M MACs takes

    t = M / (n_dsp * f_clk * efficiency)

with n_dsp = 900 (all DSP48E1 of the xc7z035; the SNN uses one), f_clk = 83.3 MHz (the paper's 12 ns
clock for the whole design) and efficiency = 0.5, our assumption for the fraction of DSP-cycles doing
useful work (tiling edges, 1 x 1 and pooling layers that are memory bound, pipeline fill between
layers). It is an estimate, not a synthesis result: no CNN RTL exists in this project. The fusion
uses ``fpga_latency_epochs`` to express how many SNN epochs one CNN inference spans.

MACs are those of the convolutions at the variant's internal input size (``FlopCounterMode`` counts
2 FLOPs per MAC); batch norm, activations, pooling, the input downscale and the decoding are left
out: they are folded into the convolutions or cost no DSP.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

from pymodel.cnn.models import VARIANTS, build_model

FRAME_HW = (480, 640)
SNN_EPOCH_MS = 3.78  # the paper's epoch (layers 2-3 + fusion on the Zynq)


@dataclass(frozen=True)
class FpgaModel:
    """Parameters of the DSP-throughput latency model (see the module docstring)."""

    n_dsp: int = 900
    clock_mhz: float = 1e3 / 12.0
    efficiency: float = 0.5
    macs_per_dsp_cycle: float = 1.0

    def latency_ms(self, macs: float) -> float:
        rate = self.n_dsp * self.clock_mhz * 1e6 * self.efficiency * self.macs_per_dsp_cycle
        return macs / rate * 1e3


DEFAULT_FPGA = FpgaModel()


@cache
def macs(variant: str) -> int:
    """Multiply-accumulates of one inference of ``variant`` at its internal input size."""
    spec = VARIANTS[variant]
    model = build_model(variant).eval()
    x = torch.zeros(1, 3, *spec.input_hw)
    with FlopCounterMode(display=False) as counter, torch.no_grad():
        model(x)
    return int(counter.get_total_flops() // 2)


def n_params(variant: str) -> int:
    return sum(p.numel() for p in build_model(variant).parameters())


def fpga_latency_ms(variant: str, model: FpgaModel = DEFAULT_FPGA) -> float:
    """Estimated latency of one inference on the xc7z035's DSPs (documented model, not measured)."""
    return model.latency_ms(macs(variant))


def fpga_latency_epochs(variant: str, epoch_ms: float = SNN_EPOCH_MS, model: FpgaModel = DEFAULT_FPGA) -> int:
    """Whole SNN epochs one CNN inference spans on the FPGA (at least 1): what the fusion waits."""
    return max(1, math.ceil(fpga_latency_ms(variant, model) / epoch_ms))


def measure_cpu_times_ms(detector: Any, repeats: int = 20, warmup: int = 3) -> list[float]:
    """Wall times (ms) of ``detector.detect`` on one random 640 x 480 frame, on the one torch thread
    every inference runs on (``pymodel.cnn.detector.INFERENCE_THREADS``).

    Includes the downscale, the network and the decoding.
    """
    frame = np.random.default_rng(0).integers(0, 256, (*FRAME_HW, 3), dtype=np.uint8)
    for _ in range(warmup):
        detector.detect(frame)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        detector.detect(frame)
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def measure_cpu_ms(detector: Any, repeats: int = 20, warmup: int = 3, stat: str = "median") -> float:
    """One latency figure from ``measure_cpu_times_ms``: "median" is the figure to quote on an idle
    machine; "min" the better estimate of the uncontended cost when other jobs share the cores
    (preemption only ever adds time)."""
    if stat not in ("median", "min"):
        raise ValueError(f"stat must be 'median' or 'min', got {stat!r}")
    times = measure_cpu_times_ms(detector, repeats, warmup)
    return statistics.median(times) if stat == "median" else min(times)


def cpu_latency_ms(variant: str, repeats: int = 20, stat: str = "median") -> float:
    """Measured CPU latency of ``variant`` per 640 x 480 frame (see ``measure_cpu_ms``).

    Uses the shipped weights when they exist; the cost does not depend on the weight values.
    """
    from pymodel.cnn.detector import Detector, load_detector, weights_path

    if weights_path(variant).is_file():
        det = load_detector(variant)
    else:
        torch.manual_seed(0)
        det = Detector(variant, build_model(variant))
    return measure_cpu_ms(det, repeats, stat=stat)
