"""A crack jump in elastic ice: its moment tensor, its orders, its record."""
import numpy as np
import pytest

from icefrac_acoustics import ElasticLayer, Medium, spectrum, synthesize
from icefrac_acoustics.plate import ElasticIceSource
from icefrac_acoustics.source import crack_moment_tensor, jump_spectrum
from icefrac_acoustics.synthesis import antialias_response
from icefrac_acoustics.wavenumber import WavenumberIntegral

from test_synthesis import HYDROPHONE, jumps

ELASTIC = Medium.default(ice="elastic")
FS = 20000.0


def oriented(angle_deg, t=0.02, x=20.0, y=15.0):
    """One jump whose normal is ``angle_deg`` from +x, the direction to the
    hydrophone; its running direction fixed along +y, so that only the
    normal turns."""
    ev = jumps(t, x, y=y)
    a = np.radians(angle_deg)
    ev.update(nx=np.array([np.cos(a)]), ny=np.array([np.sin(a)]), tx=np.array([0.0]),
              ty=np.array([1.0]))
    return ev


def test_the_kernels_jumps_are_the_moment_tensors():
    """[u_z] = M_zz/(λ+2μ), [σ_kz] = ik(k̂·M·k̂ − λM_zz/(λ+2μ)) for the crack's
    M = ΔV(λI + 2μnnᵀ), at every direction θ of k̂ from n: the kernel's orders
    0 and 2 carry the constant part and the cos 2θ part."""
    ice = ELASTIC.ice
    n = np.array([np.cos(0.3), np.sin(0.3), 0.0])
    moment = crack_moment_tensor(n, 1.0, ice)
    mu = ice.density_kg_m3 * ice.s_speed_m_s ** 2
    lam = ice.density_kg_m3 * ice.p_speed_m_s ** 2 - 2 * mu
    jumps_m = ElasticIceSource(Medium.default(ice="elastic"), "crack")._jumps().real
    for theta in np.linspace(0.0, np.pi, 7):
        khat = np.array([np.cos(0.3 + theta), np.sin(0.3 + theta), 0.0])
        jump_u = moment[2, 2] / (lam + 2 * mu)
        jump_tau_over_ik = khat @ moment @ khat - lam * moment[2, 2] / (lam + 2 * mu)
        assert jump_u == pytest.approx(jumps_m[0, 0] + np.cos(2 * theta) * jumps_m[1, 0])
        assert jump_tau_over_ik == pytest.approx(jumps_m[0, 1]
                                                 + np.cos(2 * theta) * jumps_m[1, 1])
    assert np.trace(moment) == pytest.approx(3 * (lam + 2 * mu / 3))


@pytest.mark.parametrize("normal, message", [
    ((0.0, 0.6, 0.8), "horizontal and unit"), ((1.0, 1.0, 0.0), "horizontal and unit"),
    ((1.0, 0.0), "three finite numbers"), ((np.nan, 1.0, 0.0), "three finite numbers")])
def test_bad_crack_normals_are_refused(normal, message):
    with pytest.raises(ValueError, match=message):
        crack_moment_tensor(normal, 1.0, ELASTIC.ice)


def test_a_jump_whose_normal_is_not_unit_is_refused_naming_its_row():
    ev = jumps([0.01, 0.02], 20.0)
    ev["nx"] = np.array([0.0, 0.6])
    with pytest.raises(ValueError, match="row 2 is not a unit vector"):
        synthesize(ev, ELASTIC, HYDROPHONE, fs_hz=FS, duration_s=0.2)


def test_elastic_record_spectrum_is_source_times_the_cracks_field():
    t0 = 0.0123
    ev = oriented(30.0, t=t0)
    # the window holds the ringing to 3e-4 at 0.4 s (at 0.2 s, the default, to 6e-3 at 30 Hz)
    rec = synthesize(ev, ELASTIC, HYDROPHONE, fs_hz=FS, window_s=0.4, duration_s=0.8)
    assert rec.meta["ice"] == "elastic" and "spread" in rec.meta["source_model"]
    f, spec = spectrum(rec.p_pa, FS)
    keep = (f > 30) & (f < 6000)
    f, spec = f[keep][::7], spec[keep][::7]
    omega = 2 * np.pi * f
    r = 31.75 - 20.0
    integral = WavenumberIntegral(ElasticIceSource(ELASTIC, "crack"), omega, [5.0], r)
    g0, g2 = integral.direct(5.0, np.array([r]))[:, :, 0]
    field = g0 + np.cos(2 * np.radians(30.0)) * g2
    slant = np.hypot(r, 5.0 - 0.875)
    expected = (jump_spectrum(omega, 1.2, 1e-4, 0.0 / slant, ELASTIC) * field
                * np.exp(1j * omega * t0) * antialias_response(omega, FS))
    assert np.max(np.abs(spec - expected)) / np.max(np.abs(expected)) < 1e-3


def test_orientation_enters_as_cos_2psi():
    """Heard along the normal, across it and at 45°: the order-2 field flips
    sign between the first two and vanishes at 45°, so the 45° record is the
    mean of the others; and the two differ."""
    kwargs = dict(fs_hz=FS, duration_s=0.3)
    along, across, diagonal = (synthesize(oriented(a), ELASTIC, HYDROPHONE, **kwargs).p_pa
                               for a in (0.0, 90.0, 45.0))
    scale = np.abs(diagonal).max()
    assert np.max(np.abs(diagonal - 0.5 * (along + across))) < 1e-9 * scale
    assert np.max(np.abs(along - across)) > 0.1 * scale


def test_soft_elastic_ice_point_crack_record_is_the_fluid_monopoles():
    """Shear speed 10 m/s (with a little shear loss), the crack as a point at
    mid-thickness: its record is the paper's monopole's."""
    soft = Medium(ElasticLayer(1.75, 917.0, 2745.0, 10.0, 0.0, 0.5), ELASTIC.water,
                  ELASTIC.seafloor)
    kwargs = dict(fs_hz=FS, duration_s=0.3, source_depth_m=0.875)
    fluid = synthesize(jumps(0.02, 20.0), Medium.default(), HYDROPHONE, **kwargs).p_pa
    elastic = synthesize(jumps(0.02, 20.0), soft, HYDROPHONE, **kwargs).p_pa
    assert np.max(np.abs(elastic - fluid)) < 1e-3 * np.abs(fluid).max()


def test_fluid_only_models_and_long_windows_are_refused_for_elastic_ice():
    with pytest.raises(ValueError, match="elastic ice takes model='exact'"):
        synthesize(jumps(0.02, 20.0), ELASTIC, HYDROPHONE, fs_hz=FS, model="two-layer")
    with pytest.raises(ValueError, match="window_s"):
        synthesize(jumps(0.02, 20.0), ELASTIC, HYDROPHONE, fs_hz=FS, window_s=0.5)
