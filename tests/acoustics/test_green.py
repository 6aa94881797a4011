"""The field of a monopole in the ice against closed-form limits."""
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import find_peaks

from icefrac_acoustics import HalfSpace, Layer, Medium, field_table, point_source_field
from icefrac_acoustics.green import (direct_ray_parameter, three_layer_kernel,
                                     two_layer_kernel, vertical_wavenumber)

SOURCE, RECEIVER = 0.875, 5.0


def water_everywhere(ice_thickness=1.75, depth=30.0):
    return Medium(ice=Layer(ice_thickness, 1025.0, 1440.0),
                  water=Layer(depth - ice_thickness, 1025.0, 1440.0),
                  seafloor=HalfSpace(1025.0, 1440.0))


def seafloor_as_water(medium, water_thickness=None):
    water = medium.water if water_thickness is None else Layer(
        water_thickness, medium.water.density_kg_m3, medium.water.speed_m_s)
    return Medium(medium.ice, water, HalfSpace(medium.water.density_kg_m3,
                                               medium.water.speed_m_s))


def test_uniform_stack_is_monopole_plus_pressure_release_image():
    freq = np.geomspace(20.0, 5000.0, 10)
    ranges = np.array([1.0, 3.0, 10.0, 25.0, 40.0])
    field = field_table(water_everywhere(), freq, ranges, SOURCE, RECEIVER)
    k = 2 * np.pi * freq[:, None] / 1440.0
    direct, image = np.hypot(ranges, RECEIVER - SOURCE), np.hypot(ranges, RECEIVER + SOURCE)
    expected = np.exp(1j * k * direct) / direct - np.exp(1j * k * image) / image
    assert np.max(np.abs(field - expected) / np.abs(expected)) < 1e-3


def test_three_layer_with_water_seafloor_is_farmer_xie_two_layer():
    medium = seafloor_as_water(Medium.default())
    freq = np.geomspace(20.0, 5000.0, 12)
    ranges = np.array([1.0, 5.0, 20.0, 60.0])
    exact = field_table(medium, freq, ranges, SOURCE, RECEIVER, model="exact")
    farmer_xie = field_table(medium, freq, ranges, SOURCE, RECEIVER, model="two-layer")
    assert np.max(np.abs(exact - farmer_xie) / np.abs(farmer_xie)) < 1e-6


def test_stable_kernel_equals_the_papers_standing_wave_form():
    """Eq. 3–4 with the dropped γ₃ restored, written as the paper writes it."""
    medium = Medium.default()
    omega = 2 * np.pi * np.array([[30.0], [700.0], [4000.0]])
    # Propagating in the water: there the standing-wave form does not overflow.
    k = np.linspace(0.01, 0.98, 50)[None, :] * omega / 1440.0 - 0.01j
    g1, g2, g3 = (vertical_wavenumber(omega / c, k) for c in (2745.0, 1440.0, 1700.0))
    g3 = vertical_wavenumber(medium.seafloor.wavenumber(omega), k)
    d1, d2 = 917.0 / 1025.0, 1025.0 / 1800.0
    h1, h2, zeta = 1.75, 28.25, RECEIVER - 1.75
    tan = np.tan(g2 * h2)
    s = (1j * d2 * g3 * tan - g2) / (g2 * tan + 1j * d2 * g3)
    v = d1 * g2 * np.sin(g1 * h1) + g1 * s * np.cos(g1 * h1)
    paper = 2 * np.sin(g1 * SOURCE) / v * (s * np.cos(g2 * zeta) - np.sin(g2 * zeta))
    ours = three_layer_kernel(medium, omega, k, SOURCE, RECEIVER)
    assert np.max(np.abs(ours - paper) / np.abs(paper)) < 1e-9


def test_two_layer_kernel_ignores_the_seafloor():
    medium = Medium.default()
    omega, k = 2 * np.pi * 500.0, np.linspace(0.1, 3.0, 20) - 0.01j
    assert np.allclose(two_layer_kernel(medium, omega, k, SOURCE, RECEIVER),
                       three_layer_kernel(seafloor_as_water(medium), omega, k, SOURCE,
                                          RECEIVER), rtol=1e-12, atol=0)


def test_exact_field_is_converged_in_the_quadrature(monkeypatch):
    import icefrac_acoustics.wavenumber as wavenumber
    medium = Medium.default()
    freq, ranges = np.geomspace(20.0, 8000.0, 9), np.array([2.0, 12.0, 30.0])
    coarse = field_table(medium, freq, ranges, SOURCE, RECEIVER)
    nodes, weights = np.polynomial.legendre.leggauss(48)
    monkeypatch.setattr(wavenumber, "_GL_X", nodes)
    monkeypatch.setattr(wavenumber, "_GL_W", weights)
    monkeypatch.setattr(wavenumber, "_PERIODS_PER_PANEL", 3.0)
    monkeypatch.setattr(wavenumber, "_CONTOUR_GROWTH", 3.0)
    monkeypatch.setattr(wavenumber, "_EVANESCENT_EXPONENT", 36.0)
    fine = field_table(medium, freq, ranges, SOURCE, RECEIVER)
    assert np.max(np.abs(coarse - fine) / np.abs(fine)) < 1e-6


