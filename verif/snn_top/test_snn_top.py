"""snn_top against the golden model (pymodel.snn.event_model) on synthetic ego-motion streams.

Every run compares each epoch bit for bit (all EPOCH_DTYPE fields and both histograms), the
clocks of every epoch close with pymodel.snn.fifo_model, and the status counters. Variants: back to
back records (also checks the service model edge for edge), idle cycles + result backpressure,
random stress with seeds, a mid-stream depth map, count-mode epochs, binary map (and the
authors' ON-sets / OFF-erases variant), FIFO overload with drops
(clock-exact replay, drops must equal the model's), a corrupted expectation that must be caught,
and one full 640 x 480 run under Verilator.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pymodel.config import SnnConfig
from pymodel.snn import fifo_model
from pymodel.snn import records as R
from pymodel.snn.event_model import run as golden_run
from pymodel.snn.synthetic import SyntheticParams, synthetic_stream
from pymodel.snn.vectors import read_vectors, write_vectors
from verif.common.cocotb_run import BUILD
from verif.common.rtl_sim import results, run_tb
from verif.common.snn_io import driver_plan
from verif.replay import replay_vectors, run_replay

TB_DIR = Path(__file__).resolve().parent
SMALL = SnnConfig(width=64, height=48)


def make_vectors(name: str, cfg: SnnConfig, seed: int, *, epochs: int = 8, extra_depth: bool = False,
                 arrival_gap: int | None = None, cnn: bool = True) -> Path:
    """A synthetic stream + golden results as a vector directory under build/verif/vectors."""
    duration = epochs * (cfg.epoch_us if cfg.epoch_mode == "time" else 1000)
    params = SyntheticParams(duration_us=duration, cnn_period_us=2000 if cnn else 0, cnn_latency_us=1000)
    st = synthetic_stream(cfg, seed, params)
    recs, maps = st.records, st.depth_maps
    if extra_depth:  # a second, random depth map from the middle of the stream on
        rng = np.random.default_rng(seed + 100)
        maps = np.concatenate([maps, rng.integers(0, 256, (1, cfg.height, cfg.width), dtype=np.uint8)])
        t_mid = duration // 2 + 137
        recs = R.merge(recs, R.depth_records([t_mid], [1]))
    meta: dict = {"source": "verif/snn_top", "seed": seed}
    arrival = None
    used = recs
    if arrival_gap is not None:  # a sensor at a fixed rate: one record every arrival_gap clocks, plus bursts
        rng = np.random.default_rng(seed)
        gaps = np.where(rng.random(len(recs)) < 0.8, 1, arrival_gap)
        arrival = np.cumsum(gaps).astype(np.int64)
        trace = fifo_model.simulate(recs, arrival, cfg)
        used = recs[trace.accepted]
        meta["dropped_by_kind"] = trace.dropped_by_kind(recs)
    result = golden_run(used, maps, cfg)
    out = BUILD / "vectors" / name
    write_vectors(out, cfg, recs, maps, result, arrival=arrival, meta=meta)
    return out


def _run(name: str, cfg: SnnConfig, sim: str, vec: Path, mode: str = "ready", seed: int = 0,
         corrupt: bool = False, observed: Path | None = None) -> None:
    env = {"SNN_VECTORS": str(vec), "SNN_MODE": mode, "SNN_SEED": str(seed), "SNN_CORRUPT": "1" if corrupt else "0"}
    if observed is not None:
        env["SNN_OBSERVED"] = str(observed)
    xml = run_tb(block="snn_top", toplevel="snn_top", tb_module="tb_snn_top", tb_dir=TB_DIR, cfg=cfg, sim=sim,
                 run_tag=name, env=env)
    tests, failed = results(xml)
    assert tests == 1 and failed == 0


@pytest.mark.parametrize("sim", ["icarus", "verilator"])
def test_small_back_to_back(sim):
    """Records back to back, a second depth map mid-stream; also checks the service model edge for edge."""
    vec = make_vectors("small_s1", SMALL, seed=1, extra_depth=True)
    _run(f"b2b_{sim}", SMALL, sim, vec, "ready")


@pytest.mark.parametrize("sim", ["icarus", "verilator"])
def test_file_source_equals_cocotb_driver(sim, tmp_path):
    """The replay harness of `make sim` (snn_replay_tb.v: source and logger in the simulator) against
    the cocotb driver on the same vectors (a mid-stream depth map included): both pass every check
    and accept each record, and see each result, on the same clock edge."""
    vec = make_vectors("small_s1", SMALL, seed=1, extra_depth=True)
    _run(f"b2b_obs_{sim}", SMALL, sim, vec, "ready", observed=tmp_path / "cocotb.json")
    xml = run_replay(vec, sim, f"file_{sim}", tmp_path, env={"SNN_OBSERVED": str(tmp_path / "file.json")})
    assert results(xml) == (1, 0)
    by_cocotb = json.loads((tmp_path / "cocotb.json").read_text())
    by_file = json.loads((tmp_path / "file.json").read_text())
    n_records = sum(1 for what, _ in driver_plan(read_vectors(vec)) if what == "rec")
    assert len(by_cocotb["accept_edges"]) == n_records
    assert by_file == by_cocotb


def test_replay_reports_the_first_mismatch():
    """`make sim`'s replay against a golden result with one wrong field: not bit-exact, and the
    message names the epoch and the field."""
    cfg = SMALL
    st = synthetic_stream(cfg, 3, SyntheticParams(duration_us=4 * cfg.epoch_us, cnn_period_us=2000,
                                                    cnn_latency_us=1000))
    result = golden_run(st.records, st.depth_maps, cfg)
    result.epochs["n_spikes_v"][2] += 1
    vec = write_vectors(BUILD / "vectors" / "small_s3_wrong", cfg, st.records, st.depth_maps, result,
                        meta={"source": "verif/snn_top", "seed": 3})
    res = replay_vectors(vec, sim="icarus")
    assert res["bit_exact"] is False
    assert f"epoch {int(result.epochs['epoch'][2])}: n_spikes_v" in res["first_mismatch"]


def test_replay_harness_refuses_a_sensor_replay(tmp_path):
    """Vectors with arrival.bin need the clock-exact cocotb replay; the harness says so, naming the file."""
    vec = make_vectors("drop_s6", SMALL_FIFO, seed=6, epochs=6, arrival_gap=3)
    with pytest.raises(ValueError, match="arrival.bin"):
        run_replay(vec, "icarus", "refuse", tmp_path)


def test_small_idle_backpressure_icarus():
    vec = make_vectors("small_s2", SMALL, seed=2, epochs=6)
    _run("idle_icarus", SMALL, "icarus", vec, "idle")


@pytest.mark.parametrize("seed,sim", [(11, "icarus"), (12, "verilator")])
def test_small_random_stress(seed, sim):
    """Random idle cycles on the input and random backpressure on the result sink, seeded."""
    vec = make_vectors(f"small_s{seed}", SMALL, seed=seed, epochs=6, extra_depth=True)
    _run(f"stress{seed}_{sim}", SMALL, sim, vec, "stress", seed=seed)


def test_scoreboard_catches_corruption():
    """One expected value is changed: the scoreboard must report exactly that mismatch."""
    vec = make_vectors("small_s3", SMALL, seed=3, epochs=4)
    _run("corrupt_icarus", SMALL, "icarus", vec, "ready", corrupt=True)


COUNT = SMALL.replace(epoch_mode="count", epoch_events=300)


def test_count_mode_icarus():
    vec = make_vectors("count_s4", COUNT, seed=4, epochs=6)
    _run("count_icarus", COUNT, "icarus", vec, "idle")


SMALL_FIFO = SMALL.replace(fifo_depth=64)


def test_fifo_overload_drops_match_model():
    """A sensor replay at about one record per clock with a 64-deep FIFO: records are dropped during
    epoch closes; the RTL's drops (by kind) and its results equal the FIFO model + golden model."""
    vec = make_vectors("drop_s6", SMALL_FIFO, seed=6, epochs=6, arrival_gap=3)
    from pymodel.snn.vectors import read_vectors

    drops = read_vectors(vec).manifest["meta"]["dropped_by_kind"]
    assert drops["event"] > 0, "the replay must overload the FIFO"
    _run("drop_icarus", SMALL_FIFO, "icarus", vec)


