"""Ambient noise of the sea: seeded, of a stated spectrum level, one draw per channel.

A hydrophone in the field never hears a crack jump alone. The noise added
here is Gaussian, stationary and independent between hydrophones, with a
one-sided power spectral density set by its spectrum level in dB re 1 µPa²/Hz:

``"flat"``
    The same level at every frequency (white noise).
``"knudsen"``
    The wind-generated noise of the open sea after Knudsen, Alford and
    Emling (1948), "Underwater ambient noise", J. Marine Res. 7, 410–429, as
    summarised in Wenz (1962), "Acoustic ambient noise in the ocean: spectra
    and sources", J. Acoust. Soc. Am. 34, 1936–1956: the level falls by
    5 dB per octave (S ∝ f^(−5/3)), and a sea state is named by its level at
    1 kHz (Knudsen's sea state 1 about 55 dB, sea state 3 about 65 dB).
    The level given is the one at 1 kHz. Knudsen's curves start near 100 Hz;
    below it the level is held at its 100 Hz value (a choice: below there
    shipping and turbulence, not wind, set the level, and they vary by site).
    Under a continuous ice cover the level is the ice's own doing (quiet
    under shore-fast ice, loud while it cracks): give the site's level.

The noise passes the recorder's anti-alias filter, like the signal.
"""
from dataclasses import dataclass, replace
import math

import numpy as np

from .analysis import REFERENCE_PA
from .synthesis import antialias_response

SPECTRA = ("flat", "knudsen")
_KNUDSEN_REFERENCE_HZ = 1000.0
_KNUDSEN_LOWEST_HZ = 100.0
_KNUDSEN_DB_PER_OCTAVE = -5.0


@dataclass(frozen=True)
class AmbientNoise:
    """Ambient noise to add to a record.

    Parameters
    ----------
    level_db : float
        Spectrum level, dB re 1 µPa²/Hz (at 1 kHz for ``"knudsen"``).
    spectrum : {"flat", "knudsen"}
        Spectral shape, see the module docstring.
    seed : int
        Seed of the random draw (numpy's default generator).
    """

    level_db: float
    spectrum: str = "flat"
    seed: int = 0

    def __post_init__(self):
        if not (isinstance(self.level_db, (int, float)) and not isinstance(self.level_db, bool)
                and math.isfinite(self.level_db)):
            raise ValueError(f"AmbientNoise.level_db must be a finite number (dB re 1 µPa²/Hz), "
                             f"got {self.level_db!r}")
        if self.spectrum not in SPECTRA:
            raise ValueError(f"AmbientNoise.spectrum must be one of {SPECTRA}, "
                             f"got {self.spectrum!r}")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"AmbientNoise.seed must be a whole number >= 0, got {self.seed!r}")

    def level_at(self, freq_hz):
        """Spectrum level at ``freq_hz``, dB re 1 µPa²/Hz."""
        freq_hz = np.asarray(freq_hz, dtype=float)
        if self.spectrum == "flat":
            return np.full(freq_hz.shape, float(self.level_db))
        octaves = np.log2(np.maximum(freq_hz, _KNUDSEN_LOWEST_HZ) / _KNUDSEN_REFERENCE_HZ)
        return self.level_db + _KNUDSEN_DB_PER_OCTAVE * octaves

    def as_dict(self):
        return {"level_db_re_1uPa2_per_hz": self.level_db, "spectrum": self.spectrum,
                "seed": self.seed,
                "level_reference": "at every frequency" if self.spectrum == "flat"
                else f"at {_KNUDSEN_REFERENCE_HZ:g} Hz, {_KNUDSEN_DB_PER_OCTAVE:g} dB/octave, "
                     f"held below {_KNUDSEN_LOWEST_HZ:g} Hz (Knudsen et al. 1948)"}


def ambient_noise(noise, n_channels, n_samples, fs_hz, antialias=True):
    """Draw noise for ``n_channels`` hydrophones, Pa, shape (n_channels, n_samples).

    White Gaussian samples of unit variance have the one-sided density
    2/fs; each frequency is scaled by √(S(f) fs / 2), S the density of
    ``noise`` in Pa²/Hz, and filtered by the recorder's anti-alias response
    (:func:`.synthesis.antialias_response`) when ``antialias``. No DC.
    """
    rng = np.random.default_rng(noise.seed)
    white = rng.standard_normal((n_channels, n_samples))
    freq = np.fft.rfftfreq(n_samples, 1.0 / fs_hz)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is said below
        density = REFERENCE_PA ** 2 * 10.0 ** (noise.level_at(freq) / 10.0)
        gain = np.sqrt(density * fs_hz / 2.0)
        if antialias:
            # numpy's forward transform is this package's conjugate convention.
            gain = gain * np.conj(antialias_response(2.0 * np.pi * freq, fs_hz))
        gain[0] = 0.0
        drawn = np.fft.irfft(np.fft.rfft(white, axis=1) * gain, n=n_samples, axis=1)
    if not np.isfinite(drawn).all():
        raise ValueError(f"AmbientNoise.level_db = {noise.level_db:g} dB re 1 µPa²/Hz: its "
                         "pressure is beyond what a float holds")
    return drawn


def add_noise(record, noise, antialias=True):
    """The record with ``noise`` added to every channel (a new Record).

    Its ``meta["noise"]`` says what was added; the noise-free record is
    left as it was.
    """
    channels = record.channels
    noisy = channels + ambient_noise(noise, channels.shape[0], channels.shape[1],
                                     record.fs_hz, antialias)
    meta = dict(record.meta, noise=noise.as_dict())
    return replace(record, p_pa=noisy.reshape(record.p_pa.shape), meta=meta)
