"""Elastic ice against closed forms: the fluid limit, the plate's guided waves,
reciprocity of the moment-tensor coupling, the source spread over the thickness."""
import numpy as np
import pytest
from scipy.optimize import brentq

from icefrac_acoustics import ElasticLayer, HalfSpace, Layer, Medium, point_source_field
from icefrac_acoustics.plate import (ElasticIceSource, _Plate, coincidence_frequency, dispersion,
                                     flexural_wavenumber, ice_reflection, scholte_speed)
from icefrac_acoustics.wavenumber import depth_factor, vertical_wavenumber, water_waves

SOURCE, RECEIVER = 0.875, 5.0
DEFAULT = Medium.default(ice="elastic")


def with_ice(ice, medium=DEFAULT):
    return Medium(ice, medium.water, medium.seafloor)


def free_plate(medium=DEFAULT):
    """The water's density taken (nearly) to zero: the plate is free."""
    return Medium(medium.ice, Layer(medium.water.thickness_m, 1e-9, medium.water.speed_m_s),
                  HalfSpace(1e-9, medium.seafloor.speed_m_s))


def guided(medium, w, k):
    """The dispersion function over the water's own factor −iγ₂(1 − b): real
    for real k beyond the ice's shear wavenumber, in the water propagating
    (the free plate) or not."""
    g2, bottom = water_waves(medium, w, k)
    return (dispersion(medium, w, k) / (-1j * g2 * (1 - bottom))).real


def flexural_pole(medium, f_hz, low, high):
    """The root of the kernel's dispersion function in (low, high) rad/m."""
    w = 2 * np.pi * f_hz
    return brentq(lambda k: guided(medium, w, k), low, high, xtol=1e-14, rtol=1e-13)


def bracket_last_root(medium, f_hz, high):
    """The last sign change of :func:`guided` below ``high``, beyond the water's
    wavenumber (a loaded plate's waves there leak) and the ice's shear."""
    w = 2 * np.pi * f_hz
    start = w / min(medium.water.speed_m_s if medium.water.density_kg_m3 > 1 else np.inf,
                    medium.ice.s_speed_m_s)
    k = np.linspace(start * (1 + 1e-6), high, 40001)
    d = guided(medium, w, k)
    change = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    return k[change[-1]], k[change[-1] + 1]


def test_shear_speed_to_zero_gives_the_fluid_ice_field():
    """An explosion in ice of vanishing shear speed is the fluid ice's monopole,
    the error falling like β². The limit is not uniform in k (beyond the shear
    wavenumber a solid stays a solid: the fields meet as k_β ζ grows), and a
    lossless soft plate rings at its thickness-shear resonances, which a
    little shear loss (0.5 dB/λ) damps."""
    fluid = Medium.default()
    freq, ranges = np.array([[100.0], [500.0], [2000.0]]), np.array([5.0, 21.75])
    expected = point_source_field(fluid, freq, ranges, SOURCE, RECEIVER)
    errors = []
    for shear in (30.0, 10.0):
        soft = with_ice(ElasticLayer(1.75, 917.0, 2745.0, shear, 0.0, 0.5), fluid)
        field = point_source_field(soft, freq, ranges, SOURCE, RECEIVER)
        errors.append(np.max(np.abs(field - expected)) / np.max(np.abs(expected)))
    assert errors[1] < 1e-4
    assert errors[0] > 5 * errors[1]


