"""What the commands write: a record (pressure.npz, pressure.wav, rms.csv,
synth.json, figures), read back; the catalogue of located jumps
(catalogue.csv, unlocated.csv, crack_front.csv, locate.json, figures)."""
import csv
import json
import pathlib
import zipfile

import numpy as np

from ._version import __version__
from .analysis import rms_history
from .catalogue import CATALOGUE_COLUMNS
from .crackfront import FRONT_COLUMNS
from .floerun import json_default
from .locate import UNLOCATED_COLUMNS
from .plots import catalogue_figures, record_figures
from .synthesis import Record
from .wav import write_wav

#: Relative mismatch between ``fs_hz`` and the spacing of ``t_s`` that is refused.
RATE_TOLERANCE = 1e-6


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
    record). Raises ValueError naming the file and what is missing or wrong:
    ``fs_hz`` not a positive number, ``p_pa`` not (samples,) or (channels,
    samples) of finite values, ``t_s`` not one time per sample, uniformly
    spaced at 1/``fs_hz`` (to :data:`RATE_TOLERANCE`), ``meta_json`` not a
    JSON object.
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
            meta = _meta(npz, str(data["meta_json"])) if "meta_json" in data else {}
            hydrophones = (np.array(data["hydrophones_xyz_m"], dtype=float)
                           if "hydrophones_xyz_m" in data else None)
            t_s, p_pa, fs_hz = (np.array(data[key]) for key in ("t_s", "p_pa", "fs_hz"))
    except (OSError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"{npz}: cannot read it ({error})") from None
    _check_samples(npz, t_s, p_pa, fs_hz)
    return Record(t_s=t_s.astype(float), p_pa=p_pa.astype(float), fs_hz=float(fs_hz), meta=meta,
                  hydrophones_xyz_m=hydrophones)


def _meta(npz, text):
    """A record's ``meta_json``: a JSON object, else an error naming ``npz``."""
    try:
        meta = json.loads(text)
    except ValueError as error:
        raise ValueError(f"{npz}: meta_json is not JSON ({error})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{npz}: meta_json must be a JSON object, got {type(meta).__name__}")
    return meta


def _check_samples(npz, t_s, p_pa, fs_hz):
    """Refuse, naming ``npz``, a record whose arrays are not one (see :func:`read_record`):
    each later step (the picker's filters, the sample of an arrival) trusts them."""
    try:
        fs, p, t = float(fs_hz), p_pa.astype(float), t_s.astype(float)
    except (TypeError, ValueError):
        raise ValueError(f"{npz}: t_s, p_pa and fs_hz must be numbers") from None
    if fs_hz.ndim != 0 or not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"{npz}: fs_hz must be a positive number, got {fs_hz.tolist()!r}")
    if p.ndim not in (1, 2):
        raise ValueError(f"{npz}: p_pa must be (samples,) or (channels, samples), got shape "
                         f"{p.shape}")
    channels = np.atleast_2d(p)
    if channels.shape[1] == 0:
        raise ValueError(f"{npz}: p_pa has no samples")
    bad = np.flatnonzero(~np.isfinite(channels).all(axis=1))
    if bad.size:
        raise ValueError(f"{npz}: p_pa has values that are not finite (channel {bad[0]})")
    if t.ndim != 1 or t.size != channels.shape[1]:
        raise ValueError(f"{npz}: t_s has {t.size} times for {channels.shape[1]} samples")
    if t.size > 1:
        steps = np.diff(t)
        step = float(np.median(steps))
        if not step > 0 or np.max(np.abs(steps - step)) > 1e-3 * step:
            raise ValueError(f"{npz}: t_s is not uniformly sampled (steps from "
                             f"{steps.min():.6g} s to {steps.max():.6g} s)")
        if abs(step * fs - 1.0) > RATE_TOLERANCE:
            raise ValueError(f"{npz}: fs_hz = {fs:g} Hz does not match t_s, which is "
                             f"sampled at {1.0 / step:.6g} Hz")


def write_catalogue(found, out_dir, floe=None, breaks=None, inputs=None):
    """Write a :class:`.catalogue.Catalogue` into ``out_dir``; return the paths.

    - ``catalogue.csv``: one row per located jump, :data:`.catalogue.CATALOGUE_COLUMNS`:
      ``t0_s`` (origin time, s), ``x_m, y_m`` (where its first sound came
      from, floe coordinates, m), ``sx_m, sy_m, cov_xy_m2`` (their standard
      errors, m, and covariance, m²), ``channels`` (picks used),
      ``residual_s`` (RMS travel-time residual, s), ``snr_db`` (median of its
      picks' SNR, dB), ``source_level_db`` (dB re 1 µPa at 1 m), ``magnitude``
      (Mw), ``opening_length_m2`` (L·D₀, m²), ``size_scatter_log10`` (its
      scatter between hydrophones), ``moment_nm`` (M₀, N·m); see :mod:`.sizes`;
    - ``unlocated.csv``: ``t_first_s, channels, reason``, the detections not
      located and why;
    - ``crack_front.csv``: ``t_s, tip_x_m, tip_y_m`` (:mod:`.crackfront`);
    - ``locate.json``: inputs, settings, counts, timings, ``statistics``
      (``record`` and, with the break log, ``breaks``: ``events, mc, b,
      b_lo, b_hi`` and their ``windows`` along the loading), ``crack_front``
      (``speed_m_s`` …) and, with the break log, ``comparison_with_breaks``;
    - ``figures/catalogue.png`` (the jumps on the floe, ``floe`` = (side,
      notch) in m draws its outline), ``magnitude_frequency.png``,
      ``b_value.png``.
    """
    out_dir = pathlib.Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"output folder {out_dir} exists and is not a folder")
    (out_dir / "figures").mkdir(parents=True, exist_ok=True)
    events, location = found.events, found.location
    paths = [_write_table(out_dir / "catalogue.csv", CATALOGUE_COLUMNS,
                          [events[name] for name in CATALOGUE_COLUMNS]),
             _write_table(out_dir / "unlocated.csv", UNLOCATED_COLUMNS,
                          [location.unlocated[name] for name in UNLOCATED_COLUMNS]),
             _write_table(out_dir / "crack_front.csv", FRONT_COLUMNS,
                          [found.front[name] for name in FRONT_COLUMNS])]
    meta = dict(inputs or {}, **{k: v for k, v in location.meta.items()},
                **found.summary,
                versions={"icefrac_acoustics": __version__, "numpy": np.__version__})
    meta_path = out_dir / "locate.json"
    meta_path.write_text(json.dumps(meta, indent=2, default=json_default) + "\n")
    plot = found.plot
    figures = catalogue_figures(out_dir / "figures", events, plot["magnitudes"], plot["stats"],
                                location.meta["hydrophones_xyz_m"], floe=floe, breaks=breaks,
                                true_magnitudes=plot.get("true_magnitudes"),
                                true_stats=plot.get("true_stats"), b_rows=plot["b_rows"],
                                true_b_rows=plot.get("true_b_rows"), history=plot["history"],
                                windows=plot["windows"])
    return paths + [meta_path] + figures


def _write_table(path, columns, values):
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        for row in zip(*values):
            writer.writerow([v if isinstance(v, str) else
                             int(v) if isinstance(v, (int, np.integer)) else f"{v:.9g}"
                             for v in row])
    return path

