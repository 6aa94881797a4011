"""The Bessel tables of complex argument against scipy's (AMOS)."""
import numpy as np
import pytest
from scipy import special

from icefrac_acoustics import Medium
from icefrac_acoustics.bessel import (LARGE, _horner_coefficients, bessel_table, bessel_tables,
                                      hankel_coefficients)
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


def test_tables_of_shared_ranges_are_the_full_tables_parts():
    """Each part of :func:`bessel_tables` (its first rows of k, its own
    ranges, some shared with other parts) is the table of its own k and r."""
    k = np.linspace(0.0, 90.0, 200) - 0.3j
    r = np.linspace(0.0, 33.0, 150)
    parts = [(200, np.arange(0, 150, 2)), (120, np.arange(0, 150, 3)), (7, np.array([149, 5]))]
    tables = bessel_tables((0, 2), k, r, parts)
    for (rows, columns), table in zip(parts, tables):
        assert table.shape == (2, rows, columns.size)
        assert np.array_equal(table, bessel_table((0, 2), k[:rows], r[columns]))
    with pytest.raises(ValueError, match="201 wavenumbers of 200"):
        bessel_tables((0,), k, r, [(201, np.arange(3))])
    # Gauss's form: the same values as real part, imaginary part and their sum
    for table, planar in zip(tables, bessel_tables((0, 2), k, r, parts, gauss=True)):
        assert planar.shape == (3,) + table.shape
        assert np.array_equal(planar[0], table.real) and np.array_equal(planar[1], table.imag)
        assert np.array_equal(planar[2], table.real + table.imag)


def test_hankels_expansion_is_cut_where_its_next_term_is_negligible():
    """Far beyond |z| = 25 fewer of the expansion's terms serve: from where
    each first term may start, the first term left out is below 1e-16 (and
    at 25, with all sixteen, below 1e-15 for m ≤ 2). Against AMOS over
    |z| = 25 to 3,000, from the axis to 11 below it (the contour's deepest),
    as close as all sixteen terms come: 2e-15 of J's envelope and the phase's
    rounding, 2e-16 |z|."""
    orders = (0, 2)
    _, _, enough = _horner_coefficients(orders)
    assert enough[0] == LARGE ** 2 and np.all(np.diff(enough) > 0)
    for first, size2 in enumerate(enough):
        kept = 8 - first  # terms of P: a_0, a_2, …; of Q: a_1, a_3, …
        for m in orders:
            a = np.abs(hankel_coefficients(m, 18))
            left_out = max(a[2 * kept] / size2 ** kept, a[2 * kept + 1] / size2 ** (kept + 0.5))
            assert left_out < (1e-15 if first == 0 else 1e-16 * (1 + 1e-12))
    rng = np.random.default_rng(0)
    z = np.geomspace(LARGE, 3000.0, 4000) - 11j * rng.uniform(0.0, 1.0, 4000)
    envelope = np.sqrt(2 / (np.pi * np.abs(z))) * np.cosh(z.imag)
    table = bessel_table(orders, z, np.array([1.0]))[:, :, 0]
    for m, t in zip(orders, table):
        assert (np.abs(t - special.jv(m, z)) / envelope / (2e-15 + 2e-16 * np.abs(z))).max() < 1
