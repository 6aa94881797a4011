"""Figures of a run (matplotlib, Agg backend, SI units on the axes).

- ``particle_system.png``  particles, links, notch, jack and gauge (the paper's Fig. 3)
- ``broken_links.png``     links broken by the time the load has fallen to half
                           its peak after the peak (Fig. 4), and by the end
                           of the record
- ``load_cod.png``         jack force and COD (with its ramp) and CMOD against
                           time (Figs. 5-6)
"""
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt                        # noqa: E402
from matplotlib.collections import LineCollection      # noqa: E402
import numpy as np                                     # noqa: E402



def _floe_axes(ax, size, notch):
    ax.plot([0, size, size, 0, 0], [0, 0, size, size, 0], "k-", lw=0.8)
    ax.plot([0, notch], [size / 2, size / 2], "r-", lw=2, label="notch")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def particle_system(model, path):
    pk = model.packing
    fig, ax = plt.subplots(figsize=(7, 7))
    segs = pk.pos[pk.links]
    ax.add_collection(LineCollection(segs, colors="0.6", linewidths=0.4))
    ax.plot(pk.pos[:, 0], pk.pos[:, 1], "k.", ms=2)
    f = model.faces
    jack_ids = np.concatenate([f.upper_jack, f.lower_jack])
    gauge_ids = np.concatenate([f.upper_gauge, f.lower_gauge])
    ax.plot(*pk.pos[jack_ids].T, "bs", ms=5, mfc="none", label="flat jack")
    ax.plot(*pk.pos[gauge_ids].T, "g^", ms=4, label="COD gauge (a0/5)")
    _floe_axes(ax, pk.size, pk.notch)
    ax.set_title(f"{len(pk.pos)} particles, {len(pk.links)} links")
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)


def broken_links(model, breaks, cuts, path):
    """Links broken up to each time of ``cuts`` ((t s, title) pairs), one panel
    each, coloured by break time on one scale."""
    pk = model.packing
    fig, axes = plt.subplots(1, len(cuts), figsize=(6.5 * len(cuts), 6.5), squeeze=False)
    t_all = breaks["t_s"]
    norm = matplotlib.colors.Normalize(0.0, max(float(t_all.max()), 1e-9) if t_all.size else 1.0)
    for ax, (t_cut, title) in zip(axes[0], cuts):
        ax.add_collection(LineCollection(pk.pos[pk.links], colors="0.88", linewidths=0.4))
        sel = t_all <= t_cut
        if np.any(sel):
            ids = np.column_stack([breaks["id1"][sel], breaks["id2"][sel]]).astype(int)
            ax.add_collection(LineCollection(pk.pos[ids], array=t_all[sel], cmap="viridis",
                                             norm=norm, linewidths=2))
        _floe_axes(ax, pk.size, pk.notch)
        ax.set_title(f"{title}: {int(sel.sum())} broken links")
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=list(axes[0]),
                 shrink=0.7, label="break time (s)")
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)


def load_cod(history, results, path):
    t = history["t_s"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.plot(t, history["jack_force_n"], "k-", lw=0.8)
    a1.axvline(results["peak_time_s"], color="r", ls=":", lw=0.8, label="peak")
    if results["half_post_peak_time_s"] is not None:
        a1.axvline(results["half_post_peak_time_s"], color="b", ls=":", lw=0.8,
                   label="50 % post-peak")
    a1.set_ylabel("jack force P (N)")
    a1.legend(fontsize=8)
    a2.plot(t, history["cod_m"], "k-", lw=0.8, label="COD at a0/5")
    a2.plot(t, history["cod_target_m"], "r--", lw=0.8, label="COD ramp")
    a2.plot(t, history["cmod_m"], "b-", lw=0.8, label="CMOD (mouth)")
    a2.set_xlabel("t (s)")
    a2.set_ylabel("opening (m)")
    a2.legend(fontsize=8)
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)


def all_figures(model, breaks, history, results, folder):
    """The run's figures in ``folder``; ``breaks`` and ``history`` as their
    readers give them (:mod:`icefrac_acoustics.events`, ``.floerun``)."""
    os.makedirs(folder, exist_ok=True)
    particle_system(model, os.path.join(folder, "particle_system.png"))
    t_end = float(history["t_s"][-1])
    t50 = results["half_post_peak_time_s"]
    cuts = [(t_end, f"end of the record (t = {t_end:.2f} s)")]
    if t50 is not None:
        cuts.insert(0, (t50, f"50 % post-peak load (t = {t50:.3f} s)"))
    broken_links(model, breaks, cuts, os.path.join(folder, "broken_links.png"))
    load_cod(history, results, os.path.join(folder, "load_cod.png"))
