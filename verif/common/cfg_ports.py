"""Drive the run-time configuration ports (cfg_*) of an RTL block from an SnnConfig.

snn_top and its blocks take the run-time constants of docs/registers.md as cfg_* input ports
(snn_axil_top drives them from axil_regs). A testbench of a block sets every cfg_* port the block
has to `pymodel.regmap.runtime_values(cfg)` before reset, so the block runs exactly as the golden
model with `cfg`; each port's width must be the register's width from the map.
"""

from __future__ import annotations

from typing import Any

from pymodel import config as C
from pymodel import regmap
from pymodel.config import SnnConfig


def cfg_port_values(cfg: SnnConfig) -> dict[str, tuple[int, int]]:
    """{port name: (value, width)} of every cfg_* port (registers + the flat depth-LUT bus)."""
    widths = {r.name: r.width for r in regmap.registers(cfg) if r.runtime}
    out = {f"cfg_{k.lower()}": (v, widths[k]) for k, v in regmap.runtime_values(cfg).items()}
    flat = 0
    for q, term in enumerate(cfg.depth_lut):
        flat |= term << (q * C.DEPTH_LUT_BITS)
    out["cfg_depth_lut"] = (flat, len(cfg.depth_lut) * C.DEPTH_LUT_BITS)
    return out


def drive_cfg_ports(dut: Any, cfg: SnnConfig) -> list[str]:
    """Set every cfg_* input `dut` has; returns the names driven. A width mismatch is an error."""
    driven = []
    for name, (value, width) in cfg_port_values(cfg).items():
        if not hasattr(dut, name):
            continue
        handle = getattr(dut, name)
        assert len(handle) == width, f"{name}: port is {len(handle)} bits, the register map says {width}"
        handle.value = value
        driven.append(name)
    return driven
