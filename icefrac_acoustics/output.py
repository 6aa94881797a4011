"""What the commands write: a record (pressure.npz, pressure.wav, rms.csv,
synth.json, figures), read back; located jumps (located.csv, unlocated.csv,
locate.json, figures/located.png)."""
import csv
import json
import pathlib
import zipfile

import numpy as np

from ._version import __version__
from .analysis import rms_history
from .compare import match_breaks, summary
from .locate import LOCATED_COLUMNS, UNLOCATED_COLUMNS
from .plots import located_figure, record_figures
from .synthesis import Record
from .wav import write_wav


def write_record(record, out_dir, rms_window_s=0.012):
    """Write ``record`` into ``out_dir``; return the paths written.

    - ``pressure.npz``: ``t_s``, ``p_pa``, ``fs_hz``, ``wav_pa_per_full_scale``
      and ``meta_json`` (the record's metadata as JSON text); a record of
      several channels (``p_pa`` of shape (channels, samples)) also has
      ``hydrophones_xyz_m``, (channels, 3);
    - ``pressure.wav``: 16-bit PCM, one channel per hydrophone, scale to Pa
      in its INFO comment;
    - ``rms.csv``: ``t_s,rms_pa`` over windows of ``rms_window_s``; with
      several channels ``t_s,rms_pa_0,rms_pa_1,…`` (channel i is row i of
      ``hydrophones_xyz_m``);
    - ``synth.json``: the metadata;
    - ``figures/pressure.png``, ``rms.png``, ``spectrum.png``,
      ``spectrogram.png``, every channel in each.
    """
    out_dir = pathlib.Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"output folder {out_dir} exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    one_channel = record.p_pa.ndim == 1
    wav_path = out_dir / "pressure.wav"
    scale = write_wav(wav_path, record.p_pa, record.fs_hz)
    meta = dict(record.meta, wav_pa_per_full_scale=scale, rms_window_s=rms_window_s)
    npz_path = out_dir / "pressure.npz"
    arrays = dict(t_s=record.t_s, p_pa=record.p_pa, fs_hz=np.float64(record.fs_hz),
                  wav_pa_per_full_scale=np.float64(scale),
                  meta_json=np.array(json.dumps(meta)))
    if not one_channel:
        arrays["hydrophones_xyz_m"] = np.asarray(record.hydrophones_xyz_m, dtype=float)
    np.savez_compressed(npz_path, **arrays)
    histories = [rms_history(p, record.fs_hz, rms_window_s) for p in record.channels]
    t = histories[0][0]
    names = ["rms_pa"] if one_channel else [f"rms_pa_{i}" for i in range(len(histories))]
    rms_path = out_dir / "rms.csv"
    np.savetxt(rms_path, np.column_stack([t] + [rms for _, rms in histories]), delimiter=",",
               header=",".join(["t_s"] + names), comments="", fmt="%.9g")
    meta_path = out_dir / "synth.json"
    meta_path.write_text(json.dumps(meta, indent=2) + "\n")
    figures = record_figures(record, out_dir / "figures", rms_window_s)
    return [npz_path, wav_path, rms_path, meta_path, *figures]


def read_record(path):
    """Read a record written by :func:`write_record` (its folder or its
    ``pressure.npz``) back into a :class:`.synthesis.Record`.

    ``hydrophones_xyz_m`` is None when the file has none (a one-channel
    record). Raises ValueError naming the file and what is missing.
    """
    path = pathlib.Path(path)
    npz = path / "pressure.npz" if path.is_dir() else path
    if not npz.is_file():
        raise ValueError(f"{npz}: no such record (expected a pressure.npz)")
    try:
        with np.load(npz) as data:
            missing = [key for key in ("t_s", "p_pa", "fs_hz") if key not in data]
            if missing:
                raise ValueError(f"{npz}: not a pressure record, no {', '.join(missing)}")
            meta = json.loads(str(data["meta_json"])) if "meta_json" in data else {}
            hydrophones = (np.array(data["hydrophones_xyz_m"], dtype=float)
                           if "hydrophones_xyz_m" in data else None)
            return Record(t_s=np.array(data["t_s"]), p_pa=np.array(data["p_pa"], dtype=float),
                          fs_hz=float(data["fs_hz"]), meta=meta, hydrophones_xyz_m=hydrophones)
    except (OSError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"{npz}: cannot read it ({error})") from None


def write_located(location, out_dir, hydrophones_xyz_m, floe=None, breaks=None, inputs=None):
    """Write what :func:`.locate.locate` found into ``out_dir``; return the paths.

    - ``located.csv``: one row per located jump, ``t0_s, x_m, y_m, sx_m, sy_m,
      channels, residual_s, snr_db`` (origin time, s; position in floe
      coordinates and its standard errors, m; channels used; RMS travel-time
      residual, s; median signal-to-noise ratio of its picks, dB);
    - ``unlocated.csv``: ``t_first_s, channels, reason``, the detections not
      located and why;
    - ``locate.json``: inputs, settings, counts, timings and, with
      ``breaks`` (the true jumps), the comparison (:mod:`.compare`);
    - ``figures/located.png``: the jumps on the floe (``floe`` = (side, notch)
      in m draws its outline), with the true ones when given.
    """
    out_dir = pathlib.Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"output folder {out_dir} exists and is not a folder")
    (out_dir / "figures").mkdir(parents=True, exist_ok=True)
    located = location.located
    located_path = out_dir / "located.csv"
    with located_path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(LOCATED_COLUMNS)
        for row in zip(*(located[name] for name in LOCATED_COLUMNS)):
            writer.writerow([f"{v:.9g}" if isinstance(v, float) else int(v) for v in row])
    unlocated_path = out_dir / "unlocated.csv"
    with unlocated_path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(UNLOCATED_COLUMNS)
        for t, channels, reason in zip(*(location.unlocated[n] for n in UNLOCATED_COLUMNS)):
            writer.writerow([f"{t:.9g}", channels, reason])
    meta = dict(inputs or {}, **location.meta, versions={"icefrac_acoustics": __version__,
                                                         "numpy": np.__version__})
    matches = None
    if breaks is not None:
        matches = match_breaks(located, breaks)
        meta["comparison_with_breaks"] = summary(located, breaks, matches,
                                                 location.unlocated["t_first_s"])
    meta_path = out_dir / "locate.json"
    meta_path.write_text(json.dumps(meta, indent=2) + "\n")
    figure = located_figure(out_dir / "figures" / "located.png", located, hydrophones_xyz_m,
                            floe=floe, breaks=breaks, matches=matches,
                            unlocated_count=len(location.unlocated["reason"]))
    return [located_path, unlocated_path, meta_path, figure]
