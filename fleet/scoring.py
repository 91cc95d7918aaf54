"""Placement metrics and their confidence intervals.

Inputs are flat numpy arrays over all (trial, vehicle) pairs; nothing here
reads files or imports pandas.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import chdtri


def _chi2_ppf(q: float, df: int) -> float:
    """Quantile of chi-square(df); scipy.special's inverse survival function."""
    return float(chdtri(df, 1.0 - q))


def sigma_ci(sigma: float, n: int, level: float = 0.95) -> tuple[float, float]:
    """Chi-square confidence interval of a normal standard deviation.

    With s the sample standard deviation (ddof=1) of n draws,
    (n-1) s^2 / sigma^2 ~ chi2(n-1), so sigma lies in
    [s sqrt((n-1)/chi2_hi), s sqrt((n-1)/chi2_lo)] with probability ``level``.
    """
    if n < 2 or not math.isfinite(sigma):
        return (math.nan, math.nan)
    a = (1.0 - level) / 2.0
    lo = _chi2_ppf(1.0 - a, n - 1)
    hi = _chi2_ppf(a, n - 1)
    return (sigma * math.sqrt((n - 1) / lo), sigma * math.sqrt((n - 1) / hi))


def sample_sigma_band(sigma: float, n: int, level: float = 0.95) -> tuple[float, float]:
    """Range a sample standard deviation of n draws falls in, given the true sigma.

    The inverse view of :func:`sigma_ci`: s lies in
    [sigma sqrt(chi2_lo/(n-1)), sigma sqrt(chi2_hi/(n-1))] with probability
    ``level``. Used to ask whether a published 100-trial figure is consistent
    with our (much more precise) estimate.
    """
    a = (1.0 - level) / 2.0
    lo = _chi2_ppf(a, n - 1)
    hi = _chi2_ppf(1.0 - a, n - 1)
    return (sigma * math.sqrt(lo / (n - 1)), sigma * math.sqrt(hi / (n - 1)))


def _std(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if x.size >= 2 else math.nan


def pooled_axis_sigma(error_x: np.ndarray, error_y: np.ndarray) -> tuple[float, int]:
    """Per-axis landing-error sigma with both axes pooled: (sigma, samples).

    The two horizontal axes follow the same law independently, so their errors
    are one sample of 2n draws of the study's 1-D sigma_E (ddof = 1).
    """
    pooled = np.concatenate([np.ravel(error_x), np.ravel(error_y)])
    return _std(pooled), int(pooled.size)


def placement_summary(
    error_x: np.ndarray, error_y: np.ndarray, tolerance_m: float, total: int | None = None
) -> dict[str, float | list[float]]:
    """Landing-error statistics of landed vehicles (metres).

    ``total`` counts every vehicle, landed or not; vehicles that did not land
    count as outside the tolerance.
    """
    r = np.hypot(error_x, error_y)
    n = int(error_x.size)
    total = n if total is None else int(total)
    sx, sy = _std(error_x), _std(error_y)
    se, n_e = pooled_axis_sigma(error_x, error_y)
    return {
        "sigma_e_m": se,
        "sigma_e_ci95_m": list(sigma_ci(se, n_e)),
        "sigma_x_m": sx,
        "sigma_y_m": sy,
        "sigma_x_ci95_m": list(sigma_ci(sx, n)),
        "sigma_y_ci95_m": list(sigma_ci(sy, n)),
        "mean_error_x_m": float(np.mean(error_x)) if n else math.nan,
        "mean_error_y_m": float(np.mean(error_y)) if n else math.nan,
        "radial_rms_m": float(np.sqrt(np.mean(r * r))) if n else math.nan,
        "cep50_m": float(np.quantile(r, 0.5)) if n else math.nan,
        "cep95_m": float(np.quantile(r, 0.95)) if n else math.nan,
        "p_within_tolerance": float(np.sum(r <= tolerance_m) / total) if total else math.nan,
        "tolerance_m": float(tolerance_m),
    }
