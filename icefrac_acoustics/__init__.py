"""icefrac_acoustics: the hydrophone record of sea-ice crack jumps, and back.

Standalone (numpy, scipy, pyfftw, numba, matplotlib; no YADE). The method is
Li and Bažant (1998), "Acoustic emissions in fracturing sea ice plate
simulated by particle system", with its formulas derived again:

- :mod:`.medium`: the ice–water–seafloor stack;
- :mod:`.green`: the field of a monopole in the ice (eqs. 2–7), integrated
  by :mod:`.wavenumber` for many depths and ranges at once;
- :mod:`.source`: Haskell's roughened ramp and the moving crack (eqs. 8–11);
- :mod:`.synthesis`: crack jumps → pressure history at one hydrophone or an
  array (eqs. 9, 12), its inner loops compiled in :mod:`.windows`;
  :mod:`.hydrophones`: their positions;
- :mod:`.noise`: the sea's ambient noise added to a record;
- :mod:`.analysis`: RMS history (Fig. 13), spectrum, spectrogram;
- :mod:`.traveltime`: first arrivals from the ice at a hydrophone;
- :mod:`.detect`, :mod:`.locate`, :mod:`.compare`: crack jumps picked,
  located from a multichannel record, and set against the true ones;
- :mod:`.events`, :mod:`.floerun`: a floe run's files read (``breaks.csv``;
  ``run.json``, ``history.csv``, when a run is complete; docs/formats.md).
"""
from .analysis import rms_history, spectrogram_db, spectrum
from .events import COLUMNS, read_breaks, validate_breaks
from .green import MODELS, TransferFunction, field_table, point_source_field
from .locate import Locator, locate
from .medium import ElasticLayer, HalfSpace, Layer, Medium
from .noise import AmbientNoise, add_noise
from .detect import Picker
from .source import (CrackSource, haskell_ramp, haskell_rate_spectrum, jump_spectrum,
                     source_for_run)
from .synthesis import Record, synthesize
from .traveltime import first_arrival
from ._version import __version__

__all__ = ["AmbientNoise", "COLUMNS", "CrackSource", "ElasticLayer", "HalfSpace", "Layer",
           "Locator",
           "MODELS", "Medium", "Picker", "Record", "TransferFunction", "add_noise",
           "field_table", "first_arrival", "haskell_ramp", "haskell_rate_spectrum",
           "jump_spectrum", "locate", "point_source_field", "read_breaks", "rms_history",
           "source_for_run", "spectrogram_db", "spectrum", "synthesize", "validate_breaks"]