def test_plate_operators_tend_to_the_fluids():
    """R_f → −1 (pressure release), R_b and t_b → the fluid interface's, at k ≪ k_β."""
    soft = with_ice(ElasticLayer(1.75, 917.0, 2745.0, 0.01), Medium.default())
    omega, k = 2 * np.pi * 300.0, np.array([0.2, 1.0, 2.0]) - 0.05j
    g2, bottom = water_waves(soft, omega, k)
    plate = _Plate(soft, omega, k, g2, bottom)
    g1 = vertical_wavenumber(omega / 2745.0, k)
    r12 = (1025.0 * g1 - 917.0 * g2) / (1025.0 * g1 + 917.0 * g2)
    # the water column's reflection seen from the ice: r₁₂ with the seabed behind it
    reflection = (r12 + bottom) / (1.0 + r12 * bottom)
    assert np.allclose(plate.f11, -1.0, rtol=0, atol=1e-6)
    assert np.allclose(plate.b11, reflection, rtol=1e-6, atol=0)
    # pressure transmitted into the water per P potential: (ρ₂/ρ₁) t_b (1 + b)
    transmission = 1025.0 / 917.0 * plate.t1 * (1 + bottom)
    assert np.allclose(transmission, (1 + r12) * (1 + bottom) / (1 + r12 * bottom), rtol=1e-6)


def reciprocal_pressure(medium, omega, k, source_depth, receiver_depth, lam_mu):
    """−M:ε at the source point from a unit volume injection at the receiver,
    in the k-domain (per unit ΔV): returns (−(λ+μ)ε_xx − λε_zz, −μ ε_xx,
    −K(ε_xx + ε_zz)) for the crack's orders 0 and 2 and the explosion."""
    lam, mu = lam_mu
    g2, bottom = water_waves(medium, omega, k)
    top = ice_reflection(medium, omega, k)
    plate = _Plate(medium, omega, k, g2, np.zeros_like(g2))
    w = depth_factor(medium, g2, bottom, receiver_depth)
    up = w / (2j * g2) / (1.0 - top * bottom)   # up-going wave arriving at the ice
    ea, eb, a, b, c = plate.ea, plate.eb, plate.a, plate.b, plate.c
    q11, q12 = ea * plate.f11 * ea, ea * plate.f12 * eb
    q21, q22 = eb * plate.f21 * ea, eb * plate.f22 * eb
    x1, x2 = -c * (q11 - 1.0) - a * q21, -c * q12 - a * (q22 + 1.0)
    v1, v2 = x2, -x1
    u1, u2 = q11 * v1 + q12 * v2, q21 * v1 + q22 * v2
    displacement = 1j * plate.ga * (u1 - v1) + 1j * k * (u2 + v2)
    scale = 1j * g2 * up * (top - 1.0) / displacement
    v1, v2 = v1 * scale, v2 * scale
    d1 = plate.f11 * ea * v1 + plate.f12 * eb * v2   # down-going, leaving the top
    d2 = plate.f21 * ea * v1 + plate.f22 * eb * v2
    h, thickness = source_depth, medium.ice.thickness_m
    phi = d1 * np.exp(1j * plate.ga * h) + v1 * np.exp(1j * plate.ga * (thickness - h))
    dpsi = 1j * plate.gb * (d2 * np.exp(1j * plate.gb * h)
                            - v2 * np.exp(1j * plate.gb * (thickness - h)))
    exx = -k * k * phi - 1j * k * dpsi
    ezz = -plate.ga ** 2 * phi + 1j * k * dpsi
    bulk = lam + 2 * mu / 3
    return -(lam + mu) * exx - lam * ezz, -mu * exx, -bulk * (exx + ezz)


@pytest.mark.parametrize("receiver", [2.5, 12.0])
def test_moment_tensor_coupling_obeys_reciprocity(receiver):
    """The pressure in the water of a crack (both orders) and of an explosion
    in the ice equals −M:ε there of a volume source at the receiver, computed
    the other way (through the ice's reflection and the plate's admittance):
    catches a sign or a factor two in the jumps or the emitted waves."""
    medium = with_ice(ElasticLayer(1.75, 917.0, 2745.0, 1600.0, 0.3, 0.5))
    omega = 2 * np.pi * np.array([[40.0], [700.0], [3000.0]]) + 5j
    k = np.array([0.1, 0.5, 2.0, 9.0, 20.0, 60.0]) - 0.2j
    waves = water_waves(medium, omega, k)
    w = depth_factor(medium, *waves, receiver)
    scale = medium.ice.density_kg_m3 * omega ** 2 / 2.0
    crack = ElasticIceSource(medium, "crack", 0.6).coefficients(omega, k, waves)
    explosion = ElasticIceSource(medium, "explosion", 0.6).coefficients(omega, k, waves)
    direct = (-scale * crack[0] * w, scale * crack[1] * w, -scale * explosion[0] * w)
    other = reciprocal_pressure(medium, omega, k, 0.6, receiver, medium.ice.lame())
    for mine, theirs in zip(direct, other):
        assert np.allclose(mine, theirs, rtol=1e-8, atol=1e-14 * np.abs(theirs).max())


