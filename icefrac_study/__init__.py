"""icefrac_study: studies of many floe runs, and what they show.

Reads run folders, never YADE; YADE runs only as a subprocess on Dask workers.

- :mod:`.table`: ``yade-batch`` tables, read as YADE reads them;
- :mod:`.runner` (client) and :mod:`.task` (worker): one Dask task per row;
- :mod:`.runfolder`: when a run is complete; its folder's way back to the client;
- :mod:`.ledger`, :mod:`.progress`: ``study.csv`` and the terminal's progress line;
- :mod:`.report`: the size-effect report from finished runs;
- :mod:`.sizeeffect`: Bažant's size-effect law and its fit;
- :mod:`.identify` (the inverse: records → ft, lmin, G_f^m, L̄), with
  :mod:`.observation` (observed tests), :mod:`.simulate` (their runs on the
  runner), :mod:`.recording` (records with reused transfer functions),
  :mod:`.features`, :mod:`.misfit`, :mod:`.misfitplot` and :mod:`.synthetic`
  (observations at known values).
"""
