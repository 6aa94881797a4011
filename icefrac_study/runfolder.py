"""Run folders: how one travels from a worker.

Whether a run folder is complete is :func:`icefrac_acoustics.floerun.completion`'s
to say (docs/formats.md). A run folder travels from a worker to the client as a gzip-compressed tar
archive with ``run.json`` last; the client unpacks it beside its target and
swaps it in by renames, so the target is at every moment either absent, the
old folder, or the new complete one.
"""
import io
import os
import pathlib
import shutil
import tarfile
import uuid

from icefrac_acoustics.floerun import RUN_FILE, completion


def is_staging(path, root):
    """Whether ``path`` lies in a hidden folder below ``root`` (``.name``): where
    archives are unpacked before they are swapped in, never a result."""
    parts = pathlib.Path(path).resolve().relative_to(pathlib.Path(root).resolve()).parts
    return any(part.startswith(".") for part in parts)


def pack(folder):
    """The folder's files as tar.gz bytes, paths relative to it, ``run.json`` last."""
    folder = pathlib.Path(folder)
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.name != RUN_FILE)
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz", compresslevel=6) as archive:
        for path in files + [folder / RUN_FILE]:
            archive.add(path, arcname=path.relative_to(folder).as_posix(), recursive=False)
    return buffer.getvalue()


def unpack(data, target):
    """Write the archive ``data`` as folder ``target``, replacing what is there
    only once the new folder is complete; raise ``ValueError`` if it is not."""
    target = pathlib.Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tag = uuid.uuid4().hex[:8]
    staging = target.parent / f".{target.name}.incoming-{tag}"
    try:
        with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as archive:
            members = archive.getmembers()
            for member in members:
                _check_member(member)
            archive.extractall(staging, members=members)
        info, reason = completion(staging)
        if info is None:
            raise ValueError(f"archive for {target} is not a complete run: {reason}")
        if target.exists():
            old = target.parent / f".{target.name}.old-{tag}"
            os.replace(target, old)
            os.replace(staging, target)
            shutil.rmtree(old)
        else:
            os.replace(staging, target)
    finally:
        if staging.exists():
            shutil.rmtree(staging)


def _check_member(member):
    name = pathlib.PurePosixPath(member.name)
    if not (member.isfile() or member.isdir()) or name.is_absolute() or ".." in name.parts:
        raise ValueError(f"archive member {member.name!r} is not a plain file of the run")
