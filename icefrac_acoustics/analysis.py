"""What a record says: its RMS history (paper's Fig. 13) and its spectrum."""
import numpy as np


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
