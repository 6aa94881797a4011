"""A whole floe run: the model, the YADE scene, the time loop, the record and the sound.

:func:`run` strings together :mod:`icefloe.model` (numpy), :mod:`icefloe.scene`
(YADE), :mod:`icefloe.loop` (the jack's servo, the steps, the break log),
:mod:`icefloe.record` (``run.json``, ``history.csv``), :mod:`icefloe.plots` and
:mod:`icefloe.sound` (the hydrophone record).  Everything a run needs is
checked before anything is written (:meth:`icefloe.spec.FloeSpec.check`, and
:func:`icefloe.model.prepare` for what only the packing reveals); a stage
that fails after that leaves ``run.json`` saying ``"failed"``, the stage and
the reason.
"""
import os
import time

from icefrac_acoustics.events import read_breaks
from icefrac_acoustics.floerun import read_history

from . import breaklog, loop, scene
from .model import prepare
from .record import RunRecord


def run(spec, model=None, model_s=None, progress=print):
    """A whole run for ``spec``; returns ``run.json``'s dict.

    ``model`` is :func:`~icefloe.model.prepare`'s result when the caller
    already has it (made in ``model_s`` seconds).
    """
    spec.check()
    if model is None:
        t0 = time.perf_counter()
        model = prepare(spec)
        model_s = time.perf_counter() - t0
    from yade import O
    record = RunRecord(spec, model, model_s)
    record.start()
    s = record.info["model"]
    progress(f"icefloe: {s['particles']} particles, {s['links']} links "
             f"(coordination {s['mean_coordination']:.2f}), lattice E = "
             f"{model.young / 1e6:.0f} MPa, nu = {model.poisson:.3f}, "
             f"dt = {model.dt * 1e3:.4f} ms (stable {s['dt_stable_s'] * 1e3:.4f} ms; "
             f"paper 0.3 ms)")
    with record.stage("scene"):
        scene.build_scene(O, model.packing.pos, model.packing.links, model.mass, model.links,
                          spec, model.dt, model.jack_pairs, model.jack_area)
    with record.stage("simulate"):
        log, history = breaklog.BreakLog(record.breaks_path), record.history()
        try:
            counts = loop.simulate(O, model, log, history, progress)
        finally:
            log.close()
            history.close()
    with record.stage("results"):
        breaks = read_breaks(record.breaks_path)
        rows = read_history(record.history_path)
        results = record.results(counts, breaks, rows)
    if spec.figures:
        # imported only here: matplotlib's pyplot costs a fifth of a second of
        # start-up that a run without figures (every study run) need not pay
        from . import plots
        with record.stage("figures"):
            plots.all_figures(model, breaks, rows, results, os.path.join(spec.out, "figures"))
    if spec.acoustics:
        # imported only here: the field's compiled kernels and FFTs cost a second
        # of start-up that a run without acoustics (every study run) need not pay
        from . import sound
        with record.stage("acoustics"):
            acoustics = sound.make_record(spec, breaks, record.info, progress)
    else:
        acoustics = {"status": "skipped", "reason": "acoustics disabled (--no-acoustics)"}
    record.finish(acoustics)
    progress(f"icefloe: {results['breaks']} breaks; peak load {results['peak_load_n'] / 1e6:.3f} MN "
             f"at {results['peak_time_s']:.3f} s; {counts['steps']} steps at "
             f"{results['steps_per_s']:.0f} steps/s; engines "
             f"{results['engines_percent_of_yade']:.1f} % of YADE's step; outputs in {spec.out}")
    return record.info
