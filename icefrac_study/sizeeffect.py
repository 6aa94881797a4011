"""Bažant's size-effect law, σN = B·ft / √(1 + D/D0), fitted to peak loads.

The nominal strength of a floe of side D and thickness b under the peak jack
force P is σN = P / (b D) (Bažant and Planas, *Fracture and Size Effect in
Concrete and Other Quasibrittle Materials*, 1998, ch. 1). The law is linear in
D once inverted and squared: Y = 1/σN² = A D + C with A = 1/(B ft)² / D0 and
C = 1/(B ft)², which is Bažant's regression; the fit here minimises the
relative error of σN itself, starting from that regression.
"""
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares


def nominal_strength(peak_force_n, size_m, thickness_m):
    """σN = P / (b D), Pa."""
    return np.asarray(peak_force_n, dtype=float) / (np.asarray(thickness_m, dtype=float)
                                                   * np.asarray(size_m, dtype=float))


def size_effect_law(size_m, b, d0_m, strength_pa):
    """σN(D) = B ft / √(1 + D/D0), Pa."""
    return b * strength_pa / np.sqrt(1.0 + np.asarray(size_m, dtype=float) / d0_m)


@dataclass(frozen=True)
class SizeEffectFit:
    """Fitted B (dimensionless) and D0 (m) for a tensile strength ft (Pa)."""

    b: float
    d0_m: float
    strength_pa: float
    rms_relative_error: float

    def __call__(self, size_m):
        return size_effect_law(size_m, self.b, self.d0_m, self.strength_pa)


def fit_size_effect(size_m, sigma_n_pa, strength_pa):
    """Fit σN = B ft/√(1 + D/D0) to points (D, σN); every point weighs the same.

    Needs at least two distinct sizes. Raises ValueError when the points do
    not fall with size as the law requires (then no positive D0 fits).
    """
    d = np.asarray(size_m, dtype=float).ravel()
    s = np.asarray(sigma_n_pa, dtype=float).ravel()
    if d.size != s.size or np.unique(d).size < 2:
        raise ValueError("fit_size_effect needs points at two or more sizes")
    if not (np.all(np.isfinite(d) & (d > 0)) and np.all(np.isfinite(s) & (s > 0))):
        raise ValueError("sizes and nominal strengths must be positive and finite")
    slope, intercept = np.polyfit(d, 1.0 / s ** 2, 1)
    if slope <= 0 or intercept <= 0:
        raise ValueError(f"the nominal strengths do not decrease with size as the law needs "
                         f"(regression slope {slope:.3g}, intercept {intercept:.3g})")
    start = np.log([1.0 / (strength_pa * np.sqrt(intercept)), intercept / slope])

    def residual(log_params):
        b, d0 = np.exp(log_params)
        return size_effect_law(d, b, d0, strength_pa) / s - 1.0

    result = least_squares(residual, start)
    b, d0 = np.exp(result.x)
    return SizeEffectFit(b=float(b), d0_m=float(d0), strength_pa=float(strength_pa),
                         rms_relative_error=float(np.sqrt(np.mean(result.fun ** 2))))