def _deep_two_layer():
    return seafloor_as_water(Medium.default(), water_thickness=500.0)


def test_asymptotic_agrees_with_exact_for_steep_rays_at_large_kr():
    """Stationary phase (eq. 7) holds where kR ≫ 1 and the direct ray is steep."""
    medium = _deep_two_layer()
    freq = np.array([200.0, 300.0, 500.0, 800.0])
    checked = 0
    for depth in (50.0, 100.0, 200.0):
        ranges = np.array([2.0, 5.0, 10.0, 20.0, 40.0])
        steep = direct_ray_parameter(medium, ranges, SOURCE, depth) * 2745.0 < 0.5
        ranges = ranges[steep]
        exact = field_table(medium, freq, ranges, SOURCE, depth, model="two-layer")
        asym = field_table(medium, freq, ranges, SOURCE, depth, model="asymptotic")
        kr = 2 * np.pi * freq[:, None] / 1440.0 * np.hypot(ranges, depth - SOURCE)
        assert kr.min() > 20
        assert np.max(np.abs(20 * np.log10(np.abs(asym) / np.abs(exact)))) < 1.0
        checked += exact.size
    assert checked >= 40


def test_asymptotic_parts_from_exact_for_grazing_rays_under_the_ice():
    """Where the paper's geometry puts the hydrophone (5 m deep, tens of metres
    off) the direct ray runs nearly along the ice; the field is carried by
    waves evanescent in the ice, which eq. 7 leaves out: ≥ 10 dB apart."""
    medium = _deep_two_layer()
    freq, ranges = np.array([100.0, 200.0, 400.0]), np.array([20.0, 40.0])
    assert np.all(direct_ray_parameter(medium, ranges, SOURCE, RECEIVER) * 2745.0 > 0.99)
    exact = field_table(medium, freq, ranges, SOURCE, RECEIVER, model="two-layer")
    asym = field_table(medium, freq, ranges, SOURCE, RECEIVER, model="asymptotic")
    assert np.all(np.abs(20 * np.log10(np.abs(asym) / np.abs(exact))) > 10.0)


def _cutoff_frequencies(medium, f_max):
    """Roots of the modal equation at k = k₃ (the mode just trapped):
    tan(γ₂H₂) = ωq₁ / (δ₁ γ₂ tanh(ωq₁H₁)), γ₂ = ω√(1/α₂² − 1/α₃²),
    q₁ = √(1/α₃² − 1/α₁²) (the ice is evanescent there)."""
    a1, a2, a3 = medium.ice.speed_m_s, medium.water.speed_m_s, medium.seafloor.speed_m_s
    d1 = medium.ice.density_kg_m3 / medium.water.density_kg_m3
    q1, s2 = np.sqrt(a3 ** -2 - a1 ** -2), np.sqrt(a2 ** -2 - a3 ** -2)

    def modal(f):
        w = 2 * np.pi * f
        return (np.sin(w * s2 * medium.water.thickness_m) * d1 * w * s2
                * np.tanh(w * q1 * medium.ice.thickness_m)
                - w * q1 * np.cos(w * s2 * medium.water.thickness_m))

    grid = np.linspace(1.0, f_max, 20000)
    values = modal(grid)
    change = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    return np.array([brentq(modal, grid[i], grid[i + 1]) for i in change])


def test_mode_cutoffs_from_the_modal_equation_appear_in_the_exact_spectra():
    default = Medium.default()
    medium = Medium(default.ice, default.water, HalfSpace(1800.0, 1700.0, 0.0))
    cutoffs = _cutoff_frequencies(medium, 320.0)
    assert len(cutoffs) >= 6
    # Wavenumber spectrum: each cut-off adds one trapped-mode peak in k₃ < k < k₂.
    for n, fc in enumerate(cutoffs):
        for f, modes in ((0.97 * fc, n), (1.03 * fc, n + 1)):
            w = 2 * np.pi * f
            k = np.linspace(w / 1700.0 * (1 + 1e-6), w / 1440.0 * (1 - 1e-6), 100001)
            g = np.abs(three_layer_kernel(medium, w, k, SOURCE, 15.0))
            peaks, _ = find_peaks(np.log(g), prominence=1.0)
            assert len(peaks) == modes, (fc, f)
    # Frequency spectrum at 1 km: below the first cut-off nothing is trapped.
    f = np.array([0.8, 1.25]) * cutoffs[0]
    level = np.abs(field_table(medium, f, [1000.0], SOURCE, 15.0)[:, 0])
    assert level[1] > 30 * level[0]


def test_point_source_field_broadcasts_like_numpy():
    medium = Medium.default()
    freq, ranges = np.array([100.0, 900.0])[:, None], np.array([3.0, 9.0, 27.0])
    grid = point_source_field(medium, freq, ranges, SOURCE, RECEIVER)
    assert grid.shape == (2, 3)
    assert grid[1, 2] == pytest.approx(point_source_field(medium, 900.0, 27.0, SOURCE,
                                                           RECEIVER), rel=1e-9)


