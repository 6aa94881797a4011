"""FFTW's inverse real transform, planned here and run from compiled code.

:func:`.windows.pair_records` takes each (jump, hydrophone) pair's spectrum
through an inverse FFT while it is still in cache, so it calls FFTW itself,
by its C interface, rather than through pyfftw's Python objects: a
:class:`WindowTransform` plans the transform on its own aligned buffers, and
the compiled loop runs the plan (:data:`fftw_execute`). The library is the
double-precision FFTW that pyfftw has loaded into this process, so that the
plan and its execution come from one copy of FFTW.

FFTW's planner is not thread-safe: plans are made under one lock here, and
nothing else in icefrac plans with pyfftw while a record is made.
"""
import ctypes
import threading
import weakref

import llvmlite.binding as llvm
import numba
import pyfftw

from .libraries import loaded_libraries

# FFTW_ESTIMATE (a plan without trial runs, the same every time) and
# FFTW_DESTROY_INPUT (each spectrum is written anew for each pair).
_FFTW_ESTIMATE = 1 << 6
_FFTW_DESTROY_INPUT = 1


def _loaded_fftw():
    """The path of the double-precision FFTW that pyfftw runs on (a wheel's
    own copy is named libfftw3-<hash>.so)."""
    double = loaded_libraries(r"/libfftw3(-[0-9a-f]+)?\.so")
    if len(double) != 1:
        found = ", ".join(double) or "none"
        raise ImportError("icefrac_acoustics.fftw needs the one double-precision FFTW "
                          f"(libfftw3) that pyfftw {pyfftw.__version__} has loaded; "
                          f"found: {found}")
    return double[0]


_FFTW = ctypes.CDLL(_loaded_fftw())
_FFTW.fftw_plan_dft_c2r_1d.restype = ctypes.c_void_p
_FFTW.fftw_plan_dft_c2r_1d.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                                       ctypes.c_uint]
_FFTW.fftw_destroy_plan.argtypes = [ctypes.c_void_p]
_PLANNER = threading.Lock()
# The compiled code calls fftw_execute by name; the name is bound to that very
# library's function, not to whichever FFTW a global search would find first.
llvm.add_symbol("fftw_execute", ctypes.cast(_FFTW.fftw_execute, ctypes.c_void_p).value)
fftw_execute = numba.types.ExternalFunction("fftw_execute", numba.types.void(numba.types.intp))


def _destroy(plan):
    with _PLANNER:
        _FFTW.fftw_destroy_plan(plan)


class WindowTransform:
    """FFTW's inverse real transform of ``n_window`` samples on its own
    64-byte-aligned buffers: ``spectrum`` (n_window/2 + 1 complex) in,
    ``window`` (n_window real) out, unnormalised (n times numpy's irfft).
    :func:`.windows.pair_records` runs ``plan`` on them for each pair; the plan
    is destroyed with the object."""

    def __init__(self, n_window):
        self.spectrum = pyfftw.empty_aligned(n_window // 2 + 1, dtype="complex128", n=64)
        self.window = pyfftw.empty_aligned(n_window, dtype="float64", n=64)
        with _PLANNER:
            self.plan = _FFTW.fftw_plan_dft_c2r_1d(n_window, self.spectrum.ctypes.data,
                                                   self.window.ctypes.data,
                                                   _FFTW_ESTIMATE | _FFTW_DESTROY_INPUT)
        if not self.plan:
            raise RuntimeError(f"FFTW made no plan for an inverse transform of {n_window} samples")
        weakref.finalize(self, _destroy, self.plan)
