"""What this machine can give a computation: its available memory."""
import os
import pathlib


def available_memory_bytes():
    """What the system says it can give without swapping (MemAvailable), else free memory."""
    try:
        for line in pathlib.Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return 1024 * int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
