"""Means with 95 % confidence intervals over seeds (Student's t), for sweep summaries."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["mean_ci", "t_975"]

# the 97.5 % quantile of Student's t for 1..30 degrees of freedom
_T = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
      2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
      2.052, 2.048, 2.045, 2.042)


def t_975(df: int) -> float:
    """The two-sided 95 % quantile of Student's t with ``df`` degrees of freedom."""
    if df < 1:
        raise ValueError("t_975: needs at least one degree of freedom")
    if df <= len(_T):
        return _T[df - 1]
    z = 1.959964  # Cornish-Fisher: within 0.001 of the exact value beyond 30
    return z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)


def mean_ci(values, *, bounds: tuple[float, float] | None = None) -> dict:
    """{"mean", "ci95": [low, high] (None with fewer than 2 values), "n", "values"}; None values
    (a window with no attempts) are left out; ``bounds`` clip the interval (e.g. a rate's 0..1)."""
    v = np.array([x for x in values if x is not None], np.float64)
    if not v.size:
        return {"mean": None, "ci95": None, "n": 0, "values": []}
    out = {"mean": float(v.mean()), "ci95": None, "n": int(v.size), "values": v.tolist()}
    if v.size >= 2:
        half = t_975(v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size)
        lo, hi = out["mean"] - half, out["mean"] + half
        if bounds is not None:
            lo, hi = max(lo, bounds[0]), min(hi, bounds[1])
        out["ci95"] = [lo, hi]
    return out
