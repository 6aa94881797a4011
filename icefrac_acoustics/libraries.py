"""The shared libraries this process has loaded, as its memory map names them.

FFTW (:mod:`.fftw`) and OpenBLAS (the floe's ``run.json``) are called or
asked by their C interfaces, in the very copy numpy, scipy and pyfftw run.
"""
import re


def loaded_libraries(pattern):
    """Sorted paths of the libraries mapped into this process whose path
    matches the regular expression ``pattern``, from ``/proc/self/maps``
    (its sixth field, which may hold spaces; a deleted file's entry left
    out); none where that file cannot be read."""
    try:
        with open("/proc/self/maps") as maps:
            rows = [line.split(maxsplit=5) for line in maps]
    except OSError:
        return []
    paths = {row[5].strip() for row in rows if len(row) == 6}
    return sorted(path for path in paths
                  if not path.endswith("(deleted)") and re.search(pattern, path))