@pytest.mark.parametrize("kind, depth", [("crack", None), ("crack", 0.3), ("explosion", 1.2)])
def test_compiled_plate_coefficients_are_the_numpy_forms(kind, depth):
    source = ElasticIceSource(DEFAULT, kind, depth)
    omega = 2 * np.pi * np.array([[150.0], [2200.0], [8000.0]]) + 17j
    k = np.array([1e-4, 0.3, 3.0, 9.0, 30.0, 60.0]) - 0.14j
    waves = water_waves(DEFAULT, omega, k)
    compiled = source.coefficients(omega, k, waves)
    scale = 2 * 1025.0 / 917.0
    reference = np.stack([(-scale if m == 0 else scale)
                          * source._transmitted(omega, k, waves, ju, 1j * k * jt)
                          for m, (ju, jt) in zip(source.orders, source._jumps())])
    # equal to the conditioning of the reflection form (1e-11 at 150 Hz, 60 rad/m)
    assert np.allclose(compiled, reference, rtol=1e-9, atol=0)


def test_spread_over_the_thickness_is_the_mean_of_point_sources():
    omega, k = 2 * np.pi * np.array([[60.0], [900.0]]) + 2j, np.array([0.3, 3.0, 11.0]) - 0.1j
    waves = water_waves(DEFAULT, omega, k)
    spread = ElasticIceSource(DEFAULT, "crack").coefficients(omega, k, waves)
    x, weights = np.polynomial.legendre.leggauss(40)
    depths = 0.875 * (1 + x)
    points = sum(wt / 2 * ElasticIceSource(DEFAULT, "crack", h).coefficients(omega, k, waves)
                 for h, wt in zip(depths, weights))
    assert np.allclose(spread, points, rtol=1e-10, atol=0)


@pytest.mark.parametrize("loaded", [True, False])
def test_flexural_pole_tends_to_the_thin_plate_law(loaded):
    """At low frequency the kernel's slowest pole is Kirchhoff's flexural wave,
    D k⁴ = ρHω² (+ the water's added mass ρ₂ω²/√(k² − k₂²)); its departure
    shrinks like (kH)² as the frequency falls."""
    medium = DEFAULT if loaded else free_plate()
    departures = []
    for f in (1.0, 2.0, 5.0):
        thin = flexural_wavenumber(medium, 2 * np.pi * f, loaded=loaded)
        pole = flexural_pole(medium, f, *bracket_last_root(medium, f, 2 * thin))
        departures.append(pole / thin - 1)
    print(departures)
    assert 0 < departures[0] < 0.003
    assert departures[0] < departures[1] < departures[2] < 0.01


def rayleigh_lamb_antisymmetric(ice, f_hz, low, high):
    w, h = 2 * np.pi * f_hz, ice.thickness_m / 2
    ka, kb = w / ice.p_speed_m_s, w / ice.s_speed_m_s

    def equation(k):
        p, q = np.sqrt(k * k - ka * ka), np.sqrt(k * k - kb * kb)
        return (np.tanh(q * h) * 4 * k * k * p * q
                - np.tanh(p * h) * (2 * k * k - kb * kb) ** 2)
    return brentq(equation, low, high, xtol=1e-14, rtol=1e-13)


