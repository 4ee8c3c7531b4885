"""The AXI4-Lite register map of the RTL top (`rtl/snn_axil_top.v`), defined once, here.

Every register is derived from an `SnnConfig` (the build's configuration gives the reset values)
and emitted by `python -m pymodel gen` as a Verilog include (`rtl/generated/snn_regs.vh`: offsets,
widths, reset values), a C header for software (`hls_cpp/generated/snn_regs.h`) and the table in
docs/registers.md. `rtl/axil_regs.v` decodes the offsets by these names, so no offset is written
twice. `runtime_values(cfg)` gives the values a host writes to run the core with `cfg`; the
testbenches use it both for the flat `cfg_*` ports of `snn_top` and for AXI writes.

Run-time registers are shadowed: a write lands in the shadow copy, CTRL.APPLY copies the whole
shadow set into the active set at the next epoch boundary (the result handshake of an epoch
close), and CTRL.SOFT_RESET copies it while it restarts the core. So an epoch never mixes two
configurations and a group of writes takes effect together.
"""

from __future__ import annotations

from dataclasses import dataclass

from pymodel import config as C
from pymodel.config import SnnConfig

REGMAP_ID = 0x534E_4E4C  # "SNNL": Lele et al. SNN core
REGMAP_VERSION = 0x0001_0000  # major.minor (16 bits each); bump major on incompatible changes
ADDR_BITS = 12  # 4 KiB window
DEPTH_LUT_BASE = 0x400  # DEPTH_LUT[q] at DEPTH_LUT_BASE + 4 q
CTRL_SOFT_RESET = 1 << 0
CTRL_CLEAR_COUNTERS = 1 << 1
CTRL_APPLY = 1 << 2
STATUS_INIT_DONE = 1 << 0
STATUS_IDLE = 1 << 1
STATUS_APPLY_PENDING = 1 << 2
BUILD_BINARY_MAP = 1 << 0
BUILD_AUTHORS_COMPAT = 1 << 1
SOFT_RESET_CYCLES = 4  # core reset length of a soft reset (the active set is loaded on each)

AT_BOUNDARY = "APPLY, then the next epoch boundary; SOFT_RESET"
NOW = "immediately"
FIXED = "compile time (read only)"


@dataclass(frozen=True)
class Reg:
    name: str
    offset: int
    access: str  # "RO", "RW" (config: shadowed), "WO" (CTRL strobes; reads give the status bits)
    width: int  # implemented bits (bits above read 0, writes to them are ignored)
    reset: int
    meaning: str
    effect: str  # when a write takes effect
    runtime: bool = False  # a shadowed configuration register driving a cfg_* port of snn_top


def _geometry(cfg: SnnConfig) -> dict[str, int]:
    from pymodel.snn.fifo_model import geometry

    return geometry(cfg)


# run-time registers that carry a generated constant of the same name unchanged
_SAME_AS_CONSTANT = (
    "EPOCH_US", "EPOCH_EVENTS", "BINARY_MAP", "K_YAW", "K_PITCH", "K_FWD_H", "K_FWD_V", "JUMP_BINS_SQ",
    "HOLD_COUNT", "GATE_PX_SQ", "CONFIRM_COUNT", "CNN_SCORE_Q", "NEAR_AREA_PX", "CNN_PERIOD_FAR",
    "CNN_PERIOD_NEAR", "FUSION_HOLD_MAX",
)


def runtime_values(cfg: SnnConfig) -> dict[str, int]:
    """The value of every run-time register that runs the core as configured by `cfg`."""
    from pymodel.gen import constants  # the one mapping from SnnConfig to hardware integers

    c = constants(cfg)
    return {
        "EPOCH_MODE": c["EPOCH_MODE_COUNT"],
        "POLARITY": c["POLARITY_ON"] | c["POLARITY_OFF"] << 1,
        **{name: c[name] for name in _SAME_AS_CONSTANT},
    }


# fields that change the hardware's structure: a run-time configuration must equal the build in these
STRUCTURAL = ("width", "height", "span", "pool", "counter_bits", "depth_bits", "fifo_depth", "authors_compat")


