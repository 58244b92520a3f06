"""Fast scalar ``atan2`` and ``sincos`` for the compiled kernels (numba), accurate to ~1 ulp.

The kernels spend most of their time in ``atan2``, ``sin`` and ``cos``; libm's versions cost
15-20 ns a call from numba.  These use the classic reductions (to ``|t| <= tan(pi/8)`` for
atan, Cody-Waite by ``pi/2`` for sin/cos) and polynomials fitted by us (Chebyshev fits of the
correction terms, computed with mpmath at 40 digits); errors are a few 1e-17 absolute, far
below what the metrics need (OMPL agreement is checked to 1e-9 relative in the tests).
Arguments beyond ``|x| > 1e5`` (sin/cos) fall back to libm.

Small helpers here and in the kernels are ``forceinline=True``: numba compiles each once and
marks it ``alwaysinline`` for LLVM, which inlines it into the SIMD loops (same machine code as
numba's own ``inline="always"``, which instead copies and re-types the helper's IR at every call
site: that made the batch Reeds-Shepp kernel take a minute and 1.8 GB to compile).
"""

from __future__ import annotations

import math

from numba import njit

from nhplan.metrics import _jit

_jit.ensure_cache_dir()  # before the first @njit(cache=True): numba picks the cache then

# Correction polynomials, highest degree first (in z = x^2):
#   atan(x) = x + x z A(z)       for |x| <= tan(pi/8), max error of A 3.2e-17
#   sin(r)  = r + r z S(z)       for |r| <= pi/4,      max error of S 1.2e-20
#   cos(r)  = 1 - z/2 + z^2 C(z) for |r| <= pi/4,      max error of C 6.4e-22
A0, A1, A2, A3, A4, A5, A6, A7, A8, A9, A10 = (
    -0.01917688711906226,
    0.03923165829558719,
    -0.0508544973794026,
    0.0585814891280221,
    -0.06664511447381948,
    0.07692183190826087,
    -0.09090904578123903,
    0.11111111015256361,
    -0.14285714284666542,
    0.1999999999999552,
    -0.3333333333333333,
)
S0, S1, S2, S3, S4, S5, S6 = (
    -7.586697117706918e-13,
    1.6058531618986147e-10,
    -2.5052106232447578e-08,
    2.7557319219339167e-06,
    -0.00019841269841265065,
    0.008333333333333331,
    -0.16666666666666666,
)
C0, C1, C2, C3, C4, C5, C6 = (
    4.7458719020432915e-14,
    -1.1470460887609959e-11,
    2.087675579108042e-09,
    -2.7557319221402824e-07,
    2.4801587301584645e-05,
    -0.0013888888888888887,
    0.041666666666666664,
)
TAN_PI_8 = 0.41421356237309503
PIO4_HI = 0.7853981633974483
PIO4_LO = 3.061616997868383e-17
PIO2_HI = 1.5707963267948966
PIO2_LO = 6.123233995736766e-17
PI_HI = 3.141592653589793
PI_LO = 1.2246467991473532e-16
# pi/2 split so that k * PIO2_1 is exact for |k| < 2**20 (fdlibm's constants)
PIO2_1 = 1.57079632673412561417e00
PIO2_1T = 6.07710050650619224932e-11
TWO_OVER_PI = 0.6366197723675814


@njit(cache=True, forceinline=True)
def _atan_small(x: float) -> float:
    z = x * x
    p = A0
    p = p * z + A1
    p = p * z + A2
    p = p * z + A3
    p = p * z + A4
    p = p * z + A5
    p = p * z + A6
    p = p * z + A7
    p = p * z + A8
    p = p * z + A9
    p = p * z + A10
    return x + x * z * p


