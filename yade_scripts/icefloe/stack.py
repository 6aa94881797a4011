"""The ice-water-seafloor stack a run's sound crosses, and the check that its
hydrophone is in that stack's water.

Apart from :mod:`icefloe.sound`, which makes the record, so that checking a
spec imports the stack's description (numpy) and not the field's kernels.
"""
import numpy as np

from icefrac_acoustics.hydrophones import check_in_water
from icefrac_acoustics.medium import medium_for_run


def medium(spec):
    """The stack the run's sound crosses: the default one with the floe's ice
    (the one the hydrophone is checked in and the record made in)."""
    return medium_for_run({"ice_thickness_m": spec.thickness, "ice_density_kg_m3": spec.density},
                          spec.ice)


def check_hydrophone(spec):
    """Raise ``ValueError("hydrophone: ...")`` unless the run's hydrophone is in
    the water of the stack its record will be made in."""
    try:
        check_in_water(np.array([spec.hydrophone], dtype=float), medium(spec), one_channel=True)
    except ValueError as error:
        raise ValueError(f"hydrophone: {error}") from None
