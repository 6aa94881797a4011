"""A notched floe that is exactly symmetric about y = L/2, run in YADE.

    yade -n -x yade_mirror.py OUT_DIR [floe options...]

The particles of the lower half are placed by random sequential addition
(no closer than ``lmin`` to each other or to any mirror image) and mirrored;
coordinates are multiples of 2⁻⁴⁰, so ``L − y`` is exact.  With uniform link
strengths (``--strength-cov 0``) the model is then mirror symmetric, and so
must be everything the code adds: masses, jack, gauges, servo, damping.  The
run is the ordinary one (icefloe.cli), only the packing is replaced.
"""
import sys

import numpy as np

from icefloe import packing
from icefloe.cli import main


def mirrored_positions(size, height, n, lmin, rng):
    half = size / 2.0
    pts = np.empty((0, 2))
    while len(pts) < n // 2:
        x, y = rng.random(2) * (size, half)
        x, y = np.round(np.array([x, y]) * 2.0**40) / 2.0**40
        if 2.0 * (half - y) < lmin:
            continue
        if len(pts):
            near = np.min((pts[:, 0] - x)**2 + (pts[:, 1] - y)**2)
            image = np.min((pts[:, 0] - x)**2 + (size - pts[:, 1] - y)**2)
            if min(near, image) < lmin * lmin:
                continue
        pts = np.vstack([pts, (x, y)])
    return np.vstack([pts, np.column_stack([pts[:, 0], size - pts[:, 1]])])


packing.GENERATORS["rsa"] = mirrored_positions
main(sys.argv[2:] + ["--out", sys.argv[1]])
