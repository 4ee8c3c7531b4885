"""The CPU kernels a training process runs: the machine's own, or a portable set that repeats anywhere.

torch lets the CPU choose how it sums. ATen's vector kernels follow the CPU capability (AVX2,
AVX-512, ...), the convolutions go to oneDNN (code generated for the CPU's ISA and blocked for its
caches) or NNPACK, and the matrix products to MKL, which has its own code path per CPU. So one run
of one recipe on another CPU sums in another order from the first step and ends with other weights
(docs/cnn.md, reproducibility). The ``portable`` set takes each of those choices away from the CPU:
ATen's default (non-vector) kernels, convolutions as im2col + MKL GEMM (oneDNN and NNPACK off), and
MKL in its reproducibility mode ``COMPATIBLE,STRICT`` (one code path on every x86-64 CPU, any
alignment). With the thread count fixed by the recipe, the sums are the same on any x86-64 CPU with
this torch build. A recipe trains 2-4 times as long as on the ``native`` set (docs/cnn.md).

The settings are per process and must be made before its first torch operation (ATen and MKL pick
their kernels once); ``use`` checks that they took.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import torch

KERNELS = ("native", "portable")
PORTABLE_ENV = {"ATEN_CPU_CAPABILITY": "default", "MKL_CBWR": "COMPATIBLE,STRICT"}
_MKL_CBWR_COMPATIBLE_STRICT = 0x10003  # MKL_CBWR_COMPATIBLE (3) | MKL_CBWR_STRICT (0x10000)


class KernelsError(RuntimeError):
    """The process runs other kernels than the ones asked for."""


def mkl_cbwr_mode() -> int | None:
    """MKL's conditional-numerical-reproducibility mode in this process (None: not queryable)."""
    lib = Path(torch.__file__).parent / "lib" / "libtorch_cpu.so"  # MKL is linked into it
    try:
        get = ctypes.CDLL(str(lib)).mkl_serv_cbwr_get
    except (OSError, AttributeError):
        return None
    get.restype, get.argtypes = ctypes.c_int, [ctypes.c_int]
    return int(get(-1))  # MKL_CBWR_ALL


def use(kernels: str) -> None:
    """Make this process run ``kernels`` (one of ``KERNELS``); call before its first torch operation."""
    if kernels not in KERNELS:
        raise ValueError(f"kernels must be one of {KERNELS}, not {kernels!r}")
    if kernels == "native":
        return
    saved = {k: os.environ.get(k) for k in PORTABLE_ENV}, torch.backends.mkldnn.enabled, torch._C._get_nnpack_enabled()
    os.environ.update(PORTABLE_ENV)  # read once, at ATen's first dispatch and MKL's first call
    torch.backends.mkldnn.enabled = False
    torch.backends.nnpack.set_flags(False)
    capability, cbwr = torch.backends.cpu.get_cpu_capability(), mkl_cbwr_mode()
    if capability != "DEFAULT" or cbwr != _MKL_CBWR_COMPATIBLE_STRICT:
        env, mkldnn, nnpack = saved  # leave the process as it was
        for k, v in env.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        torch.backends.mkldnn.enabled = mkldnn
        torch.backends.nnpack.set_flags(nnpack)
        raise KernelsError(
            f"portable kernels did not take in this process (ATen capability {capability}, MKL CBWR mode "
            f"{cbwr if cbwr is None else hex(cbwr)}): torch ran an operation before; train in a new process")


def describe() -> str:
    """The kernels this process runs, for the machine line of a training record."""
    onednn = os.environ.get("ONEDNN_MAX_CPU_ISA") or os.environ.get("DNNL_MAX_CPU_ISA")
    parts = [torch.backends.cpu.get_cpu_capability()]
    if not torch.backends.mkldnn.enabled:
        parts.append("oneDNN off")
    elif onednn:
        parts.append(f"oneDNN max ISA {onednn}")
    if not torch._C._get_nnpack_enabled():
        parts.append("NNPACK off")
    cbwr = mkl_cbwr_mode()
    if cbwr == _MKL_CBWR_COMPATIBLE_STRICT:
        parts.append("MKL CBWR COMPATIBLE,STRICT")
    return ", ".join(parts)