def check_runtime(build: SnnConfig, run: SnnConfig) -> None:
    """Raise ValueError if `run` cannot be reached from a core built with `build` through registers."""
    bad = [f for f in STRUCTURAL if getattr(build, f) != getattr(run, f)]
    if run.binary_map and not build.binary_map:
        bad.append("binary_map (the seen-bit memory exists only in a binary_map build)")
    if build.authors_compat and (run.polarity != "both" or not run.binary_map):
        bad.append("polarity/binary_map (fixed to both/on in an authors_compat build)")
    if bad:
        raise ValueError("not settable at run time, differs from the build: " + ", ".join(bad))


def _rw_polarity(cfg: SnnConfig) -> str:
    return "RO" if cfg.authors_compat else "RW"


def _rw_binary(cfg: SnnConfig) -> str:
    return "RW" if cfg.binary_map and not cfg.authors_compat else "RO"


def registers(cfg: SnnConfig) -> list[Reg]:
    """Every register except the depth-LUT window (see `depth_lut_registers`), by offset."""
    g = _geometry(cfg)
    v = runtime_values(cfg)
    gw = C.GAIN_BITS - 1
    flags = (BUILD_BINARY_MAP if cfg.binary_map else 0) | (BUILD_AUTHORS_COMPAT if cfg.authors_compat else 0)

    def rt(name: str, off: int, width: int, meaning: str, access: str = "RW") -> Reg:
        return Reg(name, off, access, width, v[name], meaning, AT_BOUNDARY, runtime=True)

    def info(name: str, off: int, value: int, meaning: str) -> Reg:
        return Reg(name, off, "RO", 32, value, meaning, FIXED)

    def stat(name: str, off: int, width: int, meaning: str) -> Reg:
        return Reg(
            name, off, "RO", width, 0, meaning, "read only; cleared by CTRL.CLEAR_COUNTERS and SOFT_RESET"
        )

    return [
        info("ID", 0x000, REGMAP_ID, "identifies the block: ASCII 'SNNL'"),
        info("VERSION", 0x004, REGMAP_VERSION, "register map version, major in 31:16, minor in 15:0"),
        Reg(
            "CTRL",
            0x008,
            "WO",
            3,
            0,
            "write 1: bit 0 SOFT_RESET (restart the core, load the shadow set), bit 1 CLEAR_COUNTERS "
            "(zero the status counters), bit 2 APPLY (load the shadow set at the next epoch boundary); "
            "reads bit 0 = soft reset running, bit 2 = apply pending",
            NOW,
        ),
        Reg(
            "STATUS",
            0x00C,
            "RO",
            3,
            0,
            "bit 0 init_done (power-up clear over), bit 1 idle (nothing queued: depth writes allowed), "
            "bit 2 apply pending",
            "read only",
        ),
        info("BUILD_FLAGS", 0x010, flags, "bit 0 binary_map build (seen-bit memory), bit 1 authors_compat"),
        info("WIDTH", 0x014, cfg.width, "sensor width in pixels"),
        info("HEIGHT", 0x018, cfg.height, "sensor height in pixels"),
        info("SPAN", 0x01C, cfg.span, "layer-1 span (pixels per line neuron)"),
        info("POOL", 0x020, cfg.pool, "layer-3 bin size in pixels"),
        info("COUNTER_BITS", 0x024, cfg.counter_bits, "layer-1 counter width"),
        info("ROW_BINS", 0x028, cfg.row_bins, "row histogram bins"),
        info("COL_BINS", 0x02C, cfg.col_bins, "column histogram bins"),
        info("BLOCK_ROWS", 0x030, g["br"], "BR: rows per memory block (depth write port)"),
        info("BLOCK_COLS", 0x034, g["bc"], "BC: columns per memory block (depth write port)"),
        info("FIFO_DEPTH", 0x038, cfg.fifo_depth, "input FIFO depth in records"),
        info(
            "DEPTH_BITS",
            0x03C,
            cfg.depth_bits,
            "stored bits per depth pixel (DEPTH_LUT has 2^DEPTH_BITS entries)",
        ),
        rt("EPOCH_MODE", 0x040, 1, "0 = time-based epochs (EPOCH_US), 1 = count-based (EPOCH_EVENTS)"),
        rt("EPOCH_US", 0x044, 24, "time mode: epoch length in microseconds (0 is refused: SLVERR)"),
        rt("EPOCH_EVENTS", 0x048, 24, "count mode: layer-1 events per epoch (0 is refused: SLVERR)"),
        rt(
            "POLARITY",
            0x04C,
            2,
            "events layer 1 integrates: bit 0 ON, bit 1 OFF (3 = both)",
            _rw_polarity(cfg),
        ),
        rt(
            "BINARY_MAP",
            0x050,
            1,
            "1 = each pixel counts once per epoch (writable in a binary_map build only)",
            _rw_binary(cfg),
        ),
        rt(
            "K_YAW",
            0x054,
            gw,
            "gain of the yaw rate: flow_q8 = (K * raw) >>> 16 (flow_margin, gyro scale, epoch length)",
        ),
        rt("K_PITCH", 0x058, gw, "gain of the pitch rate"),
        rt("K_FWD_H", 0x05C, gw, "gain of the forward speed, horizontal expansion"),
        rt("K_FWD_V", 0x060, gw, "gain of the forward speed, vertical expansion"),
        rt("JUMP_BINS_SQ", 0x064, 32, "layer 4: a jump is a squared bin distance above this"),
        rt(
            "HOLD_COUNT", 0x068, 2, "layer 4: hold the previous position while the jump counter is below this"
        ),
        rt("GATE_PX_SQ", 0x06C, 32, "fusion: squared pixel gate"),
        rt("CONFIRM_COUNT", 0x070, 8, "fusion: SNN confirmations before a position is trusted"),
        rt(
            "CNN_SCORE_Q",
            0x074,
            C.SCORE_BITS + 1,
            "fusion: a CNN detection counts if its Q0.16 score is above this",
        ),
        rt("NEAR_AREA_PX", 0x078, 32, "fusion: box area (px^2) from which the prey is near"),
        rt(
            "CNN_PERIOD_FAR",
            0x07C,
            17,
            "epochs between periodic CNN requests, far (power of two <= 65536, else SLVERR)",
        ),
        rt("CNN_PERIOD_NEAR", 0x080, 17, "the same, near"),
        rt("FUSION_HOLD_MAX", 0x084, 16, "fusion: a held position expires after this many epochs"),
        stat("EVENTS_IN", 0x100, 32, "EVENT records taken into the FIFO"),
        stat("EVENTS_DROPPED", 0x104, 32, "EVENT records dropped (FIFO full)"),
        stat("RECORDS_DROPPED", 0x108, 32, "records of any kind dropped"),
        stat("EVENTS_INVALID", 0x10C, 32, "EVENTs outside the sensor"),
        stat("CNN_OVERWRITTEN", 0x110, 32, "CNN records replaced within one epoch"),
        stat("EPOCHS", 0x114, 32, "closed epochs"),
        stat("EPOCH_END_CYCLES", 0x118, 32, "clocks of the last epoch close"),
        Reg("FIFO_LEVEL", 0x11C, "RO", 17, 0, "records waiting in the input FIFO", "read only"),
    ]


