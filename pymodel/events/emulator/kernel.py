"""The per-pixel DVS model in numba (one core, no parallel loops: the closed loop owns the other core).

Per pixel and frame interval (t0, t1] the input is the lin-log intensity x, interpolated in linear
light between the two frames over k sub-steps (k grows with the change, so that about
``events_per_substep`` crossings fall in one sub-step). In each sub-step:

    photoreceptor  dlp/dt = lam (x(t) - lp),  lam = 2 pi f_c (I_b + 20) / 275,  x linear over the
                   sub-step, solved exactly for that ramp (a = lam dt, E = exp(-a)):
                   lp_b = x_b + (lp_a - x_a) E - (x_b - x_a) (1 - E) / a
    reference      ref(t) = ref_a - leak * (t - t_a)        (leak: ln units per us)
    difference     D(t) = lp(t) - ref(t), linear in t within the sub-step

An ON event fires when D - s >= thr_on (s: the reference shifts of events already fired), an OFF event
when D - s <= -thr_off; the event time is the crossing time of the linear D, delayed to the end of the
refractory period if it falls inside it, rounded up to the next microsecond. Shot noise is a Poisson
process per pixel (thinned by intensity); a noise event is a transient: it starts a refractory period
but leaves the reference alone (shifting it would add a spurious "recovery" event to every noise
event and double the noise rate).

Per frame: shot-noise candidates due in the interval come off a heap (noise_heap_*) as one byte per
pixel. ``quiet_pass`` runs over every pixel in a loop without branches or calls, so that numba
vectorises it (the per-pixel cost is mostly memory traffic and arithmetic, not branch misses): it
decodes the pixel's light, takes the lin-log value (fast_ln) and the one-step photoreceptor update
(the decay by a series, not exp), commits the pixels that cannot fire and flags the others, keeping
their new lin-log value and filter step for ``fire``. ``compact`` lists the flagged pixels; ``fire``
runs the full model on them. Everything a pixel changes is committed only when the pixel is done, so
fire can stop when the event buffer is full and be resumed at that pixel with a bigger buffer: no
event is lost.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# Y = 0.2126 R + 0.7152 G + 0.0722 B of linear light (sRGB / BT.709 primaries)
RGB_WEIGHTS = (0.2126, 0.7152, 0.0722)
# fast_ln's range: light values the log is taken of (>= log_floor) must lie in [LN_MIN, 256)
LN_MIN = 2.0**-24


@numba.njit(cache=True, inline="always", error_model="numpy")
def fast_ln(v: float) -> float:
    """ln(v) for v in [2^-24, 256), branch-free (selects only) so that loops using it vectorise.

    v = 2^e m with m in [1/sqrt2, sqrt2) by exact power-of-two scaling; ln m = 2 atanh(s),
    s = (m - 1)/(m + 1), |s| <= 0.172, series to s^11 (truncation < 2e-11)."""
    e = 0.0
    t = v < 0.00390625
    v = v * 65536.0 if t else v
    e = e - 16.0 if t else e
    t = v < 1.0
    v = v * 256.0 if t else v
    e = e - 8.0 if t else e
    t = v >= 16.0
    v = v * 0.0625 if t else v
    e = e + 4.0 if t else e
    t = v >= 4.0
    v = v * 0.25 if t else v
    e = e + 2.0 if t else e
    t = v >= 2.0
    v = v * 0.5 if t else v
    e = e + 1.0 if t else e
    t = v >= 1.4142135623730951
    v = v * 0.5 if t else v
    e = e + 1.0 if t else e
    s = (v - 1.0) / (v + 1.0)
    s2 = s * s
    series = 1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0 + s2 / 11.0))))
    return e * 0.6931471805599453 + 2.0 * s * series


@numba.njit(cache=True, inline="always", error_model="numpy")
def linlog_value(v: float, floor: float, slope: float) -> float:
    """The lin-log map of one light value (float64): ln(v) at or above the floor, v * slope below it
    (slope = ln(floor) / floor, so the map is continuous at the floor)."""
    lg = fast_ln(max(v, floor))
    return lg if v >= floor else v * slope


@numba.njit(cache=True, nogil=True, error_model="numpy")
def linlog_into(lin: np.ndarray, floor: float, out: np.ndarray) -> None:
    slope = math.log(floor) / floor
    for i in range(lin.size):
        out[i] = linlog_value(float(lin[i]), floor, slope)


# counters (index into the stats vector)
N_ON, N_OFF, N_NOISE, N_NOISE_REFRACTORY, N_SUBSTEPS, N_ACTIVE = 0, 1, 2, 3, 4, 5
N_COUNTERS = 6

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0


@numba.njit(cache=True, inline="always")
def _uniform(state: np.uint64) -> tuple[np.uint64, float]:
    """splitmix64 step: (new state, uniform in [0, 1)). Own generator so emulators never share state."""
    state = state + _GOLDEN
    z = state
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    z = z ^ (z >> _S31)
    return state, float(z >> _S11) * _INV53


@numba.njit(cache=True, inline="always")
def _exp_draw(state: np.uint64, rate_per_us: float) -> tuple[np.uint64, float]:
    state, u = _uniform(state)
    return state, -math.log(1.0 - u) / rate_per_us


# Low-pass decay kinds: no filter; a <= A_SERIES everywhere (series for (1 - e^-a)/a); larger a
# (e^-a from the series at a / 2^J, squared J <= J_MAX times); a beyond that (long gaps: exp per pixel)
LP_OFF, LP_SERIES, LP_SQUARE, LP_EXP = 0, 1, 2, 3
A_SERIES = 0.5
J_MAX = 8


def lowpass_kind(a_max: float) -> tuple[int, int]:
    """(kind, J) of the decay for the largest exponent a_max = lam_max dt of this interval."""
    if a_max <= 0.0:
        return LP_OFF, 0
    if a_max <= A_SERIES:
        return LP_SERIES, 0
    j = max(1, math.ceil(math.log2(a_max / A_SERIES)))
    return (LP_SQUARE, j) if j <= J_MAX else (LP_EXP, 0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _light(codes, light, from_codes, p):  # noqa: ANN001, ANN202
    """Linear light of pixel p (float32): from the uint8 RGB codes (linear encoding) or the light buffer."""
    if from_codes:
        v = (
            RGB_WEIGHTS[0] * float(codes[3 * p])
            + RGB_WEIGHTS[1] * float(codes[3 * p + 1])
            + RGB_WEIGHTS[2] * float(codes[3 * p + 2])
        )
        return np.float32(v)
    return light[p]


# 1/k!, k = 0..14: Taylor coefficients of the decay series (a, b <= 0.5: truncation < 1e-15)
_IF = tuple(1.0 / math.factorial(k) for k in range(15))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _one_minus_exp_over(a):  # noqa: ANN001, ANN202
    """(1 - e^-a)/a = sum_k (-a)^k / (k + 1)! for 0 < a <= 0.5 (Horner, no call, no division)."""
    h = _IF[13]
    h = _IF[12] - a * h
    h = _IF[11] - a * h
    h = _IF[10] - a * h
    h = _IF[9] - a * h
    h = _IF[8] - a * h
    h = _IF[7] - a * h
    h = _IF[6] - a * h
    h = _IF[5] - a * h
    h = _IF[4] - a * h
    h = _IF[3] - a * h
    h = _IF[2] - a * h
    return _IF[1] - a * h


@numba.njit(cache=True, inline="always", error_model="numpy")
def _exp_minus(b):  # noqa: ANN001, ANN202
    """e^-b = sum_k (-b)^k / k! for 0 <= b <= 0.5 (Horner, no call)."""
    return 1.0 - b * _one_minus_exp_over(b)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _lowpass(X0, X1, lpa, I1, a_full, kind, j, scale):  # noqa: ANN001, ANN202
    """One photoreceptor step over the interval for a linear ramp of x from X0 to X1 (exact solution):
    lp_b = x_b + (lp_a - x_a) E - (x_b - x_a) (1 - E)/a, a = a_full (I1 + 20), E = e^-a.

    Returns (lp_b, lp_b snapped to X1 when within 1e-9 ln: settled, so the pixel can be quiet)."""
    if kind == LP_OFF:
        return float(X1), float(X1)
    a = a_full * (float(I1) + 20.0)
    if kind == LP_SERIES:
        h = _one_minus_exp_over(a)
        g = a * h
    else:
        if kind == LP_SQUARE:
            # e^-a = (e^-(a / 2^j))^(2^j), the inner exponent <= 0.5 (series), squared j times
            e = _exp_minus(a * scale)  # scale = 0.5**j, computed once per frame (pow is a call)
            # unrolled (a loop here would stop the vectorisation): j <= J_MAX squarings
            e = e * e if j >= 1 else e
            e = e * e if j >= 2 else e
            e = e * e if j >= 3 else e
            e = e * e if j >= 4 else e
            e = e * e if j >= 5 else e
            e = e * e if j >= 6 else e
            e = e * e if j >= 7 else e
            e = e * e if j >= 8 else e
            g = 1.0 - e
        else:
            g = -math.expm1(-a)
        h = g / a
    lpb1 = X1 + (lpa - X0) * (1.0 - g) - (X1 - X0) * h
    lpb = float(X1) if abs(lpb1 - X1) < 1e-9 else lpb1
    return lpb1, lpb


@numba.njit(cache=True, inline="always", error_model="numpy")
def _quiet_loop(codes, light, from_codes, state, consts, kind, j):  # noqa: ANN001, ANN202
    lin, x, lp, ref, noise_due, thr_on, thr_off, leak, flags, nX, nL1, nL = state
    t0f, t1f, a_full, one_step, ev_per_sub, log_floor, scale = consts
    slope = math.log(log_floor) / log_floor
    for p in range(lp.size):
        I1 = _light(codes, light, from_codes, p)
        X1 = np.float32(linlog_value(float(I1), log_floor, slope))
        I0 = lin[p]
        X0 = x[p]
        lpa = lp[p]
        lpb1, lpb = _lowpass(X0, X1, lpa, I1, a_full, kind, j, scale)
        ton = thr_on[p]
        toff = thr_off[p]
        base = ref[p]
        drift = leak[p]
        d0 = lpa - base + drift * t0f
        d1 = lpb - base + drift * t1f
        q = (
            one_step
            & (noise_due[p] == 0)
            & (abs(lpb1 - lpa) <= min(ton, toff) * ev_per_sub)
            & (d0 < ton)
            & (d0 > -toff)
            & (d1 < ton)
            & (d1 > -toff)
        )
        flags[p] = 0 if q else 1
        if not q:
            nX[p] = X1
            nL1[p] = lpb1
            nL[p] = lpb
        lp[p] = lpb if q else lpa
        x[p] = X1 if q else X0
        lin[p] = I1 if q else I0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def quiet_pass(
    codes,
    light,  # this frame: uint8 RGB codes (linear encoding) or the decoded light (float32, 0..255)
    lin,
    x,
    lp,
    ref,
    noise_due,  # 1 for the pixels with a shot-noise candidate in the interval (noise_heap_take)
    thr_on,
    thr_off,
    leak,  # pixel state (the quiet pixels' lin, x, lp are updated)
    flags,  # out: 1 for every pixel that may fire (fire runs the full model on it), else 0
    nX,
    nL1,
    nL,  # out, flagged pixels only: lin-log value, one-step filter update, the same snapped (_lowpass)
    t0f,
    t1f,  # frame interval, us relative to the time origin
    a_full,  # low-pass exponent over the interval per unit of (I + 20): 2 pi f_c / 275 dt
    kind,
    j,  # lowpass_kind
    k_min,
    ev_per_sub,
    log_floor,
):
    """Advance every pixel that cannot fire in (t0, t1]; flag the others.

    A pixel is quiet when it needs one sub-step (its photoreceptor output moves by less than
    events_per_substep thresholds and min_substeps is 1), no noise candidate is due (noise_due), and D stays
    strictly inside both thresholds at both ends of the interval (D is taken linear in between, as
    fire does). Its reference is untouched (the leak is stored relative to the time origin). Most
    pixels of a frame are quiet even under ego-motion. One loop per (input, decay kind) so that the
    constants fold and each loop vectorises.
    """
    st = (lin, x, lp, ref, noise_due, thr_on, thr_off, leak, flags, nX, nL1, nL)
    cs = (t0f, t1f, a_full, k_min == 1, ev_per_sub, log_floor, 0.5**j)
    # literal constants per call: once inlined, each loop is specialised (and vectorised)
    if codes.size > 0:
        if kind == LP_SERIES:
            _quiet_loop(codes, light, True, st, cs, LP_SERIES, 0)
        elif kind == LP_SQUARE:
            _quiet_loop(codes, light, True, st, cs, LP_SQUARE, j)
        elif kind == LP_OFF:
            _quiet_loop(codes, light, True, st, cs, LP_OFF, 0)
        else:
            _quiet_loop(codes, light, True, st, cs, LP_EXP, 0)
    elif kind == LP_SERIES:
        _quiet_loop(codes, light, False, st, cs, LP_SERIES, 0)
    elif kind == LP_SQUARE:
        _quiet_loop(codes, light, False, st, cs, LP_SQUARE, j)
    elif kind == LP_OFF:
        _quiet_loop(codes, light, False, st, cs, LP_OFF, 0)
    else:
        _quiet_loop(codes, light, False, st, cs, LP_EXP, 0)


@numba.njit(cache=True, nogil=True)
def _sift_down(ht, hp, size, i):  # noqa: ANN001, ANN202
    while True:
        c = 2 * i + 1
        if c >= size:
            return
        if c + 1 < size and ht[c + 1] < ht[c]:
            c += 1
        if ht[c] >= ht[i]:
            return
        ht[i], ht[c] = ht[c], ht[i]
        hp[i], hp[c] = hp[c], hp[i]
        i = c


@numba.njit(cache=True, nogil=True)
def noise_heap_build(next_noise, ht, hp):  # noqa: ANN001, ANN201
    """Heap of every pixel's next candidate time; returns its size."""
    n = next_noise.size
    for p in range(n):
        ht[p] = next_noise[p]
        hp[p] = p
    for i in range(n // 2 - 1, -1, -1):
        _sift_down(ht, hp, n, i)
    return n


@numba.njit(cache=True, nogil=True)
def noise_heap_take(ht, hp, size, t1f, due, noise_due):  # noqa: ANN001, ANN201
    """Pop the pixels whose candidate falls at or before t1f into due (and mark them in noise_due);
    return (heap size, number taken)."""
    m = 0
    while size > 0 and ht[0] <= t1f:
        p = hp[0]
        due[m] = p
        m += 1
        noise_due[p] = 1
        size -= 1
        ht[0] = ht[size]
        hp[0] = hp[size]
        _sift_down(ht, hp, size, 0)
    return size, m


@numba.njit(cache=True, nogil=True)
def noise_heap_put_back(ht, hp, size, due, m, next_noise, noise_due):  # noqa: ANN001, ANN201
    """Push the taken pixels back with their new candidate times; clear their marks; return the size."""
    for k in range(m):
        p = due[k]
        noise_due[p] = 0
        i = size
        size += 1
        t = next_noise[p]
        while i > 0:
            parent = (i - 1) // 2
            if ht[parent] <= t:
                break
            ht[i] = ht[parent]
            hp[i] = hp[parent]
            i = parent
        ht[i] = t
        hp[i] = p
    return size


@numba.njit(cache=True, nogil=True)
def compact(flags, active):  # noqa: ANN001, ANN201
    """List the flagged pixels in raster order (branch-free); return how many."""
    m = 0
    for p in range(flags.size):
        active[m] = p
        m += flags[p]
    return m


@numba.njit(cache=True, nogil=True, error_model="numpy")
def init_light(codes, light, lin, x, log_floor):  # noqa: ANN001, ANN201
    """Light and lin-log value of every pixel (the first frame)."""
    fc = codes.size > 0
    slope = math.log(log_floor) / log_floor
    for p in range(lin.size):
        v = _light(codes, light, fc, p)
        lin[p] = v
        x[p] = np.float32(linlog_value(float(v), log_floor, slope))


@numba.njit(cache=True, inline="always")
def _add_counters(counters, n_on, n_off, n_noise, n_nref, n_sub):  # noqa: ANN001, ANN202
    counters[N_ON] += n_on
    counters[N_OFF] += n_off
    counters[N_NOISE] += n_noise
    counters[N_NOISE_REFRACTORY] += n_nref
    counters[N_SUBSTEPS] += n_sub


@numba.njit(cache=True, nogil=True, error_model="numpy")  # no divisor here can be 0 (guarded)
def fire(
    active,
    n_active,  # pixels to advance (flagged by quiet_pass, listed by compact)
    codes,
    light,  # this frame, as for quiet_pass
    nX,
    nL1,
    nL,  # quiet_pass's values for the flagged pixels
    lin,
    x,
    lp,
    ref,
    last_t,
    next_noise,
    thr_on,
    thr_off,
    leak,  # pixel state (mutated)
    rng,  # uint64[1] generator state (mutated)
    t0,
    t1,
    t_org,  # frame interval (t0, t1] and the time origin, us (int64)
    refractory_us,
    k_min,
    k_max,
    ev_per_sub,
    cutoff_w,
    log_floor,
    noise_rate_per_us,
    noise_bright,
    ev_t,
    ev_pix,
    ev_p,
    n_start,
    i_start,
    counters,
):
    """Advance pixels active[i_start:n_active] over (t0, t1]; return (next index, events written).

    The next index is n_active when done; less when the event buffer filled up (that pixel is untouched
    and must be re-run with a larger buffer). ``ref`` holds the reference with the leak drift removed:
    the reference at time t is ref - leak * (t - t_org). ``next_noise`` is relative to t_org.
    """
    cap = ev_t.size
    n = n_start
    dt = float(t1 - t0)
    t0f = float(t0 - t_org)  # times inside the kernel are relative to the origin (float us)
    t1f = float(t1 - t_org)
    filt = cutoff_w > 0.0
    noisy = noise_rate_per_us > 0.0
    lf_slope = math.log(log_floor) / log_floor
    refr = float(refractory_us)
    fc = codes.size > 0
    state = rng[0]
    tot_on = tot_off = tot_noise = tot_nref = tot_sub = 0  # counters, written once per call
    for i in range(i_start, n_active):
        p = active[i]
        X0 = x[p]
        I1 = _light(codes, light, fc, p)
        X1 = nX[p]  # quiet_pass's lin-log value and one-step filter update of this pixel
        lpa = lp[p]
        lpb1 = nL1[p]
        lpb_one = nL[p]
        drift = leak[p]
        refa = ref[p] - drift * t0f
        ton = thr_on[p]
        toff = thr_off[p]
        I0 = lin[p]
        k = k_min
        # sub-steps follow the photoreceptor's change (what the crossings follow), estimated in one step
        dX = abs(lpb1 - lpa)
        if dX > 0.0:
            kk = int(math.ceil(dX / (min(ton, toff) * ev_per_sub)))
            if kk > k:
                k = kk
            if k > k_max:
                k = k_max
        lt = float(last_t[p] - t_org)
        nn = next_noise[p]
        st = state
        n_p = n
        c_on = 0
        c_off = 0
        c_noise = 0
        c_nref = 0
        full = False
        ta = t0f
        a_unit = cutoff_w / 275.0 * (dt / k) * 1e-6
        if filt and k > 1:
            # E_j = exp(-a_unit (I_j + 20)) with I_j linear in j is a geometric series: two exp() per
            # pixel instead of one per sub-step
            decay = math.exp(-a_unit * (I0 + 20.0))
            ratio = math.exp(-a_unit * (I1 - I0) / k)
        else:
            decay = 0.0
            ratio = 0.0
        xa = X0
        for j in range(1, k + 1):
            if j == k:
                tb = t1f
                xb = X1
                Ib = I1
            else:
                f = j / k
                tb = t0f + dt * f
                Ib = I0 + (I1 - I0) * f
                # inside the interval libm is faster than the (branchy when scalar) fast_ln
                xb = math.log(Ib) if Ib >= log_floor else Ib * lf_slope
            if k == 1:
                lpb = lpb_one  # the one-step update quiet_pass computed too
            elif filt:
                decay *= ratio
                g = 1.0 - decay
                lpb = xb + (lpa - xa) * (1.0 - g) - (xb - xa) * (g / (a_unit * (Ib + 20.0)))
                if abs(lpb - xb) < 1e-9:
                    lpb = xb  # settled: lets quiet_pass take the pixel (error < 1e-9 ln)
            else:
                lpb = xb
            # the sub-step, split at shot-noise candidate times
            sa = ta
            la = lpa
            while True:
                is_noise = noisy and nn <= tb
                if is_noise:
                    se = nn
                    le = la + (lpb - la) * (se - sa) / (tb - sa) if tb > sa else lpb
                else:
                    se = tb
                    le = lpb
                da = la - refa
                de = le - (refa - drift * (se - sa))
                # D is linear over (sa, se): its slope and inverse slope once per piece, so that
                # the crossing search below has no division on its path
                span = se - sa
                dd = de - da
                slope = dd / span if span > 0.0 else 0.0
                inv = span / dd if dd != 0.0 else 0.0
                s = 0.0
                while True:
                    tmin = lt + refr
                    if tmin < sa:
                        tmin = sa
                    if tmin > se:
                        break
                    dm = da if tmin == sa else da + slope * (tmin - sa)
                    dm -= s
                    des = de - s
                    if dm >= ton:
                        tc = tmin
                        pol = 1
                    elif dm <= -toff:
                        tc = tmin
                        pol = 0
                    elif des >= ton:
                        tc = tmin + (ton - dm) * inv
                        pol = 1
                    elif des <= -toff:
                        tc = tmin + (-toff - dm) * inv
                        pol = 0
                    else:
                        break
                    te = math.ceil(tc - 1e-9)
                    if te <= t0f:
                        te = t0f + 1.0
                    if te > t1f:
                        break
                    if n_p >= cap:
                        full = True
                        break
                    ev_t[n_p] = int(te - t0f)
                    ev_pix[n_p] = p
                    ev_p[n_p] = pol
                    n_p += 1
                    lt = te
                    if pol == 1:
                        s += ton
                        c_on += 1
                    else:
                        s -= toff
                        c_off += 1
                if full:
                    break
                refa = refa - drift * (se - sa) + s
                if is_noise:
                    # thinning: accept with the rate at this intensity over the rate of a black pixel
                    Iq = I0 + (I1 - I0) * (se - t0f) / dt
                    st, u = _uniform(st)
                    acc = noise_bright + (1.0 - noise_bright) * (1.0 - min(max(Iq / 255.0, 0.0), 1.0))
                    if u < acc:
                        te = math.ceil(se - 1e-9)
                        if te <= t0f:
                            te = t0f + 1.0
                        if te > t1f:
                            te = t1f
                        if te - lt < refr:
                            c_nref += 1
                        else:
                            if n_p >= cap:
                                full = True
                                break
                            st, u = _uniform(st)
                            pol = 1 if u < 0.5 else 0
                            ev_t[n_p] = int(te - t0f)
                            ev_pix[n_p] = p
                            ev_p[n_p] = pol
                            n_p += 1
                            lt = te
                            c_noise += 1
                    st, w = _exp_draw(st, noise_rate_per_us)
                    nn = se + w
                    sa = se
                    la = le
                else:
                    break
            if full:
                break
            lpa = lpb
            xa = xb
            ta = tb
        if full:
            rng[0] = state
            _add_counters(counters, tot_on, tot_off, tot_noise, tot_nref, tot_sub)
            return i, n
        # commit the pixel
        lin[p] = I1
        x[p] = X1
        lp[p] = lpa
        ref[p] = refa + drift * t1f
        last_t[p] = int(lt) + t_org
        next_noise[p] = nn
        state = st
        n = n_p
        tot_on += c_on
        tot_off += c_off
        tot_noise += c_noise
        tot_nref += c_nref
        tot_sub += k
    rng[0] = state
    _add_counters(counters, tot_on, tot_off, tot_noise, tot_nref, tot_sub)
    return n_active, n


@numba.njit(cache=True, nogil=True)
def sort_into(ev_t, ev_pix, ev_p, n, t0, dt_us, width, out_t, out_x, out_y, out_p):
    """Stable counting sort by time offset (1..dt_us) into the output columns; ties keep pixel order."""
    counts = np.zeros(dt_us + 2, np.int64)
    for i in range(n):
        counts[ev_t[i] + 1] += 1
    for i in range(1, dt_us + 2):
        counts[i] += counts[i - 1]
    for i in range(n):
        o = ev_t[i]
        j = counts[o]
        counts[o] = j + 1
        pix = ev_pix[i]
        out_t[j] = t0 + o
        out_x[j] = pix % width
        out_y[j] = pix // width
        out_p[j] = ev_p[i]


@numba.njit(cache=True, nogil=True)
def copy_into(order, ev_t, ev_pix, ev_p, t0, width, out_t, out_x, out_y, out_p):
    """Gather events in a given order into the output columns (the fallback for very long intervals)."""
    for j in range(order.size):
        i = order[j]
        pix = ev_pix[i]
        out_t[j] = t0 + ev_t[i]
        out_x[j] = pix % width
        out_y[j] = pix // width
        out_p[j] = ev_p[i]
