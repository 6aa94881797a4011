"""What a record says: its RMS history (paper's Fig. 13), spectrum and spectrogram."""
import numpy as np
from scipy import signal

# Reference pressure of underwater acoustics: levels in dB re 1 µPa²/Hz.
REFERENCE_PA = 1e-6


def rms_history(p, fs_hz, window_s=0.012, hop_s=None):
    """RMS pressure over consecutive windows, √(T̄⁻¹∫ P² dt) (paper's Fig. 13).

    Parameters
    ----------
    p : array_like
        Pressure samples, Pa.
    fs_hz : float
        Sampling rate, Hz.
    window_s : float
        Averaging time T̄, s; the paper's 12 ms by default.
    hop_s : float or None
        Step between window starts, s; None: ``window_s`` (no overlap).

    Returns
    -------
    t_s : ndarray
        Centre time of each window, s.
    rms_pa : ndarray
        RMS pressure, Pa. A last window that the record does not fill is left out.
    """
    p = np.asarray(p, dtype=float)
    if p.ndim != 1:
        raise ValueError("p must be a 1-D array of samples")
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be positive, got {fs_hz!r}")
    width = int(round(window_s * fs_hz))
    hop = width if hop_s is None else int(round(hop_s * fs_hz))
    if width < 1 or hop < 1:
        raise ValueError(f"window_s = {window_s} s and hop_s = {hop_s} s must each span at "
                         f"least one sample at {fs_hz} Hz")
    if p.size < width:
        return np.empty(0), np.empty(0)
    energy = np.concatenate([[0.0], np.cumsum(p * p)])
    starts = np.arange(0, p.size - width + 1, hop)
    mean_square = (energy[starts + width] - energy[starts]) / width
    return (starts + 0.5 * width) / fs_hz, np.sqrt(np.maximum(mean_square, 0.0))


def spectrum(p, fs_hz):
    """Fourier spectrum P(f) = ∫ p(t) e^{iωt} dt of a record, Pa/Hz.

    The exp(−iωt) convention of the whole package, approximated by the
    sampled sum; for real p only f ≥ 0 is returned, and Parseval reads
    Σ p² Δt = Δf (|P₀|² + 2 Σ |P_k|² …) with the Nyquist term counted once.

    Returns
    -------
    f_hz : ndarray
        Frequencies, Hz.
    p_pa_per_hz : ndarray, complex
        Spectrum, Pa/Hz.
    """
    p = np.asarray(p, dtype=float)
    return np.fft.rfftfreq(p.size, 1.0 / fs_hz), np.conj(np.fft.rfft(p)) / fs_hz


def spectrogram_db(p, fs_hz, segment_s=0.0128, floor_db=None):
    """Spectrum level over time, dB re 1 µPa²/Hz (scipy's spectrogram).

    One-sided power spectral density of Hann-windowed segments of about
    ``segment_s`` (a power of two samples; 256 at 20 kHz), overlapping by
    half: what an acoustician reads first. White noise of spectrum level L
    gives L in every cell, on average.

    Parameters
    ----------
    p : array_like
        Pressure samples, Pa (1-D).
    fs_hz : float
        Sampling rate, Hz.
    segment_s : float
        Segment length, s.
    floor_db : float or None
        Levels below this are set to it (a silent synthetic record has
        −∞ dB); None: 120 dB below the loudest cell.

    Returns
    -------
    f_hz : ndarray
        Frequencies, Hz.
    t_s : ndarray
        Segment centres, s.
    level_db : ndarray, shape (len(f_hz), len(t_s))
        Spectrum level, dB re 1 µPa²/Hz.
    """
    p = np.asarray(p, dtype=float)
    if p.ndim != 1:
        raise ValueError("p must be a 1-D array of samples")
    n = 1 << max(3, int(round(np.log2(segment_s * fs_hz))))
    n = min(n, 1 << int(np.log2(max(p.size, 8))))
    f, t, psd = signal.spectrogram(p, fs=fs_hz, window="hann", nperseg=n, noverlap=n // 2,
                                   scaling="density", mode="psd")
    with np.errstate(divide="ignore"):
        level = 10.0 * np.log10(psd / REFERENCE_PA ** 2)
    top = level.max() if level.size and np.isfinite(level).any() else 0.0
    return f, t, np.maximum(level, top - 120.0 if floor_db is None else floor_db)