def depth_lut_registers(cfg: SnnConfig) -> list[Reg]:
    """DEPTH_LUT[q]: the depth term round(256 exp(depth_gain d)) of stored depth code q (UQ1.8)."""
    return [
        Reg(
            f"DEPTH_LUT_{q}",
            DEPTH_LUT_BASE + 4 * q,
            "RW",
            C.DEPTH_LUT_BITS,
            value,
            "depth term of depth code q (UQ1.8, docs/fixed_point.md 4)",
            AT_BOUNDARY,
            runtime=True,
        )
        for q, value in enumerate(cfg.depth_lut)
    ]


def all_registers(cfg: SnnConfig) -> list[Reg]:
    return registers(cfg) + depth_lut_registers(cfg)


def _check(regs: list[Reg]) -> None:
    offs = [r.offset for r in regs]
    assert len(set(offs)) == len(offs) and all(o % 4 == 0 and o < 1 << ADDR_BITS for o in offs), (
        "register offsets"
    )
    assert all(0 <= r.reset < 1 << r.width for r in regs), "reset value wider than its register"


# ---- emitters ------------------------------------------------------------------------------
def emit_verilog(cfg: SnnConfig) -> str:
    regs = registers(cfg)
    _check(regs + depth_lut_registers(cfg))
    lines = [
        "// Generated by `python -m pymodel gen` from pymodel/regmap.py. Do not edit.",
        "// The AXI4-Lite register map of snn_axil_top (docs/registers.md); include after snn_config.vh.",
        f"localparam integer REG_ADDR_BITS = {ADDR_BITS};",
        f"localparam [31:0] REGMAP_ID = 32'h{REGMAP_ID:08X};",
        f"localparam [31:0] REGMAP_VERSION = 32'h{REGMAP_VERSION:08X};",
        f"localparam [{ADDR_BITS - 1}:0] REG_DEPTH_LUT_BASE = {ADDR_BITS}'h{DEPTH_LUT_BASE:03X};",
        f"localparam integer SOFT_RESET_CYCLES = {SOFT_RESET_CYCLES};",
    ]
    for r in regs:
        lines.append(f"localparam [{ADDR_BITS - 1}:0] REG_{r.name} = {ADDR_BITS}'h{r.offset:03X};")
        lines.append(f"localparam integer REG_{r.name}_W = {r.width};")
        lines.append(f"localparam [{r.width - 1}:0] REG_{r.name}_RESET = {r.width}'d{r.reset};")
        if r.runtime:
            lines.append(f"localparam integer REG_{r.name}_RW = {int(r.access == 'RW')};")
    return "\n".join(lines) + "\n"


