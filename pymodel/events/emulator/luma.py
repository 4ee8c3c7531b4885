"""Frames in, linear light and lin-log intensity out.

Input frames are 2-D luma (H, W) or RGB (H, W, 3), either uint8 (0..255) or float (0..1). Each value
is first decoded to linear light (``encoding``: "srgb" undoes the sRGB transfer curve, as a rendered
or video frame needs; "linear" takes it as proportional to light, as a DAVIS APS frame is), on a 0..255
scale. RGB is reduced to luminance AFTER decoding, with the sRGB/BT.709 weights
Y = 0.2126 R + 0.7152 G + 0.0722 B (luminance is a sum of light, not of encoded values).
The photoreceptor sees the lin-log map of that light: linear below ``log_floor`` and ln above it.

The natural log is kernel.fast_ln: range reduction by powers of two and an atanh series, written without
calls or tables so that numba vectorises the per-pixel loop (libm's log is a scalar call, and it was
the single largest cost per pixel). Its error is below 2e-11 ln over the whole light range, far below
float32 rounding of the stored value (2e-7 at ln 255).
"""

from __future__ import annotations

import numba
import numpy as np

from pymodel.errors import InputError
from pymodel.events.emulator.kernel import RGB_WEIGHTS, linlog_into

__all__ = ["RGB_WEIGHTS", "FrameDecoder", "check_frame", "linlog", "srgb_to_linear", "u8_lut"]


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """sRGB transfer curve inverse (IEC 61966-2-1), v in [0, 1] -> linear light in [0, 1]."""
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def linlog(lin: np.ndarray, floor: float) -> np.ndarray:
    """The photoreceptor's lin-log map of linear light on the 0..255 scale (float32, any shape).

    The kernel's own function (kernel.linlog_value), so reference values agree with the emulator bit
    for bit.
    """
    a = np.ascontiguousarray(lin, dtype=np.float32)
    out = np.empty(a.shape, np.float32)
    linlog_into(a.reshape(-1), float(floor), out.reshape(-1))
    return out


def u8_lut(encoding: str) -> np.ndarray:
    """Lookup table for uint8 input: code -> linear light (0..255, float32)."""
    codes = np.arange(256, dtype=np.float64) / 255.0
    return ((srgb_to_linear(codes) if encoding == "srgb" else codes) * 255.0).astype(np.float32)


@numba.njit(cache=True, nogil=True)
def _u8_gray(frame: np.ndarray, lut_lin: np.ndarray, out_lin: np.ndarray) -> None:
    for i in range(frame.size):
        out_lin[i] = lut_lin[frame[i]]


@numba.njit(cache=True, nogil=True)
def _u8_rgb(
    frame: np.ndarray, lut_lin: np.ndarray, wr: float, wg: float, wb: float, out_lin: np.ndarray
) -> None:
    for i in range(out_lin.size):
        out_lin[i] = (
            wr * lut_lin[frame[3 * i]] + wg * lut_lin[frame[3 * i + 1]] + wb * lut_lin[frame[3 * i + 2]]
        )


def check_frame(frame: object, width: int, height: int, source: str, where: str) -> np.ndarray:
    """Validate one frame (shape, dtype, range, finiteness); InputError names what is wrong."""
    if not isinstance(frame, np.ndarray):
        raise InputError(source, where, f"frame must be a numpy array, got {type(frame).__name__}")
    if frame.ndim == 2:
        shape_ok = frame.shape == (height, width)
    elif frame.ndim == 3:
        shape_ok = frame.shape == (height, width, 3)
    else:
        shape_ok = False
    if not shape_ok:
        raise InputError(
            source,
            where,
            f"frame shape {frame.shape} is neither ({height}, {width}) luma nor ({height}, {width}, 3) RGB",
        )
    if frame.dtype == np.uint8:
        return frame
    if frame.dtype.kind != "f":
        raise InputError(
            source, where, f"frame dtype {frame.dtype} not supported (uint8 0..255 or float 0..1)"
        )
    if not np.isfinite(frame).all():
        bad = int((~np.isfinite(frame)).sum())
        raise InputError(source, where, f"frame has {bad} NaN or infinite value(s)")
    lo, hi = float(frame.min()), float(frame.max())
    if lo < 0.0 or hi > 1.0:
        raise InputError(source, where, f"float frame values must lie in [0, 1], got [{lo:.4g}, {hi:.4g}]")
    return frame


class FrameDecoder:
    """Turns validated frames into what the kernel reads, reusing buffers.

    ``__call__(frame)`` gives (codes, light): for uint8 RGB frames with linear encoding the kernel
    decodes the flat frame itself (``codes``; light = 0.2126 R + 0.7152 G + 0.0722 B, no table, so the
    loop vectorises); every other frame is decoded here into ``light`` (float32, 0..255) and codes is
    empty. The light buffer is valid until the next call.
    """

    def __init__(self, width: int, height: int, encoding: str, floor: float):
        self.width, self.height, self.encoding, self.floor = width, height, encoding, floor
        self.lut_lin = u8_lut(encoding)
        self._light = np.empty(width * height, np.float32)
        self._no_codes = np.zeros(0, np.uint8)
        self._no_light = np.zeros(0, np.float32)

    def __call__(self, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if frame.dtype == np.uint8:
            flat = np.ascontiguousarray(frame).reshape(-1)
            if frame.ndim == 3 and self.encoding == "linear":
                return flat, self._no_light
            if frame.ndim == 2:
                _u8_gray(flat, self.lut_lin, self._light)
            else:
                _u8_rgb(flat, self.lut_lin, *RGB_WEIGHTS, self._light)
            return self._no_codes, self._light
        v = frame.astype(np.float64, copy=False)
        lin = srgb_to_linear(v) if self.encoding == "srgb" else v
        if frame.ndim == 3:
            lin = lin @ np.asarray(RGB_WEIGHTS)
        self._light[:] = (lin * 255.0).reshape(-1)
        return self._no_codes, self._light