def test_free_plate_flexural_pole_is_rayleigh_lamb():
    """With the water's density taken to zero the flexural pole is the
    Rayleigh–Lamb equation's antisymmetric root,
    tanh(qH/2)/tanh(pH/2) = (2k² − k_β²)²/(4k²pq), at every frequency."""
    medium = free_plate()
    for f in (10.0, 100.0, 500.0, 2000.0):
        low, high = bracket_last_root(medium, f, 4 * 2 * np.pi * f / 1469.0 + 1.0)
        pole = flexural_pole(medium, f, low, high)
        exact = rayleigh_lamb_antisymmetric(medium.ice, f, low, high)
        assert pole == pytest.approx(exact, rel=1e-9)


def test_coincidence_of_the_free_plate_and_the_loaded_plate_that_has_none():
    """The free plate's flexural wave reaches the water's speed at the
    coincidence frequency: 251 Hz by the thin-plate law for the default plate,
    but the 1.75 m plate is not thin there (kH ≈ 1), and its exact flexural
    wave, which tends to Rayleigh's 1,469 m/s, reaches 1,440 m/s only near
    1.1 kHz (the kernel's pole and Rayleigh–Lamb's agree). Under water the
    wave is slowed below the water at every frequency and tends to the
    ice–water interface wave (1,084 m/s)."""
    thin = coincidence_frequency(DEFAULT)
    assert thin == pytest.approx(251.2, abs=0.1)
    free = free_plate()

    def excess_speed(f, exact_plate):
        low, high = bracket_last_root(free, f, 8 * 2 * np.pi * f / 1469.0)
        root = (rayleigh_lamb_antisymmetric(free.ice, f, low, high) if exact_plate
                else flexural_pole(free, f, low, high))
        return 2 * np.pi * f / root - 1440.0
    from_kernel = brentq(excess_speed, 100.0, 2000.0, args=(False,), xtol=1e-6)
    from_rayleigh_lamb = brentq(excess_speed, 100.0, 2000.0, args=(True,), xtol=1e-6)
    assert from_kernel == pytest.approx(from_rayleigh_lamb, rel=1e-6)
    assert 1000.0 < from_kernel < 1250.0
    for f in (from_kernel / 4, from_kernel, 5 * from_kernel):
        low, high = bracket_last_root(DEFAULT, f, 8 * 2 * np.pi * f / 1084.0)
        speed = 2 * np.pi * f / flexural_pole(DEFAULT, f, low, high)
        assert speed < scholte_speed(DEFAULT) * 1.001 < 1440.0
    assert speed == pytest.approx(scholte_speed(DEFAULT), rel=1e-3)


@pytest.mark.parametrize("receiver, damping", [(2.5, 17.08), (5.0, 17.08), (25.0, 17.08),
                                               (5.0, 8.8)])
