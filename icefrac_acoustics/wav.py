"""A record as a WAV file a person can listen to, with its scale to pascals."""
import struct
import wave

import numpy as np

FULL_SCALE = 32767


def write_wav(path, p_pa, fs_hz, headroom=0.9):
    """Write 16-bit PCM at ``fs_hz``; return the pascals of full scale.

    ``p_pa`` is (samples,) for a mono file or (channels, samples), one WAV
    channel per hydrophone. All channels share one scale, so that their
    levels compare: the loudest peak sits at ``headroom`` of full scale. The
    factor is also written into the file's LIST/INFO comment (ICMT) as
    ``pa_per_full_scale=…``, so the file alone gives back pascals.
    """
    p = np.atleast_2d(np.asarray(p_pa, dtype=float))
    peak = float(np.abs(p).max()) if p.size else 0.0
    pa_per_full_scale = peak / headroom if peak > 0 else 1.0
    samples = np.round(p / pa_per_full_scale * FULL_SCALE).astype("<i2")
    with wave.open(str(path), "wb") as out:
        out.setnchannels(p.shape[0])
        out.setsampwidth(2)
        out.setframerate(int(round(fs_hz)))
        out.writeframes(samples.T.tobytes())  # frames interleave the channels
    comment = f"icefrac pressure record; pa_per_full_scale={pa_per_full_scale!r}".encode()
    comment += b"\0" * (1 + (len(comment) + 1) % 2)
    info = b"INFO" + b"ICMT" + struct.pack("<I", len(comment)) + comment
    with open(path, "r+b") as stream:
        stream.seek(0, 2)
        stream.write(b"LIST" + struct.pack("<I", len(info)) + info)
        size = stream.tell()
        stream.seek(4)
        stream.write(struct.pack("<I", size - 8))
    return pa_per_full_scale


def read_wav_pa(path):
    """Read a file written by :func:`write_wav` back in pascals: (p_pa, fs_hz),
    p_pa (samples,) for one channel, (channels, samples) for more."""
    with wave.open(str(path), "rb") as stream:
        fs = stream.getframerate()
        channels = stream.getnchannels()
        samples = np.frombuffer(stream.readframes(stream.getnframes()), dtype="<i2")
    data = open(path, "rb").read()
    marker = b"pa_per_full_scale="
    at = data.rfind(marker)
    if at < 0:
        raise ValueError(f"{path}: no pa_per_full_scale comment; not an icefrac record")
    end = data.index(b"\0", at)
    scale = float(data[at + len(marker):end])
    p = samples.astype(float) / FULL_SCALE * scale
    return (p if channels == 1 else p.reshape(-1, channels).T), float(fs)
