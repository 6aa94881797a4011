"""Write a record to disk: pressure.npz, pressure.wav, rms.csv, figures."""
import json
import pathlib

import numpy as np

from .analysis import rms_history
from .plots import record_figures
from .wav import write_wav


def write_record(record, out_dir, rms_window_s=0.012):
    """Write ``record`` into ``out_dir``; return the paths written.

    - ``pressure.npz``: ``t_s``, ``p_pa``, ``fs_hz``, ``wav_pa_per_full_scale``
      and ``meta_json`` (the record's metadata as JSON text);
    - ``pressure.wav``: 16-bit PCM, scale to Pa in its INFO comment;
    - ``rms.csv``: ``t_s,rms_pa`` over windows of ``rms_window_s``;
    - ``synth.json``: the metadata;
    - ``figures/pressure.png``, ``figures/rms.png``, ``figures/spectrum.png``.
    """
    out_dir = pathlib.Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"output folder {out_dir} exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    wav_path = out_dir / "pressure.wav"
    scale = write_wav(wav_path, record.p_pa, record.fs_hz)
    meta = dict(record.meta, wav_pa_per_full_scale=scale, rms_window_s=rms_window_s)
    npz_path = out_dir / "pressure.npz"
    np.savez_compressed(npz_path, t_s=record.t_s, p_pa=record.p_pa,
                        fs_hz=np.float64(record.fs_hz),
                        wav_pa_per_full_scale=np.float64(scale),
                        meta_json=np.array(json.dumps(meta)))
    t, rms = rms_history(record.p_pa, record.fs_hz, rms_window_s)
    rms_path = out_dir / "rms.csv"
    np.savetxt(rms_path, np.column_stack([t, rms]), delimiter=",", header="t_s,rms_pa",
               comments="", fmt="%.9g")
    meta_path = out_dir / "synth.json"
    meta_path.write_text(json.dumps(meta, indent=2) + "\n")
    figures = record_figures(record, out_dir / "figures", rms_window_s)
    return [npz_path, wav_path, rms_path, meta_path, *figures]
