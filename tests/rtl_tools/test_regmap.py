"""pymodel/regmap.py: the one register map, its emitters and its tie to the configuration.

The AXI4-Lite behaviour itself is simulated in verif/snn_axil_top; these tests check the map:
reset values are the generated configuration's constants, the C header compiles and says the
same numbers, docs/registers.md is the emitted table, and structural changes are refused.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys

import pytest

from pymodel import gen, regmap
from pymodel.config import DEFAULT, SnnConfig

REPO = gen.REPO


def test_reset_values_are_the_generated_constants():
    k = gen.constants(DEFAULT)
    v = regmap.runtime_values(DEFAULT)
    assert (v["K_YAW"], v["K_PITCH"], v["K_FWD_H"], v["K_FWD_V"]) == (
        k["K_YAW"],
        k["K_PITCH"],
        k["K_FWD_H"],
        k["K_FWD_V"],
    )
    assert (v["EPOCH_US"], v["EPOCH_EVENTS"], v["GATE_PX_SQ"], v["CNN_SCORE_Q"]) == (
        k["EPOCH_US"],
        k["EPOCH_EVENTS"],
        k["GATE_PX_SQ"],
        k["CNN_SCORE_Q"],
    )
    assert v["POLARITY"] == k["POLARITY_ON"] | k["POLARITY_OFF"] << 1
    regs = {r.name: r for r in regmap.all_registers(DEFAULT)}
    assert all(regs[name].reset == value for name, value in v.items())
    assert [regs[f"DEPTH_LUT_{q}"].reset for q in range(16)] == list(DEFAULT.depth_lut)
    assert regs["BLOCK_ROWS"].reset == 15 and regs["BLOCK_COLS"].reset == 20


def test_offsets_unique_aligned_and_in_the_verilog_include():
    regs = regmap.all_registers(DEFAULT)
    offs = [r.offset for r in regs]
    assert len(set(offs)) == len(offs) and all(o % 4 == 0 for o in offs)
    vh = regmap.emit_verilog(DEFAULT)
    for r in regmap.registers(DEFAULT):
        assert f"localparam [11:0] REG_{r.name} = 12'h{r.offset:03X};" in vh
        assert f"localparam [{r.width - 1}:0] REG_{r.name}_RESET = {r.width}'d{r.reset};" in vh


def test_access_follows_the_build():
    by = {r.name: r.access for r in regmap.registers(DEFAULT)}
    assert by["BINARY_MAP"] == "RO" and by["POLARITY"] == "RW" and by["K_YAW"] == "RW" and by["WIDTH"] == "RO"
    compat = DEFAULT.replace(binary_map=True, authors_compat=True)
    by = {r.name: r.access for r in regmap.registers(compat)}
    assert by["BINARY_MAP"] == "RO" and by["POLARITY"] == "RO"
    assert {r.name: r.access for r in regmap.registers(DEFAULT.replace(binary_map=True))}[
        "BINARY_MAP"
    ] == "RW"


def test_check_runtime():
    regmap.check_runtime(DEFAULT, DEFAULT.replace(epoch_us=500, polarity="on", gate_px_sq=1, depth_gain=0.1))
    for change in ({"height": 240}, {"fifo_depth": 1024}, {"depth_bits": 3}, {"binary_map": True}):
        with pytest.raises(ValueError, match="not settable at run time"):
            regmap.check_runtime(DEFAULT, DEFAULT.replace(**change))


def test_docs_registers_md_is_the_emitted_table():
    text = (REPO / "docs" / "registers.md").read_text()
    assert text == regmap.emit_markdown(DEFAULT), "docs/registers.md is stale: run `python -m pymodel gen`"


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_c_header_compiles_and_matches(tmp_path):
    (tmp_path / "snn_regs.h").write_text(regmap.emit_c(DEFAULT))
    regs = regmap.registers(DEFAULT)
    body = "\n".join(
        f'    printf("{r.name} %u %u\\n", SNN_REG_{r.name}, SNN_REG_{r.name}_RESET);' for r in regs
    )
    (tmp_path / "t.c").write_text(
        '#include <stdio.h>\n#include "snn_regs.h"\nint main(void) {\n'
        f"{body}\n    unsigned lut[] = SNN_DEPTH_LUT_RESET;\n"
        '    printf("LUT %u %u %u\\n", SNN_REG_DEPTH_LUT(3), lut[3], SNN_DEPTH_LUT_N);\n    return 0;\n}\n'
    )
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-o", tmp_path / "t", tmp_path / "t.c"], check=True)
    out = subprocess.run([tmp_path / "t"], capture_output=True, text=True, check=True).stdout.split("\n")
    want = [f"{r.name} {r.offset} {r.reset}" for r in regs]
    want.append(f"LUT {regmap.DEPTH_LUT_BASE + 12} {DEFAULT.depth_lut[3]} 16")
    assert out[:-1] == want


def test_gen_cli_writes_the_register_files(tmp_path):
    cfg = tmp_path / "cfg.json"
    cfg.write_text('{"width": 64, "height": 48}')
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "pymodel",
            "gen",
            "--config",
            str(cfg),
            "--rtl-out",
            str(tmp_path / "r"),
            "--hls-out",
            str(tmp_path / "h"),
            "--docs-out",
            str(tmp_path / "regs.md"),
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    vh = (tmp_path / "r" / "snn_regs.vh").read_text()
    assert re.search(r"REG_WIDTH_RESET = 32'd64;", vh)
    assert "SNN_REG_HEIGHT_RESET 48u" in (tmp_path / "h" / "snn_regs.h").read_text()
    assert (tmp_path / "regs.md").read_text() == regmap.emit_markdown(SnnConfig(width=64, height=48))
