import pytest

from icefrac_acoustics import HalfSpace, Layer, Medium


def test_default_stack_has_the_papers_numbers():
    m = Medium.default()
    assert (m.ice.thickness_m, m.ice.speed_m_s) == (1.75, 2745.0)
    assert m.seabed_m == pytest.approx(30.0)
    assert m.max_speed_m_s == 2745.0


@pytest.mark.parametrize("make, field", [
    (lambda: Layer(-1.0, 917.0, 2745.0), "thickness_m"),
    (lambda: Layer(1.0, 0.0, 2745.0), "density_kg_m3"),
    (lambda: Layer(1.0, 917.0, float("nan")), "speed_m_s"),
    (lambda: HalfSpace(1800.0, -5.0), "speed_m_s"),
    (lambda: HalfSpace(1800.0, 1700.0, -0.5), "attenuation_db_per_wavelength"),
    (lambda: Medium.default(ice_thickness_m=40.0), "total_depth_m"),
    (lambda: Medium(Layer(1, 1, 1), HalfSpace(1, 1), HalfSpace(1, 1)), "water"),
    (lambda: Medium(HalfSpace(1, 1), Layer(1, 1, 1), HalfSpace(1, 1)), "ice must be a Layer or"),
    (lambda: Medium.default(ice="solid"), "ice must be one of"),
])
def test_invalid_values_name_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_attenuation_gives_the_wavenumber_a_positive_imaginary_part():
    k = HalfSpace(1800.0, 1700.0, 0.5).wavenumber(1000.0)
    # 0.5 dB per wavelength: |p| falls by 0.5 dB over λ = 2π/Re k.
    loss_db = 20 * 0.4342944819 * k.imag * 2 * 3.141592653589793 / k.real
    assert loss_db == pytest.approx(0.5, rel=1e-9)


def test_default_elastic_ice_is_the_same_plate_with_shear():
    fluid, elastic = Medium.default(), Medium.default(ice="elastic")
    assert elastic.elastic and not fluid.elastic
    assert (elastic.ice.thickness_m, elastic.ice.density_kg_m3, elastic.ice.p_speed_m_s) == \
        (fluid.ice.thickness_m, fluid.ice.density_kg_m3, fluid.ice.speed_m_s)
    assert elastic.ice.poissons_ratio == pytest.approx(0.2427, abs=1e-4)
    assert elastic.max_speed_m_s == 2745.0


def test_a_stack_with_its_seafloor_elsewhere_keeps_everything_else():
    medium = Medium.default(ice="elastic")
    shallow = medium.with_seabed(15.0)
    assert shallow.seabed_m == pytest.approx(15.0) and shallow.ice == medium.ice
    assert shallow.seafloor == medium.seafloor
    assert shallow.water.speed_m_s == medium.water.speed_m_s
    with pytest.raises(ValueError, match="must exceed the ice's thickness"):
        medium.with_seabed(1.75)