def test_elastic_field_is_converged_and_passes_no_pole_below_the_axis(receiver, damping,
                                                                      monkeypatch):
    """The crack's field at the synthesis's complex frequencies (ω + 17i, and
    ω + 8.8i of a 0.4 s window), with the plate's contour no deeper than
    0.26/H where its complex modes are (Re k < 2.5/H) and the fluid stack's
    11/r_max beyond, against a contour three times shallower everywhere,
    finer panels and a farther end (e^{−60}): 1e-7. Near 1.35 kHz a complex
    mode of the plate (0.8 − 0.8i rad/m at 1,333 Hz) lies above the contour
    the fluid stack's rule would take (11/r_max = 0.94 rad/m, a 45° corner):
    that contour's field is wrong there by orders of magnitude. At 0 Hz
    (ω = iσ) the flexural pole lies some 38° below the axis, above a 45°
    corner: the plate's contour turns the corner at 27°."""
    import icefrac_acoustics.plate as plate
    import icefrac_acoustics.wavenumber as wavenumber
    freq = np.concatenate([[0.0, 4.88, 97.7, 1333.0, 1357.4, 1049.8, 1098.6, 449.2, 903.3],
                           np.linspace(2000.0, 9000.0, 4)])
    omega = 2 * np.pi * freq + 1j * damping
    ranges = np.array([1.0, 6.0, 11.75])

    def field(depth_scale=1.0, reach=plate.complex_mode_reach):
        monkeypatch.setattr(plate, "plate_contour_depth",
                            lambda ice: depth_scale * 0.26 / ice.thickness_m)
        monkeypatch.setattr(plate, "complex_mode_reach", reach)
        integral = wavenumber.WavenumberIntegral(ElasticIceSource(DEFAULT, "crack"), omega,
                                                 [receiver], 11.75)
        return integral.direct(receiver, ranges)
    default = field()
    with monkeypatch.context() as fluid_rule:  # the fluid stack's contour
        fluid_rule.setattr(ElasticIceSource, "shallow_contour", None)
        deep = field()
    monkeypatch.setattr(wavenumber, "_GL_X", np.polynomial.legendre.leggauss(48)[0])
    monkeypatch.setattr(wavenumber, "_GL_W", np.polynomial.legendre.leggauss(48)[1])
    monkeypatch.setattr(wavenumber, "_EVANESCENT_EXPONENT", 60.0)
    reference = field(1 / 3, lambda ice: np.inf)
    scale = np.abs(reference).max(axis=(0, 2), keepdims=True)
    assert np.max(np.abs(default - reference) / scale) < 1e-7
    if damping > 10:
        wrong = np.abs(deep - reference)[:, 3:5] / scale[:, 3:5]
        assert np.max(wrong) > 10.0


def test_source_in_the_water_under_ice_of_water_is_the_image_pair():
    """Ice of the water's own density and speed: the field of a monopole in
    the water is its free field and the pressure-release image at z = 0."""
    water = Layer(28.25, 1025.0, 1440.0)
    medium = Medium(Layer(1.75, 1025.0, 1440.0), water, HalfSpace(1025.0, 1440.0))
    freq, ranges, zs, z = np.array([[40.0], [900.0]]), np.array([3.0, 20.0]), 10.0, 4.0
    field = point_source_field(medium, freq, ranges, zs, z)
    k = 2 * np.pi * freq / 1440.0
    direct, image = np.hypot(ranges, z - zs), np.hypot(ranges, z + zs)
    expected = np.exp(1j * k * direct) / direct - np.exp(1j * k * image) / image
    assert np.max(np.abs(field - expected) / np.abs(expected)) < 1e-6


def test_source_in_the_water_sees_soft_elastic_ice_as_fluid():
    fluid = Medium.default()
    freq, ranges, zs = np.array([[200.0], [1000.0]]), np.array([4.0, 15.0]), 12.0
    expected = point_source_field(fluid, freq, ranges, zs, RECEIVER)
    soft = with_ice(ElasticLayer(1.75, 917.0, 2745.0, 10.0, 0.0, 0.5), fluid)
    field = point_source_field(soft, freq, ranges, zs, RECEIVER)
    assert np.max(np.abs(field - expected)) < 1e-3 * np.max(np.abs(expected))


@pytest.mark.parametrize("kwargs, message", [
    (dict(s_speed_m_s=2745.0), "s_speed_m_s.*below p_speed_m_s"),
    (dict(s_speed_m_s=2500.0), "Poisson's ratio"),
    (dict(s_speed_m_s=-1.0), "s_speed_m_s must be a positive"),
    (dict(p_attenuation_db_per_wavelength=-0.1), "p_attenuation_db_per_wavelength"),
    (dict(s_attenuation_db_per_wavelength=float("nan")), "s_attenuation_db_per_wavelength"),
    (dict(thickness_m=0.0), "thickness_m"),
])
def test_bad_elastic_layers_are_refused_by_name(kwargs, message):
    values = dict(thickness_m=1.75, density_kg_m3=917.0, p_speed_m_s=2745.0, s_speed_m_s=1600.0)
    values.update(kwargs)
    with pytest.raises(ValueError, match=message):
        ElasticLayer(**values)


