"""Figures like the paper's Figs. 8–10 and 13, spectrograms, and the catalogue of located
jumps: map, magnitude–frequency, b against time (SI axis labels)."""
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
    if np.any(spec[1:]):
        ax.loglog(f[1:], np.abs(spec[1:]), lw=0.6, label=label)
    else:  # a silent record (no jump) has no spectrum to draw on log axes
        ax.text(0.5, 0.5, "silent record: no spectrum", transform=ax.transAxes,
                ha="center", va="center")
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
    if not one and ax.get_legend_handles_labels()[0]:  # none drawn when all are silent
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


def plot_catalogue_map(located, hydrophones_xyz_m, floe=None, breaks=None, ax=None):
    """The located crack jumps over the floe, coloured by time, with their
    95 % error ellipses, and the true jumps when given.

    Parameters
    ----------
    located : mapping
        ``t0_s, x_m, y_m, sx_m, sy_m, cov_xy_m2`` arrays (see :func:`.locate.locate`).
    hydrophones_xyz_m : (N, 3) array_like
    floe : (size_m, notch_m) or None
        The floe's side and notch length: its outline and notch are drawn.
    breaks : mapping or None
        The true crack jumps (``breaks.csv``).
    """
    from matplotlib.patches import Ellipse

    ax = ax or plt.figure(figsize=(7.5, 6.5)).add_subplot()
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
    t = np.asarray(located["t0_s"])
    if breaks is not None:
        ax.plot(breaks["x_m"], breaks["y_m"], "x", color="0.5", ms=4, mew=0.7,
                label=f"true jumps ({breaks['t_s'].size})")
    times = np.concatenate([t] + ([breaks["t_s"]] if breaks is not None else []))
    norm = plt.Normalize(times.min(), times.max()) if times.size else None
    cmap = plt.get_cmap("viridis")
    chi2 = 5.991  # χ²₂(0.95)
    for x, y, sx, sy, sxy, ti in zip(located["x_m"], located["y_m"], located["sx_m"],
                                     located["sy_m"], located["cov_xy_m2"], t):
        values, vectors = np.linalg.eigh([[sx ** 2, sxy], [sxy, sy ** 2]])
        angle = np.degrees(np.arctan2(vectors[1, 1], vectors[0, 1]))
        width, height = 2 * np.sqrt(chi2 * np.maximum(values[::-1], 0.0))
        ax.add_patch(Ellipse((x, y), width, height, angle=angle, fill=False, lw=0.6,
                             color=cmap(norm(ti))))
    points = ax.scatter(located["x_m"], located["y_m"], c=t, cmap=cmap, norm=norm, s=14,
                        label=f"located ({t.size}), 95 % ellipses")
    if t.size:
        ax.figure.colorbar(points, ax=ax, label="origin time t₀ (s)", shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Crack jumps located from the record", fontsize=10)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.05), ncol=3)
    ax.grid(alpha=0.3)
    return ax


def plot_magnitude_frequency(magnitudes, stats, true_magnitudes=None, true_stats=None,
                             bin_width=0.1, ax=None):
    """Frequency–magnitude distributions (cumulative and per bin) with the
    Gutenberg–Richter fit above Mc; the break log's beside the record's."""
    ax = ax or plt.figure(figsize=(7, 4.5)).add_subplot()
    for m, s, label, colour in ((magnitudes, stats, "record", "C0"),
                                (true_magnitudes, true_stats, "break log", "C1")):
        if m is None or s is None:
            continue
        m = np.round(np.asarray(m)[np.isfinite(m)] / bin_width) * bin_width
        if m.size == 0:
            continue
        values, counts = np.unique(m, return_counts=True)
        cumulative = np.cumsum(counts[::-1])[::-1]
        ax.semilogy(values, cumulative, "o", color=colour, ms=4,
                    label=f"{label}: N(≥ M), {m.size} events")
        ax.semilogy(values, counts, "s", color=colour, ms=3, mfc="none",
                    label=f"{label}: per bin of {bin_width:g}")
        if s.get("b") is not None:
            above = np.count_nonzero(m >= s["mc"] - 1e-9)
            grid = np.linspace(s["mc"], values.max(), 20)
            ax.semilogy(grid, above * 10 ** (-s["b"] * (grid - s["mc"])), "-", color=colour,
                        lw=1, label=f"{label}: b = {s['b']:.2f} "
                        f"[{s['b_lo']:.2f}, {s['b_hi']:.2f}], Mc = {s['mc']:.1f}")
            ax.axvline(s["mc"], color=colour, ls=":", lw=0.8)
    ax.set_xlabel("moment magnitude Mw")
    ax.set_ylabel("number of events")
    ax.set_title("Magnitude–frequency distribution", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return ax


def plot_b_against_time(rows, true_rows=None, history=None, windows=None, ax=None):
    """b in sliding windows of events against time (``rows`` of
    :func:`.gutenberg.sliding_b`), with the jack's load on a second axis."""
    ax = ax or plt.figure(figsize=(8, 4)).add_subplot()
    for data, label, colour in ((rows, "record", "C0"), (true_rows, "break log", "C1")):
        if not data:
            continue
        t, b, lo, hi = (np.array([np.nan if v is None else v for v in column], dtype=float)
                        for column in zip(*data))
        ax.plot(t, b, "o-", color=colour, ms=3, lw=1, label=f"b, {label}")
        ax.fill_between(t, lo, hi, color=colour, alpha=0.2, lw=0)
    if not any(row[1] is not None for data in (rows, true_rows) if data for row in data):
        ax.text(0.5, 0.5, "no window has a b-value: too few events above Mc, or their\n"
                "magnitudes fill fewer than three bins (locate.json says which)",
                transform=ax.transAxes, ha="center", va="center", fontsize=9)
        ax.set_ylim(0.0, 2.0)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("b-value")
    ax.grid(alpha=0.3)
    axes = [ax]
    if history is not None:
        load = ax.twinx()
        load.plot(history["t_s"], np.asarray(history["jack_force_n"]) / 1e6, color="0.3",
                  lw=0.8, label="jack load")
        load.set_ylabel("jack load (MN)")
        for _, start, _ in (windows or [])[1:]:
            ax.axvline(start, color="0.5", ls="--", lw=0.8)
        axes.append(load)
    ax.set_title("b-value along the loading (windows of consecutive events; dashed: "
                 "peak load, 50 % post-peak)", fontsize=9)
    # one legend for both axes (the load is on its own), none when nothing is drawn
    handles, labels = (sum(parts, []) for parts in
                       zip(*(a.get_legend_handles_labels() for a in axes)))
    if handles:
        ax.legend(handles, labels, fontsize=7, loc="upper left")
    return ax


def catalogue_figures(out_dir, located, magnitudes, stats, hydrophones_xyz_m, floe=None,
                      breaks=None, true_magnitudes=None, true_stats=None, b_rows=None,
                      true_b_rows=None, history=None, windows=None):
    """Write catalogue.png, magnitude_frequency.png and b_value.png into
    ``out_dir``; return the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    ax = plot_catalogue_map(located, hydrophones_xyz_m, floe=floe, breaks=breaks)
    ax.figure.savefig(out_dir / "catalogue.png", dpi=110, bbox_inches="tight")
    plt.close(ax.figure)
    paths.append(out_dir / "catalogue.png")
    ax = plot_magnitude_frequency(magnitudes, stats, true_magnitudes, true_stats)
    paths.append(_save(ax.figure, out_dir / "magnitude_frequency.png"))
    ax = plot_b_against_time(b_rows, true_b_rows, history, windows)
    paths.append(_save(ax.figure, out_dir / "b_value.png"))
    return paths
