"""The run's hydrophone record, made with icefrac_acoustics' API (docs/acoustics.md).

The sound crosses the default ice-water-seafloor stack with the floe's own
ice, elastic or fluid as the run's ``ice`` says (:func:`icefloe.stack.medium`), from a crack source
that runs at the speed the floe's crack ran
(:func:`icefrac_acoustics.source.source_for_run`).  The record covers the
whole test, from t = 0 to the run's ``duration``, and every jump's window to
its end, so the last jumps' tails are kept: a hydrophone records the whole
test, and a record copied out of a run folder is an observation as it stands.
"""
import numpy as np

from icefrac_acoustics.output import write_record
from icefrac_acoustics.source import source_for_run
from icefrac_acoustics.synthesis import Record, synthesize

from .stack import medium


def whole_test(record, duration_s):
    """``record`` lengthened with silence to ``duration_s`` when its last
    window ends sooner (beyond its windows a record is silent)."""
    wanted = int(round(duration_s * record.fs_hz))
    have = record.t_s.size
    if have >= wanted:
        return record
    p = np.pad(record.p_pa, [(0, 0)] * (record.p_pa.ndim - 1) + [(0, wanted - have)])
    meta = dict(record.meta, duration_s=wanted / record.fs_hz, covers_test_s=duration_s)
    return Record(t_s=np.arange(wanted) / record.fs_hz, p_pa=p, fs_hz=record.fs_hz, meta=meta,
                  hydrophones_xyz_m=record.hydrophones_xyz_m)


def make_record(spec, breaks, info, progress=print):
    """The record of the run of ``spec`` whose ``breaks`` (the table) and
    ``run.json`` (``info``, for the crack's speed) are given, written into its
    folder; returns ``run.json``'s ``acoustics``."""
    source, speed_from = source_for_run(info)
    record = synthesize(breaks, medium(spec), spec.hydrophone, source=source)
    record.meta["source"]["crack_speed_from"] = speed_from
    record = whole_test(record, spec.duration)
    paths = write_record(record, spec.out)
    timings = record.meta["timings_s"]
    progress(f"icefloe: {record.meta['events']} crack jumps -> {record.t_s.size} samples at "
             f"{record.fs_hz:g} Hz ({record.t_s.size / record.fs_hz:.3f} s), crack speed "
             f"{source.crack_speed_m_s:.0f} m/s ({speed_from}), {record.meta['ice']} ice; "
             "transfer function "
             f"{timings['transfer_function']:.2f} s, synthesis {timings['synthesis']:.2f} s; "
             f"wrote {', '.join(p.name for p in paths[:4])}")
    return {"status": "done", "record_s": record.t_s.size / record.fs_hz,
            "ice": record.meta["ice"]}
