"""One crack jump, L = 1.2 m: the paper's Fig. 8 (spectrum and pressure signal).

The jump sits at the notch tip of the paper's 30 m floe (x = 10 m, y = 15 m),
runs along the crack line toward the hydrophone (31.75 m, 15 m, 5 m deep) and
opens by D0 = εb·L, the opening at which a link of the paper's law breaks
(εb = 1.2 ft/E, ft = 0.4 MPa, E = 5,000 MPa). The figure sets the three-layer
field beside Farmer and Xie's two-layer one: the seafloor brings the "dominant
frequencies" and the wave clusters of multiple reflections the paper describes.

    /usr/bin/python3 examples/single_crack.py [--out DIR]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from icefrac_acoustics import Medium, spectrum, synthesize  # noqa: E402
from icefrac_acoustics.output import write_record  # noqa: E402

LENGTH_M = 1.2
OPENING_M = 1.2 * 0.4e6 / 5000e6 * LENGTH_M
HYDROPHONE = (31.75, 15.0, 5.0)


def single_jump():
    one = lambda v: np.array([float(v)])  # noqa: E731
    return {"t_s": one(0.0), "iter": one(0), "id1": one(0), "id2": one(1),
            "x_m": one(10.0), "y_m": one(15.0), "length_m": one(LENGTH_M),
            "nx": one(0.0), "ny": one(1.0), "opening_m": one(OPENING_M), "energy_j": one(0.0)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/single_crack"))
    args = parser.parse_args(argv)
    medium = Medium.default()
    records = {model: synthesize(single_jump(), medium, HYDROPHONE, duration_s=0.3,
                                 model=model, progress=False)
               for model in ("exact", "two-layer")}
    paths = write_record(records["exact"], args.out)

    fig, (ax_f, ax_t) = plt.subplots(2, 1, figsize=(8, 7))
    for model, style in (("two-layer", dict(color="0.6", lw=0.8)), ("exact", dict(lw=0.8))):
        rec = records[model]
        f, spec = spectrum(rec.p_pa, rec.fs_hz)
        label = {"exact": "ice–water–seafloor (exact)",
                 "two-layer": "ice over water half-space (Farmer–Xie)"}[model]
        ax_f.loglog(f[1:], np.abs(spec[1:]), label=label, **style)
        ax_t.plot(1e3 * rec.t_s, rec.p_pa, label=label, **style)
    ax_f.set(xlabel="frequency f (Hz)", ylabel="|P(f)| (Pa/Hz)", xlim=(10, 10000),
             title=f"(a) Fourier spectrum, one jump L = {LENGTH_M} m, D0 = {OPENING_M:.3g} m")
    ax_t.set(xlabel="time t (ms)", ylabel="pressure p (Pa)", xlim=(0, 120),
             title="(b) pressure at the hydrophone, 21.75 m off and 5 m deep")
    for ax in (ax_f, ax_t):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    figure = args.out / "figures" / "fig8_single_jump.png"
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    peak = np.abs(records["exact"].p_pa).max()
    print(f"single jump L = {LENGTH_M} m, D0 = {OPENING_M:.3g} m: peak pressure {peak:.3g} Pa "
          f"at {HYDROPHONE} m")
    for path in [*paths, figure]:
        print(f"  wrote {path}")


if __name__ == "__main__":
    main()