def test_fluid_only_models_refuse_elastic_ice_and_water_sources():
    with pytest.raises(ValueError, match="model 'asymptotic'"):
        point_source_field(DEFAULT, 100.0, 10.0, SOURCE, RECEIVER, model="asymptotic")
    with pytest.raises(ValueError, match="model 'two-layer'"):
        point_source_field(Medium.default(), 100.0, 10.0, 10.0, RECEIVER, model="two-layer")
    with pytest.raises(ValueError, match="source depth"):
        point_source_field(DEFAULT, 100.0, 10.0, 1.75, RECEIVER)
    with pytest.raises(ValueError, match="ElasticLayer"):
        ElasticIceSource(Medium.default())


def test_elastic_range_grid_interpolation_equals_the_direct_sum():
    """The crack's field through the range grid (wavenumber.RangeGrid), each
    order alone, against the direct sum at ranges on and between grid points,
    near r = 0 and at the largest, at the synthesis's complex frequencies to
    Nyquist at 20 kHz, 5 m deep: the plate's field is strong up to the
    water's wavenumber, near the grid's band, and the grid gives 3e-8 (order
    0) and 5e-7 (order 2) of the largest |G| at a frequency above 8 kHz
    (beyond the records' anti-alias corner), 5e-9 below; a grid 10 % sparser
    or with shorter stencils loses more than a factor 2."""
    from icefrac_acoustics.wavenumber import WavenumberIntegral
    freq = np.fft.rfftfreq(512, 1 / 20000.0)  # four blocks of 64
    omega = 2 * np.pi * freq + 1j * 17.1
    integral = WavenumberIntegral(ElasticIceSource(DEFAULT, "crack"), omega, [RECEIVER], 22.0)
    ranges = np.concatenate([[1e-3, 0.01, 22.0], np.random.default_rng(3).uniform(0, 22, 60)])
    direct = integral.direct(RECEIVER, ranges)
    grid = integral.range_grid()
    above = freq > 8000.0
    for o, (high, low) in enumerate([(1e-7, 2e-8), (1e-6, 2e-8)]):
        alone = np.zeros((2, ranges.size))
        alone[o] = 1.0
        error = (np.abs(grid(RECEIVER, ranges, alone).T - direct[o]).max(axis=1)
                 / np.abs(direct[o]).max(axis=1))
        assert error[above].max() < high and error[~above].max() < low


def zeros_above_the_contour(medium, omega, path):
    """The zeros of the dispersion function between the real axis and a
    contour (its points in order from k = 0): the argument principle on the
    axis out to the contour's end and back along it, the samples halved
    until no step turns the phase by more than 0.5 rad."""
    start = 1e-6 * path[1]
    loop = np.concatenate([[abs(start), path[-1].real], path[:0:-1], [start, abs(start)]])
    k = np.concatenate([np.linspace(a, b, max(2, int(abs(b - a) / 0.01)), endpoint=False)
                        for a, b in zip(loop[:-1], loop[1:])] + [loop[-1:]])
    d = dispersion(medium, omega, k)
    for _ in range(40):
        coarse = np.flatnonzero(np.abs(np.angle(d[1:] / d[:-1])) > 0.5)
        if coarse.size == 0:
            break
        mid = 0.5 * (k[coarse] + k[coarse + 1])
        k, d = np.insert(k, coarse + 1, mid), np.insert(d, coarse + 1,
                                                        dispersion(medium, omega, mid))
    assert coarse.size == 0
    return -int(np.rint(np.angle(d[1:] / d[:-1]).sum() / (2 * np.pi)))  # clockwise


def contour_path(integral):
    """An integral's contour from k = 0: its fine corner's nodes, then the rest."""
    import icefrac_acoustics.wavenumber as wavenumber
    fine = wavenumber._CORNER_PANELS * wavenumber._NODES_PER_PANEL
    return np.concatenate([[0.0], integral.nodes[:fine], integral.nodes[integral._main:]])


