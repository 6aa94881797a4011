"""The Bessel tables of complex argument against scipy's (AMOS)."""
import numpy as np
import pytest
from scipy import special

from icefrac_acoustics import Medium
from icefrac_acoustics.bessel import LARGE, bessel_table, hankel_coefficients
from icefrac_acoustics.green import FluidIceMonopole
from icefrac_acoustics.plate import ElasticIceSource
from icefrac_acoustics.wavenumber import WavenumberIntegral


def test_hankel_coefficients_are_the_closed_form():
    # a_k(m) = (4m² − 1)(4m² − 9)…(4m² − (2k − 1)²) / (k! 8^k)
    assert np.allclose(hankel_coefficients(0, 4), [1.0, -1 / 8, 9 / 128, -225 / 3072])
    assert np.allclose(hankel_coefficients(2, 4), [1.0, 15 / 8, 105 / 128, -945 / 3072])


@pytest.mark.parametrize("ice", ["fluid", "elastic"])
def test_tables_on_the_contour_agree_with_amos(ice):
    """Over the contour of a 32 m reach (the deepest, Im z down to −11, and
    the shallow elastic legs) and ranges 0–33 m, within 2e-13 of J's
    envelope √(2/π|z|) cosh(Im z), orders 0 to 3 (each quarter turn of χ),
    in each of the three regions: the series, the recurrence, Hankel's."""
    medium = Medium.default(ice=ice)
    omega = 2 * np.pi * np.array([100.0, 9000.0]) + 30j
    kernel = (ElasticIceSource(medium, "crack") if ice == "elastic"
              else FluidIceMonopole(medium, 0.875))
    nodes = WavenumberIntegral(kernel, omega, [5.0], 32.0).nodes
    k, r = nodes[::3], np.linspace(0.0, 33.0, 120)
    z = k[:, None] * r[None, :]
    size = np.abs(z)
    assert (size >= LARGE).mean() > 0.6 and z.imag.min() < -10.0
    assert ((size > 0) & (size < 2)).any() and ((size > 2) & (size < LARGE)).mean() > 0.1
    orders = (0, 1, 2, 3)
    table = bessel_table(orders, k, r)
    envelope = np.maximum(np.sqrt(2 / (np.pi * np.maximum(np.abs(z), 1e-300)))
                          * np.cosh(z.imag), 1.0)
    for m, t in zip(orders, table):
        assert (np.abs(t - special.jv(m, z)) / envelope).max() < 2e-13
