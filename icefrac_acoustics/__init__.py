"""icefrac_acoustics: the hydrophone record of sea-ice crack jumps, and back.

Standalone (numpy, scipy, pyfftw, numba, matplotlib; no YADE). The method is
Li and Bažant (1998), "Acoustic emissions in fracturing sea ice plate
simulated by particle system", with its formulas derived again:

- :mod:`.medium`: the ice–water–seafloor stack;
- :mod:`.green`: the field of a monopole in the ice (eqs. 2–7), integrated
  by :mod:`.wavenumber` for many depths and ranges at once;
- :mod:`.source`: Haskell's roughened ramp and the moving crack (eqs. 8–11);
- :mod:`.synthesis`: crack jumps → pressure history at one hydrophone or an
  array (eqs. 9, 12), its inner loops compiled in :mod:`.windows`, their
  inverse FFTs by :mod:`.fftw`;
  :mod:`.hydrophones`: their positions;
- :mod:`.noise`: the sea's ambient noise added to a record;
- :mod:`.analysis`: RMS history (Fig. 13), spectrum, spectrogram;
- :mod:`.traveltime`: first arrivals from the ice at a hydrophone;
- :mod:`.detect`, :mod:`.locate`, :mod:`.compare`: crack jumps picked,
  located from a multichannel record, and set against the true ones;
- :mod:`.events`, :mod:`.floerun`: a floe run's files read (``breaks.csv``;
  ``run.json``, ``history.csv``, when a run is complete; docs/formats.md).

A name is imported from its module when it is first used (PEP 562), as
scipy's subpackages are: a floe run that writes only its break log and
history then pays for numpy alone, not for the field's compiled kernels,
pyfftw and matplotlib (a second of every study run's start).
"""
import importlib

from ._version import __version__

_MODULE_OF = {
    "analysis": ("rms_history", "spectrogram_db", "spectrum"),
    "events": ("COLUMNS", "read_breaks", "validate_breaks"),
    "green": ("MODELS", "TransferFunction", "field_table", "point_source_field"),
    "locate": ("Locator", "locate"),
    "medium": ("ElasticLayer", "HalfSpace", "Layer", "Medium"),
    "noise": ("AmbientNoise", "add_noise"),
    "detect": ("Picker",),
    "source": ("CrackSource", "haskell_ramp", "haskell_rate_spectrum", "jump_spectrum",
               "source_for_run"),
    "synthesis": ("Record", "synthesize"),
    "traveltime": ("first_arrival",),
}
_WHERE = {name: module for module, names in _MODULE_OF.items() for name in names}

__all__ = sorted(_WHERE)


def __getattr__(name):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