def emit_c(cfg: SnnConfig) -> str:
    regs = all_registers(cfg)
    _check(regs)
    out = [
        "/* Generated by `python -m pymodel gen` from pymodel/regmap.py. Do not edit. */",
        "/* AXI4-Lite register map of snn_axil_top (docs/registers.md): byte offsets and reset values. */",
        "#ifndef SNN_REGS_H\n#define SNN_REGS_H\n",
        f"#define SNN_REGMAP_ID 0x{REGMAP_ID:08X}u",
        f"#define SNN_REGMAP_VERSION 0x{REGMAP_VERSION:08X}u",
        f"#define SNN_CTRL_SOFT_RESET 0x{CTRL_SOFT_RESET:X}u",
        f"#define SNN_CTRL_CLEAR_COUNTERS 0x{CTRL_CLEAR_COUNTERS:X}u",
        f"#define SNN_CTRL_APPLY 0x{CTRL_APPLY:X}u",
        f"#define SNN_STATUS_INIT_DONE 0x{STATUS_INIT_DONE:X}u",
        f"#define SNN_STATUS_IDLE 0x{STATUS_IDLE:X}u",
        f"#define SNN_STATUS_APPLY_PENDING 0x{STATUS_APPLY_PENDING:X}u",
        f"#define SNN_REG_DEPTH_LUT(q) (0x{DEPTH_LUT_BASE:03X}u + 4u * (unsigned)(q))",
        f"#define SNN_DEPTH_LUT_N {1 << cfg.depth_bits}u",
        "",
    ]
    for r in registers(cfg):
        out.append(f"#define SNN_REG_{r.name} 0x{r.offset:03X}u  /* {r.access}, {r.width} bits */")
        out.append(f"#define SNN_REG_{r.name}_RESET {r.reset}u")
    lut = ", ".join(f"{v}u" for v in cfg.depth_lut)
    out.append(f"#define SNN_DEPTH_LUT_RESET {{{lut}}}")
    out.append("\n#endif /* SNN_REGS_H */")
    return "\n".join(out) + "\n"


