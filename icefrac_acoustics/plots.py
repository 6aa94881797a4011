"""Figures like the paper's Figs. 8–10 and 13, spectrograms, located jumps (SI axis labels)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from .analysis import rms_history, spectrogram_db, spectrum  # noqa: E402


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


def plot_spectrum(p_pa, fs_hz, ax=None, title="Fourier spectrum", label=None):
    """Amplitude spectrum |P(f)| on log axes (paper's Fig. 8a)."""
    f, spec = spectrum(p_pa, fs_hz)
    ax = ax or plt.figure(figsize=(8, 3.2)).add_subplot()
    ax.loglog(f[1:], np.abs(spec[1:]), lw=0.6, label=label)
    ax.set_xlabel("frequency f (Hz)")
    ax.set_ylabel("|P(f)| (Pa/Hz)")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    return ax


def plot_spectrogram(p_pa, fs_hz, ax=None, title="Spectrogram", vmin_db=None, vmax_db=None):
    """Spectrum level against time and frequency, dB re 1 µPa²/Hz."""
    f, t, level = spectrogram_db(p_pa, fs_hz)
    ax = ax or plt.figure(figsize=(8, 3.2)).add_subplot()
    mesh = ax.pcolormesh(t, f, level, shading="auto", cmap="magma", vmin=vmin_db,
                         vmax=vmax_db, rasterized=True)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("frequency f (Hz)")
    ax.set_title(title)
    return ax, mesh


def _channel_label(xyz):
    x, y, z = xyz
    return f"({x:g}, {y:g}, {z:g}) m"


def record_figures(record, out_dir, rms_window_s=0.012):
    """Write pressure.png, rms.png, spectrum.png and spectrogram.png for a
    record, every channel in each; return the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    channels = record.channels
    one = record.p_pa.ndim == 1
    labels = ([None] if one else
              [f"channel {i} at {_channel_label(xyz)}"
               for i, xyz in enumerate(record.hydrophones_xyz_m)])
    paths = []
    if one:
        ax = plot_pressure(record.t_s, record.p_pa)
        paths.append(_save(ax.figure, out_dir / "pressure.png"))
    else:
        fig, axes = _stacked(len(channels))
        for ax, p, label in zip(axes, channels, labels):
            plot_pressure(record.t_s, p, ax=ax, title=label)
        _bottom_label_only(axes)
        paths.append(_save(fig, out_dir / "pressure.png"))

    ax = None
    for p, label in zip(channels, labels):
        t, rms = rms_history(p, record.fs_hz, rms_window_s)
        ax = plot_rms(t, rms, rms_window_s, ax=ax, label=label)
    ax.set_title("RMS pressure history at the hydrophone" if one
                 else "RMS pressure history at each hydrophone")
    if not one:
        ax.legend(fontsize=7)
    paths.append(_save(ax.figure, out_dir / "rms.png"))

    ax = None
    for p, label in zip(channels, labels):
        ax = plot_spectrum(p, record.fs_hz, ax=ax, label=label)
    if not one:
        ax.legend(fontsize=7)
    paths.append(_save(ax.figure, out_dir / "spectrum.png"))

    fig, axes = _stacked(len(channels))
    # One colour scale for all channels, so that their levels compare.
    top = max(float(spectrogram_db(p, record.fs_hz)[2].max()) for p in channels)
    for ax, p, label in zip(axes, channels, labels):
        _, mesh = plot_spectrogram(p, record.fs_hz, ax=ax, vmin_db=top - 80.0, vmax_db=top,
                                   title="Spectrogram at the hydrophone" if one
                                   else f"Spectrogram, {label}")
    _bottom_label_only(axes)
    fig.colorbar(mesh, ax=axes, label="spectrum level (dB re 1 µPa²/Hz)")
    paths.append(_save(fig, out_dir / "spectrogram.png", tight=False))
    return paths


def _stacked(count):
    fig, axes = plt.subplots(count, 1, figsize=(8, 1.2 + 2.0 * count), sharex=True,
                             squeeze=False, layout="constrained")
    return fig, list(axes[:, 0])


def _bottom_label_only(axes):
    for ax in axes[:-1]:
        ax.set_xlabel("")


def _save(fig, path, tight=True):
    if tight and fig.get_layout_engine() is None:
        fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_located(located, hydrophones_xyz_m, floe=None, breaks=None, matches=None,
                 unlocated_count=0, ax=None):
    """Located crack jumps on the floe, with their 2σ error bars.

    Parameters
    ----------
    located : mapping
        ``t0_s, x_m, y_m, sx_m, sy_m`` arrays (see :func:`.locate.locate`).
    hydrophones_xyz_m : (N, 3) array_like
    floe : (size_m, notch_m) or None
        The floe's side and notch length: its outline and notch are drawn.
    breaks : mapping or None
        The true crack jumps; drawn, and joined to the located ones they
        were matched with (``matches``, see :func:`.compare.match_breaks`).
    unlocated_count : int
        Detections not located, for the title.
    """
    ax = ax or plt.figure(figsize=(7, 6.5)).add_subplot()
    if floe is not None:
        size, notch = floe
        ax.plot([0, size, size, 0, 0], [0, 0, size, size, 0], color="0.3", lw=1.2,
                label=f"floe, {size:g} m")
        ax.plot([0, notch], [size / 2, size / 2], color="0.3", lw=2.5, label="notch")
    xyz = np.asarray(hydrophones_xyz_m)
    ax.plot(xyz[:, 0], xyz[:, 1], "v", color="C2", ms=9, label="hydrophones")
    for i, (x, y, z) in enumerate(xyz):
        ax.annotate(f"{i} ({z:g} m deep)", (x, y), textcoords="offset points", xytext=(6, 6),
                    fontsize=7, color="C2")
    if breaks is not None:
        ax.plot(breaks["x_m"], breaks["y_m"], "x", color="0.55", ms=5, mew=0.8,
                label=f"true jumps ({breaks['t_s'].size})")
        if matches is not None:
            for i, j in zip(matches["located_index"], matches["break_index"]):
                ax.plot([breaks["x_m"][j], located["x_m"][i]],
                        [breaks["y_m"][j], located["y_m"][i]], color="C3", lw=0.8)
    ax.errorbar(located["x_m"], located["y_m"], xerr=2 * np.asarray(located["sx_m"]),
                yerr=2 * np.asarray(located["sy_m"]), fmt="o", ms=3.5, color="C0", lw=0.8,
                label=f"located ({np.asarray(located['t0_s']).size}), ±2σ")
    if breaks is not None and matches is not None:
        ax.plot([], [], color="C3", lw=0.8, label="true → located")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Crack jumps located from the record ({unlocated_count} detections "
                 "not located)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    return ax


def located_figure(path, *args, **kwargs):
    """Write :func:`plot_located` to ``path``; return it."""
    ax = plot_located(*args, **kwargs)
    ax.figure.savefig(path, dpi=110, bbox_inches="tight")  # the legend sits outside
    plt.close(ax.figure)
    return path
