"""icefrac_acoustics: the hydrophone record of sea-ice crack jumps.

Standalone (numpy, scipy, pyfftw, matplotlib; no YADE). The method is Li and
Bažant (1998), "Acoustic emissions in fracturing sea ice plate simulated by
particle system", with its formulas derived again:

- :mod:`.medium`: the ice–water–seafloor stack;
- :mod:`.green`: the field of a monopole in the ice (eqs. 2–7);
- :mod:`.source`: Haskell's roughened ramp and the moving crack (eqs. 8–11);
- :mod:`.synthesis`: crack jumps → pressure history (eqs. 9, 12);
- :mod:`.analysis`: RMS history (Fig. 13) and spectrum.
"""
from .analysis import rms_history, spectrum
from .events import COLUMNS, read_breaks, validate_breaks
from .green import MODELS, TransferFunction, field_table, point_source_field
from .medium import HalfSpace, Layer, Medium
from .source import CrackSource, haskell_ramp, haskell_rate_spectrum, jump_spectrum
from .synthesis import Record, synthesize
from ._version import __version__

__all__ = ["COLUMNS", "CrackSource", "HalfSpace", "Layer", "MODELS", "Medium", "Record",
           "TransferFunction", "field_table", "haskell_ramp", "haskell_rate_spectrum",
           "jump_spectrum", "point_source_field", "read_breaks", "rms_history", "spectrum",
           "synthesize", "validate_breaks"]