def emit_markdown(cfg: SnnConfig) -> str:
    regs = registers(cfg)
    lut = depth_lut_registers(cfg)
    lines = [
        "# Register map of `snn_axil_top` (AXI4-Lite)",
        "",
        "Generated by `python -m pymodel gen` from `pymodel/regmap.py` (reset values: the build's",
        "`SnnConfig`, here the default one). Do not edit; the C header is `hls_cpp/generated/snn_regs.h`,",
        "the Verilog offsets `rtl/generated/snn_regs.vh`, the slave `rtl/axil_regs.v` (docs/rtl.md).",
        "",
        "32-bit registers, byte offsets in a 4 KiB window, little-endian, byte strobes honoured.",
        "Responses: OKAY; SLVERR (nothing changes) for an unmapped offset (read or write), a write to a",
        "read-only register, a refused value (EPOCH_US or EPOCH_EVENTS = 0, a CNN period that is not a",
        "power of two <= 65536) and a write to a run-time register while CTRL.APPLY is pending.",
        "Bits above a register's width read as 0 and are ignored on writes.",
        "",
        'Run-time registers (effect "APPLY ...") are double-buffered: a write changes the shadow copy',
        "(read back at once). Writing CTRL.APPLY copies the whole shadow set into the active set that",
        "drives the core at the next epoch boundary: the clock at which the core hands over an epoch",
        "result (m_res handshake), after the closed epoch used the old set for all of its records and",
        "its whole close (thresholds, layers 2-4, fusion) and before the first record of the next epoch",
        "is taken. CTRL.SOFT_RESET restarts the core with the shadow set (state cleared, memories",
        "cleared again, epoch 0 starts at t = 0). So an epoch never mixes two configurations and a group",
        'of writes applies together. Why a boundary and not "only while idle": the event stream of a',
        "sensor never stops, so an idle core may never come; the boundary comes every epoch.",
        "Time mode: the next epoch ends EPOCH_US (new) after the end of the closed one.",
        "",
        "| offset | name | access | width | reset | meaning | takes effect |",
        "| --- | --- | --- | ---: | ---: | --- | --- |",
    ]
    for r in regs:
        reset = f"0x{r.reset:08X}" if r.name in ("ID", "VERSION") else str(r.reset)
        lines.append(
            f"| 0x{r.offset:03X} | {r.name} | {r.access} | {r.width} | {reset} | {r.meaning} | {r.effect} |"
        )
    lines.append(
        f"| 0x{DEPTH_LUT_BASE:03X} + 4 q | DEPTH_LUT[q], q < {len(lut)} | RW | {C.DEPTH_LUT_BITS} | "
        f"{', '.join(str(r.reset) for r in lut)} | {lut[0].meaning} | {AT_BOUNDARY} |"
    )
    lines += [
        "",
        "## What stays compile time, and why",
        "",
        "- WIDTH, HEIGHT, SPAN, POOL, COUNTER_BITS, DEPTH_BITS, FIFO_DEPTH: they size the banked memories,",
        "  the histograms and the decode logic (readable above as information registers).",
        "- authors_compat: it changes the datapath (corner bins, the -1 weight of the binary map, the",
        "  layer-4 counter rule, fusion's near test); a build either has it or not (BUILD_FLAGS bit 1).",
        "  Such a build has POLARITY fixed to both and BINARY_MAP fixed to 1 (read only).",
        "- binary_map: the seen-bit memory (15 RAMB36 equivalents at 640 x 480) exists only in a",
        "  binary_map build (BUILD_FLAGS bit 0); there BINARY_MAP can be switched at run time, elsewhere",
        "  it is read only 0.",
        "- The physical inputs behind the gains (hfov_deg, gyro_lsb_per_dps, speed_lsb_per_mps,",
        "  flow_margin, assumed_depth_m, nominal_epoch_us) and depth_gain are not registers: software",
        "  computes K_* and DEPTH_LUT from them exactly as `SnnConfig.gains` / `SnnConfig.depth_lut`",
        "  (`pymodel.regmap.runtime_values`). Change K_* together with EPOCH_US: the gains scale with",
        "  the epoch length.",
        "",
        "## Host sequence",
        "",
        "1. Read ID and VERSION; read the information registers.",
        "2. Write the run-time registers and DEPTH_LUT; write CTRL = SOFT_RESET before the stream",
        "   starts (or CTRL = APPLY while it runs: wait until CTRL bit 2 reads 0 before the next group).",
        "3. Wait for STATUS.init_done; stream records; read the status counters at any time.",
        "",
    ]
    return "\n".join(lines)
