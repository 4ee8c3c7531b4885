"""The portable kernels train the same weights whatever the CPU offers, and refuse a process they cannot
take over. Each training runs in a new process: the kernels are chosen once per process."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from pymodel.cnn import kernels

# A short training of the fastest variant on the squares of test_train.py (12 frames, 3 steps of 4,
# the recipe's crops, scale jitter and GIoU), printing the SHA-256 of its weights.
PROBE = r"""
import hashlib, sys
sys.path.insert(0, sys.argv[2])
from test_train import VARIANT, squares
from pymodel.cnn.kernels import describe
from pymodel.cnn.train import TrainConfig, train_model

imgs, boxes = squares(12, 5)
cfg = TrainConfig(epochs=1, batch_size=4, seed=11, kernels=sys.argv[1], whole_box=True, scale_p=0.3, scale_min=0.5,
                  giou_weight=1.0)
model, _ = train_model(VARIANT, imgs, boxes, cfg, progress=False)
h = hashlib.sha256()
for name, t in model.state_dict().items():
    h.update(name.encode())
    h.update(t.detach().contiguous().numpy().tobytes())
print(describe())
print(h.hexdigest())
"""

# The probe's portable weights, recorded on an AMD EPYC (Zen 2, AVX2) on 2026-12-25 with torch 2.13.0.
# Any x86-64 CPU must print the same: that is what the portable kernels are for. A change to the
# training code that changes these bits also changes what `make train-cnn` trains on the portable
# kernels, so the shipped weights of a portable recipe need retraining with it.
PORTABLE_SHA256 = "3bf713904f1feca1ecddaa1ef09ee8ef7e11f0cc667ce561b4451f03ef51941d"

# what a CPU's own ISA would choose; the portable kernels must not care
CPU_CAPS = {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "SSE41", "MKL_ENABLE_INSTRUCTIONS": "SSE4_2"}


def probe(kernel_set: str, **env: str) -> tuple[str, str]:
    """The kernels the probe's process ran (its machine line's part) and its weights' SHA-256."""
    clean = {k: v for k, v in os.environ.items() if k not in {*CPU_CAPS, *kernels.PORTABLE_ENV}}
    proc = subprocess.run([sys.executable, "-c", PROBE, kernel_set, str(Path(__file__).parent)],
                          capture_output=True, text=True, env={**clean, **env}, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    kernels_line, digest = proc.stdout.strip().splitlines()[-2:]
    return kernels_line, digest


def test_portable_weights_do_not_depend_on_the_cpus_isa():
    line, plain = probe("portable")
    assert line == "DEFAULT, oneDNN off, NNPACK off, MKL CBWR COMPATIBLE,STRICT", "the machine line names them"
    assert probe("portable", **CPU_CAPS) == (line, plain)
    assert plain == PORTABLE_SHA256, "the portable kernels trained other bits than on the recording machine"


def test_native_weights_do_depend_on_the_isa():
    # the comparison above can see a kernel change: with the machine's own kernels the caps change the bits
    if torch.backends.cpu.get_cpu_capability() == "DEFAULT":
        pytest.skip("this CPU has no vector unit torch dispatches to: nothing to cap")
    assert probe("native")[1] != probe("native", ATEN_CPU_CAPABILITY="default")[1]


def test_portable_kernels_refuse_a_process_that_ran_torch_before():
    code = ("import os, torch; torch.ones(2) + 1\n"
            "from pymodel.cnn import kernels\n"
            "try:\n    kernels.use('portable')\nexcept kernels.KernelsError as e:\n"
            "    print('refused:', e)\n"
            "print(torch.backends.mkldnn.enabled, 'MKL_CBWR' in os.environ)\n")
    env = {k: v for k, v in os.environ.items() if k not in kernels.PORTABLE_ENV}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "refused: portable kernels did not take in this process" in out.stdout
    assert out.stdout.strip().endswith("True False"), "a refusal leaves the process as it was"


def test_unknown_kernels_rejected():
    with pytest.raises(ValueError, match="kernels must be one of"):
        kernels.use("fast")
