"""Jack faces, jack springs and the COD servo on a model plant (pure numpy),
on the paper's 30 m floe at its 0.75 m spacing."""
import numpy as np
import pytest

from icefloe import jack, packing
from icefloe.spec import FloeSpec


@pytest.fixture(scope="module")
def floe():
    spec = FloeSpec(lmin=0.75)
    pk = packing.square_floe(spec.size, spec.notch, spec.particles, spec.lmin, spec.lmax,
                             np.random.default_rng(spec.seed))
    return spec, pk, jack.notch_faces(pk, spec.jack_length, spec.gauge_particles)


def test_faces_are_on_their_sides_near_the_mouth(floe):
    spec, pk, f = floe
    y, x = pk.pos[:, 1], pk.pos[:, 0]
    for ids in (f.upper_jack, f.upper_gauge, f.upper_mouth):
        assert np.all(y[ids] > spec.size / 2)
    for ids in (f.lower_jack, f.lower_gauge, f.lower_mouth):
        assert np.all(y[ids] < spec.size / 2)
    assert np.all(x[np.concatenate([f.upper_jack, f.lower_jack])] <= spec.jack_length)
    assert len(f.upper_gauge) == len(f.lower_gauge) == spec.gauge_particles
    # the gauge sits around a0/5, the mouth gauge at the edge
    assert abs(np.mean(x[f.upper_gauge]) - spec.notch / 5) < 1.5
    assert np.all(x[f.upper_mouth] < 2.0)


def test_every_jack_particle_has_a_spring_across_the_notch(floe):
    spec, pk, f = floe
    pairs = jack.jack_pairs(pk.pos, f)
    assert set(pairs[:, 0]) == set(f.upper_jack)
    assert set(pairs[:, 1]) == set(f.lower_jack)


@pytest.mark.parametrize("gain", [0.7, 1.0, 1.4])
def test_servo_follows_the_ramp_with_the_predicted_offset(gain):
    """Plant: the COD relaxes toward gain·stroke with a 20 ms lag (the floe and
    the springs between stroke and gauge), read one servo interval late.

    In steady ramp tracking the velocity-form PI law needs ki·e = rate (1/g − 1),
    and the filter and the late reading lag the COD by rate (τ_f + Δt); so the
    ramp minus the COD settles at rate (1 − g)/(g ki) − rate (τ_f + Δt), which
    is zero error for a plant that opens the gauge as much as the stroke.
    """
    rate, interval, tau_f, kp, ki = 2e-3, 2.5e-3, 5e-3, 0.3, 10.0
    servo = jack.CodServo(rate, interval, tau_f, kp, ki)
    cod = 0.0
    for n in range(1, 2401):                      # 6 s
        t = n * interval
        stroke = servo.update(t, cod)
        cod += (gain * stroke - cod) * interval / 20e-3
    expected = rate * (1 - gain) / (gain * ki) - rate * (tau_f + interval)
    assert rate * t - cod == pytest.approx(expected, abs=2e-7)
    assert abs(rate * t - cod) < 0.01 * rate * t