@pytest.mark.parametrize("source, receiver, message", [
    (1.75, RECEIVER, "source depth"), (0.0, RECEIVER, "source depth"),
    (30.5, RECEIVER, "source depth"),
    (SOURCE, 1.0, "receiver depth"), (SOURCE, 31.0, "receiver depth")])
def test_depths_outside_their_layers_are_refused(source, receiver, message):
    with pytest.raises(ValueError, match=message):
        field_table(Medium.default(), [100.0], [10.0], source, receiver)


def test_unknown_model_is_refused():
    with pytest.raises(ValueError, match="model"):
        field_table(Medium.default(), [100.0], [10.0], SOURCE, RECEIVER, model="ray")


@pytest.mark.parametrize("receiver", [2.5, 25.0])
def test_range_grid_interpolation_equals_the_direct_sum(receiver):
    """Many ranges at once go through a range grid (green._RangeGrid): it must
    give the direct sum's field to 1e-8 of the largest |G| at each frequency,
    at ranges on and between grid points, near r = 0 and at the largest."""
    from icefrac_acoustics import TransferFunction
    freq = np.fft.rfftfreq(512, 1 / 20000.0)  # four blocks of 64 up to Nyquist
    transfer = TransferFunction(Medium.default(), freq, SOURCE, receiver, max_range_m=25.0,
                                damping_per_s=40.0)
    ranges = np.concatenate([[1e-3, 0.01, 25.0], np.random.default_rng(3).uniform(0, 25, 60)])
    grid = transfer.for_ranges(10 ** 6)
    assert grid is not transfer and grid.points < 2000
    direct = transfer(ranges)
    error = np.abs(grid(ranges) - direct).max(axis=1) / np.abs(direct).max(axis=1)
    assert error.max() < 1e-8
    assert transfer.for_ranges(10) is transfer  # few ranges: the direct sum


def test_water_depth_factor_survives_a_deep_column():
    """W = e^{iγ₂ζ} + b/e^{iγ₂ζ}: where e^{iγ₂ζ} underflows the seabed's
    term is dropped, not turned into 0/0; elsewhere W is the two-exponential form."""
    from icefrac_acoustics.wavenumber import depth_factor, water_waves
    medium = Medium(Layer(1.75, 917.0, 2745.0), Layer(500.0, 1025.0, 1440.0),
                    HalfSpace(1800.0, 1700.0, 0.5))
    omega = 2 * np.pi * 5000.0 + 3j
    k = np.array([10.0, 21.0, 30.0, 60.0]) - 0.1j  # the last decays past underflow at 400 m
    g2, bottom = water_waves(medium, omega, k)
    w = depth_factor(medium, g2, bottom, 400.0)
    assert np.all(np.isfinite(w)) and w[-1] == 0
    zeta, h2 = 400.0 - 1.75, 500.0
    g3 = vertical_wavenumber(medium.seafloor.wavenumber(omega), k)
    r23 = (1800.0 * g2 - 1025.0 * g3) / (1800.0 * g2 + 1025.0 * g3)
    two = np.exp(1j * g2 * zeta) + r23 * np.exp(1j * g2 * (2 * h2 - zeta))
    assert np.allclose(w[:2], two[:2], rtol=1e-12, atol=0)


def test_lagrange_weights_are_exact_on_grid_points_and_sum_to_one():
    from icefrac_acoustics.wavenumber import lagrange_weights
    position = np.array([0.0, 3.0, 7.25, 40.5, 100.0])
    first, weights = lagrange_weights(position)
    assert np.allclose(weights.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    for row in (0, 1, 4):
        hit = np.flatnonzero(first[row] + np.arange(weights.shape[1]) == position[row])
        assert weights[row, hit[0]] == 1.0 and np.count_nonzero(weights[row]) == 1


def test_gauss_product_is_the_complex_product():
    """Gauss's three real products give Jᵀ Wᵀ to round-off of |J||W|, on
    slices of a wider table (as the range grid reads it) and into ``out``."""
    from icefrac_acoustics.wavenumber import gauss_product
    rng = np.random.default_rng(5)
    j = rng.standard_normal((70, 50)) + 1j * rng.standard_normal((70, 50))
    j *= np.exp(rng.uniform(-8, 8, 50))  # columns of very different sizes
    w = rng.standard_normal((9, 40)) + 1j * rng.standard_normal((9, 40))
    planar = np.stack([j.real, j.imag, j.real + j.imag])[:, 20:60, 5:45]
    expected = j[20:60, 5:45].T @ w.T
    bound = np.abs(j[20:60, 5:45]).T @ np.abs(w).T
    got = gauss_product(planar, w)
    assert got.shape == (40, 9)
    assert (np.abs(got - expected) / bound).max() < 1e-14
    into = np.zeros((40, 20), dtype=complex)
    gauss_product(planar, w, into[:, 3:12])
    assert np.array_equal(into[:, 3:12], got) and not into[:, :3].any()