FULL = SnnConfig()


def full_vectors(seed: int = 5, epochs: int = 4) -> Path:
    """640 x 480, tens of thousands of events per epoch (dense background activity)."""
    cfg = FULL
    params = SyntheticParams(duration_us=epochs * cfg.epoch_us, cnn_period_us=2000, cnn_latency_us=1000,
                             noise_rate_hz=2.0e7)
    st = synthetic_stream(cfg, seed, params)
    result = golden_run(st.records, st.depth_maps, cfg)
    assert int(result.epochs["n_events"].min()) >= 20_000
    return write_vectors(BUILD / "vectors" / f"full_s{seed}", cfg, st.records, st.depth_maps, result,
                         meta={"source": "verif/snn_top", "seed": seed})


@pytest.mark.slow
def test_full_640x480_verilator():
    """Full sensor, 4 epochs of 20k+ events, back to back: bit-exact, cycle-exact, no drop."""
    _run("full", FULL, "verilator", full_vectors(), "ready")


BINARY = SMALL.replace(binary_map=True)
COMPAT = SMALL.replace(binary_map=True, authors_compat=True)


@pytest.mark.parametrize("name,cfg", [("binary", BINARY), ("compat", COMPAT)])
def test_binary_map_icarus(name, cfg):
    """binary_map (each pixel counts once per epoch) and authors_compat (ON sets, OFF erases: -1)."""
    vec = make_vectors(f"{name}_s7", cfg, seed=7, epochs=6)
    _run(f"{name}_icarus", cfg, "icarus", vec, "idle")
