"""icefrac_study: studies of many floe runs, and what they show.

Reads run folders, never YADE; YADE runs only as a subprocess.

- :mod:`.report`: the size-effect report from finished runs;
- :mod:`.sizeeffect`: Bažant's size-effect law and its fit.
"""
