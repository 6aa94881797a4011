"""An exactly symmetric floe cracks symmetrically: the code adds no asymmetry.

The packing is mirrored about the notch line (tests/yade/yade_mirror.py) and
the link strengths are uniform, so masses, jack springs, gauges and servo all
see a mirror-symmetric model.  Every link break must then come with the break
of its mirror image (or be its own image, on the line), in the same step up to
round-off, until round-off itself tips the balance.  Without local damping:
YADE's rule scales a force by 1 ± λ with the sign of force × velocity, and a
particle whose velocity reverses within round-off of zero gets the other sign
from its image, a kick of 2λ times its force; at the default λ = 0.6 the
images' first pair of breaks off the line then parts by 49 steps (0.2: 9,
0: none, every pair in one step).
On the 30 m floe the same experiment keeps the crack on the line (within
1 m up to x = 27 m), whereas the random packings of the ordinary runs send
it off by a few metres either way: the deviation is the random lattice's.
"""
import os

import numpy as np

from conftest import HERE, run_yade
from icefrac_acoustics.events import read_breaks

# The paper's brittle links at this spacing (softening by strain): many mirrored
# pairs break before the peak, where round-off has not yet tipped the balance.
ARGS = ["--size", "12", "--lmin", "0.5", "--lmax", "1.0", "--duration", "0.8",
        "--cod-rate", "5e-3", "--strength-cov", "0", "--softening", "strain", "--damping", "0",
        "--no-acoustics", "--progress-every", "5"]


def test_mirrored_floe_breaks_in_mirrored_pairs(tmp_path):
    out = tmp_path / "out"
    run_yade(os.path.join(HERE, "yade_mirror.py"), out, *ARGS, cwd=tmp_path)
    b = read_breaks(out / "breaks.csv")
    h = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    L = 12.0
    t_peak = h["t_s"][np.argmax(h["jack_force_n"])]
    before = np.flatnonzero(b["t_s"] <= t_peak)
    # some breaks before the peak, and among them links off the line, whose
    # images are other links
    assert len(before) >= 3
    assert np.any(np.abs(b["y_m"][before] - L / 2) > 1e-3)
    for k in before:
        image = ((np.abs(b["x_m"] - b["x_m"][k]) < 1e-3)
                 & (np.abs(b["y_m"] - (L - b["y_m"][k])) < 1e-3)
                 & (np.abs(b["iter"] - b["iter"][k]) <= 10))
        assert image.any(), (b["t_s"][k], b["x_m"][k], b["y_m"][k])
    # the crack starts at the tip and stays on the line
    assert np.all(np.abs(b["y_m"] - L / 2) < L / 8)
