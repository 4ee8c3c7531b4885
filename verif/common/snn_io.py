"""Bit-level views of snn_top's ports: records in, depth-map beats in, epoch results out.

The record bus is {lane3, lane2, lane1, lane0, t, kind} (rtl/record_fifo.v); the result bus is
the EPOCH_DTYPE record byte for byte (bit 8k is the LSB of byte k), so decoding is a numpy view;
the histogram debug buses are HIST_BITS-bit bins, bin 0 in the low bits.
"""

from __future__ import annotations

import numpy as np

from pymodel.config import HIST_BITS, RecordKind, SnnConfig
from pymodel.snn.fifo_model import geometry
from pymodel.snn.records import EPOCH_DTYPE, tick_records


def pack_records(records: np.ndarray) -> list[int]:
    """Each record as the integer value of the 99-bit record bus."""
    lanes = records["lanes"].astype(np.uint64)
    low = records["kind"].astype(np.uint64) | (records["t"].astype(np.uint64) << np.uint64(3)) \
        | (lanes[:, 0] << np.uint64(35))
    high = lanes[:, 1] | (lanes[:, 2] << np.uint64(16)) | (lanes[:, 3] << np.uint64(32))
    return [int(lo) | (int(hi) << 51) for lo, hi in zip(low.tolist(), high.tolist())]


def depth_beats(depth_map: np.ndarray, cfg: SnnConfig) -> list[tuple[int, int, int]]:
    """(row, block column, codes) beats of the depth write port for one 8-bit code map."""
    g = geometry(cfg)
    bc, ncb = g["bc"], g["ncb"]
    padded = np.zeros((cfg.height, ncb * bc), np.uint8)
    padded[:, : cfg.width] = depth_map
    beats = []
    for r in range(cfg.height):
        row = padded[r].reshape(ncb, bc)
        for cb in range(ncb):
            beats.append((r, cb, int.from_bytes(row[cb].tobytes(), "little")))
    return beats


def driver_plan(vec) -> list[tuple[str, int]]:
    """What a host sends for a vector directory: ("rec", record word) and ("depth", map index) steps.

    A DEPTH marker whose map is in the directory is preceded by the map's write (while the core is
    idle); in time mode a TICK at the marker's time comes first, because the marker's time closes
    the epochs before it, which still use the old map.
    """
    recs = vec.records
    words = pack_records(recs)
    time_mode = vec.config.epoch_mode == "time"
    plan: list[tuple[str, int]] = []
    for i in range(len(recs)):
        if recs["kind"][i] == RecordKind.DEPTH:
            m = int(recs["lanes"][i, 0])
            if time_mode:
                plan.append(("rec", pack_records(tick_records([int(recs["t"][i])]))[0]))
            if m < len(vec.depth_maps):
                plan.append(("depth", m))
        plan.append(("rec", words[i]))
    return plan


def write_replay_plan(vec, path) -> int:
    """The plan of `vec` as the item file of verif/snn_top/snn_replay_tb.v; returns the item count.

    One line per item: "0 <record>", or a depth map's beats as "1 <beat>" (the first) and "2 <beat>",
    a beat being {codes, block column (16 bits), row (16 bits)}, all in hex.
    """
    lines = []
    for what, arg in driver_plan(vec):
        if what == "rec":
            lines.append(f"0 {arg:x}")
            continue
        for k, (r, cb, codes) in enumerate(depth_beats(vec.depth_maps[arg], vec.config)):
            lines.append(f"{1 if k == 0 else 2} {(codes << 32) | (cb << 16) | r:x}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return len(lines)


def read_replay_log(path, cfg: SnnConfig):
    """Parse snn_replay_tb's log: (result items (epoch, hist rows, hist cols, edge), epoch-end
    cycles, accept edges, final edge or None when the run did not finish)."""
    items, close_cycles, accepts, end = [], [], [], None
    with open(path) as f:
        for line in f:
            tag, *fields = line.split()
            if tag == "A":
                accepts.append(int(fields[0]))
            elif tag == "R":
                items.append((decode_result(int(fields[1], 16)), decode_hist(int(fields[2], 16), cfg.row_bins),
                              decode_hist(int(fields[3], 16), cfg.col_bins), int(fields[0])))
            elif tag == "C":
                close_cycles.append(int(fields[0]))
            elif tag == "D":
                end = int(fields[0])
    return items, close_cycles, accepts, end


def decode_result(value: int) -> np.void:
    """The EPOCH_DTYPE record carried by one result beat."""
    return np.frombuffer(value.to_bytes(EPOCH_DTYPE.itemsize, "little"), EPOCH_DTYPE)[0]


def decode_hist(value: int, n_bins: int) -> np.ndarray:
    """A histogram debug bus as n_bins uint16 values."""
    return np.frombuffer(value.to_bytes(n_bins * HIST_BITS // 8, "little"), "<u2").copy()


def compare_epoch(got: np.void, want: np.void, hist_got: tuple[np.ndarray, np.ndarray],
                  hist_want: tuple[np.ndarray, np.ndarray]) -> list[str]:
    """Every field (and histogram bin) that differs, as readable strings; [] when bit-exact."""
    out = []
    for name in EPOCH_DTYPE.names:
        if got[name] != want[name]:
            out.append(f"epoch {int(want['epoch'])}: {name} = {got[name]}, expected {want[name]}")
    for label, g, w in (("hist_rows", hist_got[0], hist_want[0]), ("hist_cols", hist_got[1], hist_want[1])):
        bad = np.nonzero(g != w)[0]
        if bad.size:
            b = int(bad[0])
            out.append(f"epoch {int(want['epoch'])}: {label}[{b}] = {g[b]}, expected {w[b]} "
                       f"({bad.size} bins differ)")
    return out
