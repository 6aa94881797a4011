"""Figures like the paper's Figs. 8–10 and 13 (matplotlib, SI axis labels)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from .analysis import rms_history, spectrum  # noqa: E402


def plot_pressure(t_s, p_pa, ax=None, title="Pressure at the hydrophone"):
    """Pressure history (paper's Figs. 8b, 9a, 11, 12a)."""
    ax = ax or plt.figure(figsize=(8, 3.2)).add_subplot()
    ax.plot(t_s, p_pa, lw=0.6, color="C0")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("pressure p (Pa)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return ax


def plot_rms(t_s, rms_pa, window_s, ax=None, label=None):
    """RMS history over windows of T̄ (paper's Figs. 10 and 13)."""
    ax = ax or plt.figure(figsize=(8, 3.2)).add_subplot()
    ax.plot(t_s, rms_pa, lw=0.8, label=label)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(f"RMS pressure over {1e3 * window_s:g} ms (Pa)")
    ax.grid(alpha=0.3)
    return ax


def plot_spectrum(p_pa, fs_hz, ax=None, title="Fourier spectrum"):
    """Amplitude spectrum |P(f)| on log axes (paper's Fig. 8a)."""
    f, spec = spectrum(p_pa, fs_hz)
    ax = ax or plt.figure(figsize=(8, 3.2)).add_subplot()
    ax.loglog(f[1:], np.abs(spec[1:]), lw=0.6)
    ax.set_xlabel("frequency f (Hz)")
    ax.set_ylabel("|P(f)| (Pa/Hz)")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    return ax


def record_figures(record, out_dir, rms_window_s=0.012):
    """Write pressure.png, rms.png and spectrum.png for a record; return paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    ax = plot_pressure(record.t_s, record.p_pa)
    paths.append(_save(ax, out_dir / "pressure.png"))
    t, rms = rms_history(record.p_pa, record.fs_hz, rms_window_s)
    ax = plot_rms(t, rms, rms_window_s)
    ax.set_title("RMS pressure history at the hydrophone")
    paths.append(_save(ax, out_dir / "rms.png"))
    paths.append(_save(plot_spectrum(record.p_pa, record.fs_hz), out_dir / "spectrum.png"))
    return paths


def _save(ax, path):
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
