"""The ambient noise of an observed record: its spectrum level, measured where it is quietest.

An identification adds to every simulated record the noise the observation
was heard in (:mod:`.simulate`), so it has to know its level. A field team
may give it (``observation.json``'s ``noise_level_db``); otherwise it is
measured here: the record is cut into pairs of windows of :data:`WINDOW_S`,
the pairs whose first window is among the quietest :data:`QUIET_SHARE` (by
mean square, over all channels; at least :data:`MIN_WINDOWS`) are taken as
noise alone, and the periodograms of their second windows give the level:
per frequency the median over the windows over ln 2 (a periodogram of
Gaussian noise is exponentially distributed about its mean), then the median
over :data:`BAND_FRACTION` of the Nyquist band, in dB re 1 µPa²/Hz (flat, as
:class:`icefrac_acoustics.AmbientNoise` ``"flat"`` makes it). Choosing by one
window and measuring the other keeps the choice from favouring the noise's
own quiet moments (which would read low); the medians keep out a crack
jump's sound that reaches into a chosen window. A record quieter than
:data:`NOISE_FREE_BELOW_DB` is taken as noise-free (a synthetic record: no
hydrophone is that quiet, nor is the sea) and its simulations get none.
"""
import numpy as np
from scipy.signal import periodogram

from icefrac_acoustics.analysis import REFERENCE_PA

#: Length of the windows the record is cut into, s.
WINDOW_S = 0.01
#: The share of the windows, the quietest, taken as noise alone.
QUIET_SHARE = 0.1
MIN_WINDOWS = 8
#: The band the level is the median over, as fractions of the Nyquist frequency
#: (below the recorder's anti-alias roll-off).
BAND_FRACTION = (0.02, 0.6)
#: Below this level (dB re 1 µPa²/Hz) a record is noise-free.
NOISE_FREE_BELOW_DB = 0.0


def noise_level_db(p_pa, fs_hz):
    """The spectrum level of the noise in ``p_pa`` ((channels, samples), Pa,
    sampled at ``fs_hz``), dB re 1 µPa²/Hz, or None for a noise-free record."""
    p = np.atleast_2d(np.asarray(p_pa, float))
    width = int(round(WINDOW_S * fs_hz))
    count = p.shape[1] // (2 * width)
    if count * p.shape[0] < MIN_WINDOWS:
        raise ValueError(f"a record of {p.shape[1] / fs_hz:g} s is too short to measure its "
                         f"noise in windows of {WINDOW_S:g} s")
    pairs = p[:, :2 * count * width].reshape(p.shape[0] * count, 2, width)
    power = np.mean(pairs[:, 0] ** 2, axis=1)
    quiet = pairs[np.argsort(power)[:max(MIN_WINDOWS, int(QUIET_SHARE * len(pairs)))], 1]
    freq, density = periodogram(quiet, fs=fs_hz, window="hann", detrend="constant", axis=1)
    nyquist = 0.5 * fs_hz
    band = (freq >= BAND_FRACTION[0] * nyquist) & (freq <= BAND_FRACTION[1] * nyquist)
    level = float(np.median(np.median(density[:, band], axis=0))) / np.log(2.0)
    if not level > 0:
        return None
    db = 10.0 * np.log10(level / REFERENCE_PA ** 2)
    return None if db < NOISE_FREE_BELOW_DB else db
