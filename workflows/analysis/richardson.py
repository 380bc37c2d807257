"""Richardson extrapolation (Richardson 1911, "The approximate arithmetical solution by finite differences of
physical problems", Phil. Trans. R. Soc. A 210) of a quantity computed at several resolutions h to h = 0,
q(h) = q0 + C h^p, with the order p fitted to the three finest points rather than assumed (SPH's order depends on the kernel,
the particle disorder and the boundaries).
Used by the resolution study's report and `make bench-accuracy` for their references."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["richardson"]


def richardson(h: Sequence[float], q: Sequence[float]) -> dict[str, Any]:
    """Extrapolate q(h) -> h = 0 from the three finest points, q = q0 + C h^p, when they converge monotonically
    with 0.5 <= p <= 4 (solved exactly by bisection on p for any spacing) and the extrapolation q1 - q0 is at
    most twice the change the three points show, |q3 - q1|; otherwise the finest value. (Three points close
    together, as dp = 0.30 / 0.27 / 0.25 m, fit p = 0.93 to the chamber's K and put K(0) at 0.65, 0.80 below
    the finest, where dp = 0.2 and 0.15 m measured 1.32 and 1.19: bench/accuracy.json.)"""
    pts = sorted(zip(h, q))[:3]
    finest = {"value": pts[0][1], "method": "finest", "order": None}
    if len(pts) < 3:
        return finest
    (h1, q1), (h2, q2), (h3, q3) = pts  # h1 < h2 < h3
    d21, d32 = q2 - q1, q3 - q2
    if d21 == 0 or d32 == 0 or (d21 > 0) != (d32 > 0):
        return {**finest, "method": "finest (not monotone)"}

    def mismatch(p: float) -> float:
        return (h3 ** p - h2 ** p) / (h2 ** p - h1 ** p) - d32 / d21

    lo, hi = 0.5, 4.0
    if mismatch(lo) * mismatch(hi) > 0:
        return {**finest, "method": "finest (order outside 0.5-4)"}
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if mismatch(lo) * mismatch(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    c = d21 / (h2 ** p - h1 ** p)
    if abs(c * h1 ** p) > 2 * abs(q3 - q1):
        return {**finest, "method": "finest (extrapolation beyond twice the observed change)"}
    return {"value": q1 - c * h1 ** p, "method": "richardson", "order": p}