# thickness (m), shear speed (m/s, Poisson's ratio 0.24 and 0.42 with the
# default's 2,745 m/s), and where benchmarks/bench_plate_modes.py finds the
# complex mode nearest the contour at 8.56/s (Hz)
OTHER_PLATES = {"thin": (0.3, 1600.0, 7991.0), "thin, ν 0.42": (0.3, 1019.4, 3391.0),
                "thick": (4.0, 1600.0, 598.0)}


@pytest.mark.parametrize("plate", OTHER_PLATES)
def test_other_plates_contour_passes_above_their_complex_modes(plate, monkeypatch):
    """A thin (0.3 m, Poisson's ratio 0.24 and 0.42) and a thick (4 m) plate
    at 8.56/s (a 0.41 s window, the least damping the synthesis allows), at
    0 Hz (the flexural pole near the contour's corner), at the complex mode
    nearest the contour and at the thickness resonances β/2H and α/2H: no
    zero of the dispersion function between the real axis and the contour
    (argument principle); and the crack's field against a contour three
    times shallower everywhere, 48-node panels and a farther end, 1e-6
    (4.8e-7 measured, at 0 Hz on the thin plate: the flexural pole lies
    0.02/H below the corner's ray). The fluid stack's contour (a 45° corner
    0.94 rad/m deep) leaves the nearest mode above it, and its field there
    is wrong by 27 and 1,100 times its largest |G| (thin plates) and 4 %
    (thick)."""
    import icefrac_acoustics.plate as plate_module
    import icefrac_acoustics.wavenumber as wavenumber
    thickness, shear, mode_hz = OTHER_PLATES[plate]
    medium = with_ice(ElasticLayer(thickness, 917.0, 2745.0, shear),
                      Medium.default(ice_thickness_m=thickness))
    spacing = 20000.0 / 8192
    freq = np.rint(np.array([0.0, mode_hz, shear / (2 * thickness), 2745.0 / (2 * thickness)])
                   / spacing) * spacing
    omega = 2 * np.pi * freq + 1j * np.log(1 / 0.03) / (8192 / 20000.0)
    source = ElasticIceSource(medium, "crack")
    ranges = np.array([1.0, 6.0, 11.75])

    def integral():
        return wavenumber.WavenumberIntegral(source, omega, [RECEIVER], ranges[-1])
    own = integral()
    path = contour_path(own)
    assert [zeros_above_the_contour(medium, w, path) for w in omega] == [0, 0, 0, 0]
    with monkeypatch.context() as fluid_rule:  # the fluid stack's contour
        fluid_rule.setattr(ElasticIceSource, "shallow_contour", None)
        deep = integral()
        assert zeros_above_the_contour(medium, omega[1], contour_path(deep)) > 0
        deep = deep.direct(RECEIVER, ranges)
    field = own.direct(RECEIVER, ranges)
    depth = plate_module.plate_contour_depth
    monkeypatch.setattr(plate_module, "plate_contour_depth", lambda ice: depth(ice) / 3)
    monkeypatch.setattr(plate_module, "complex_mode_reach", lambda ice: np.inf)
    monkeypatch.setattr(wavenumber, "_GL_X", np.polynomial.legendre.leggauss(48)[0])
    monkeypatch.setattr(wavenumber, "_GL_W", np.polynomial.legendre.leggauss(48)[1])
    monkeypatch.setattr(wavenumber, "_EVANESCENT_EXPONENT", 60.0)
    reference = integral().direct(RECEIVER, ranges)
    scale = np.abs(reference).max(axis=(0, 2), keepdims=True)
    assert np.max(np.abs(field - reference) / scale) < 1e-6
    assert np.max(np.abs(deep - reference)[:, 1] / scale[:, 1]) > 1e-2