@njit(cache=True)
def atan2(y: float, x: float) -> float:
    """``math.atan2(y, x)`` for finite arguments (same quadrant and signed-zero conventions).

    Written with selects rather than branches (random angles defeat branch prediction) and a
    single division.
    """
    ax = abs(x)
    ay = abs(y)
    if ax == 0.0 and ay == 0.0:
        return math.atan2(y, x)  # both zero: libm's signed-zero rules
    swap = ay > ax
    n = ax if swap else ay
    d = ay if swap else ax
    big = n > TAN_PI_8 * d  # t = n / d > tan(pi/8): use atan(t) = pi/4 + atan((t-1)/(t+1))
    u = ((n - d) if big else n) / ((n + d) if big else d)
    r = _atan_small(u) + (PIO4_LO if big else 0.0)
    r = r + (PIO4_HI if big else 0.0)
    r = ((PIO2_HI - r) + PIO2_LO) if swap else r
    neg_x = x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0)
    r = ((PI_HI - r) + PI_LO) if neg_x else r
    return math.copysign(r, y)


@njit(cache=True)
def sincos(x: float) -> tuple[float, float]:
    """``(math.sin(x), math.cos(x))`` for finite ``x``."""
    if abs(x) > 1e5:
        return math.sin(x), math.cos(x)
    k = math.floor(x * TWO_OVER_PI + 0.5)
    r = (x - k * PIO2_1) - k * PIO2_1T
    z = r * r
    sp = S0
    sp = sp * z + S1
    sp = sp * z + S2
    sp = sp * z + S3
    sp = sp * z + S4
    sp = sp * z + S5
    sp = sp * z + S6
    s = r + r * z * sp
    cp = C0
    cp = cp * z + C1
    cp = cp * z + C2
    cp = cp * z + C3
    cp = cp * z + C4
    cp = cp * z + C5
    cp = cp * z + C6
    c = 1.0 - 0.5 * z + z * z * cp
    q = int(k) & 3
    odd = (q & 1) == 1
    ss = c if odd else s
    cc = s if odd else c
    ss = -ss if (q & 2) == 2 else ss
    cc = -cc if ((q + 1) & 2) == 2 else cc
    return ss, cc


@njit(cache=True, forceinline=True)
def atan2v(y: float, x: float) -> float:
    """:func:`atan2` without branches, so that loops over arrays vectorize (SIMD).

    ``atan2v(0, 0)`` is 0 (pi for ``x = -0``), like libm for ``y = +0``.
    """
    ax = abs(x)
    ay = abs(y)
    swap = ay > ax
    n = ax if swap else ay
    d = ay if swap else ax
    big = n > TAN_PI_8 * d
    num = (n - d) if big else n
    den = (n + d) if big else d
    den = den if den > 0.0 else 1.0
    u = num / den
    r = _atan_small(u) + (PIO4_LO if big else 0.0)
    r = r + (PIO4_HI if big else 0.0)
    r = ((PIO2_HI - r) + PIO2_LO) if swap else r
    neg_x = math.copysign(1.0, x) < 0.0
    r = ((PI_HI - r) + PI_LO) if neg_x else r
    return math.copysign(r, y)


@njit(cache=True, forceinline=True)
def sincosv(x: float) -> tuple[float, float]:
    """:func:`sincos` without the libm fallback (accurate for ``|x| <= 1e5``), branch-free."""
    k = math.floor(x * TWO_OVER_PI + 0.5)
    r = (x - k * PIO2_1) - k * PIO2_1T
    z = r * r
    sp = S0
    sp = sp * z + S1
    sp = sp * z + S2
    sp = sp * z + S3
    sp = sp * z + S4
    sp = sp * z + S5
    sp = sp * z + S6
    s = r + r * z * sp
    cp = C0
    cp = cp * z + C1
    cp = cp * z + C2
    cp = cp * z + C3
    cp = cp * z + C4
    cp = cp * z + C5
    cp = cp * z + C6
    c = 1.0 - 0.5 * z + z * z * cp
    kf = k - 4.0 * math.floor(k * 0.25)  # quadrant 0..3 as a float (no integer conversion)
    odd = kf == 1.0 or kf == 3.0
    ss = c if odd else s
    cc = s if odd else c
    ss = -ss if kf >= 2.0 else ss
    cc = -cc if (kf == 1.0 or kf == 2.0) else cc
    return ss, cc
