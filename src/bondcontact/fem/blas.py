"""OpenBLAS's thread count: the models' BLAS calls gain nothing from threads, and their hand-offs cost.

Python wheels bring their own OpenBLAS (numpy's and scipy's ``scipy_openblas``, cvxopt's for CHOLMOD), each
with its own threads.  :func:`single_threaded_blas` runs them all on one thread inside a block (the 3D
model's solves); :func:`numpy_one_thread` numpy's alone around one call, its libraries found once (the
stiffness's product, :class:`bondcontact.fem.linalg.Parts`).  On Linux, through ``/proc/self/maps`` (what
``threadpoolctl`` does for OpenBLAS); elsewhere both leave the threads as they are.
"""

from __future__ import annotations

from contextlib import contextmanager

__all__ = ["single_threaded_blas", "numpy_one_thread"]


def _openblas_threads(libraries: tuple[str, ...]) -> list:
    """``(set, get)`` of the thread count of each OpenBLAS among ``libraries`` (paths of loaded libraries)."""
    import ctypes

    out = []
    for path in libraries:
        lib = ctypes.CDLL(path)
        for prefix in ("scipy_openblas_", "openblas_"):
            for suffix in ("64_", ""):
                get = getattr(lib, f"{prefix}get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}set_num_threads{suffix}", None)
                if get is not None and put is not None:
                    out.append((put, get))
                    break
            else:
                continue
            break
    return out


def _loaded_openblas() -> tuple[str, ...]:
    """Paths of the OpenBLAS libraries this process has loaded (Linux's /proc; none elsewhere)."""
    try:
        with open("/proc/self/maps") as maps:
            return tuple(sorted({line.split()[-1] for line in maps
                                 if "openblas" in line.rsplit("/", 1)[-1].lower()}))
    except OSError:
        return ()


@contextmanager
def _one_thread(functions):
    """Each OpenBLAS of ``functions`` (its ``(set, get)``) on one thread inside the block, then as it was."""
    handles = [(put, get()) for put, get in functions]
    for put, n in handles:
        if n != 1:
            put(1)
    try:
        yield
    finally:
        for put, n in handles:
            if n != 1:
                put(n)


def single_threaded_blas():
    """Run OpenBLAS (numpy's and scipy's copies, cvxopt's) on one thread inside the block, then restore.

    The solve's BLAS calls are vector inner products and small dense blocks,
    which gain nothing from threads; on a busy machine OpenBLAS's thread
    hand-offs made them 10-100 times slower (a 28k-dof solve: 9.5 s instead of
    3.8 s).  This does what ``threadpoolctl.threadpool_limits(1)`` does for
    OpenBLAS on Linux; elsewhere it does nothing.
    """
    return _one_thread(_openblas_threads(_loaded_openblas()))


_NUMPY_BLAS: list | None = None


def numpy_one_thread(f):
    """``f()`` with numpy's OpenBLAS on one thread (its libraries found once, as numpy loads them on import).

    :meth:`bondcontact.fem.sparsity.Parts.combine` is one matrix-vector product, bound by memory: threads do not
    speed it up, and with two processes on two cores their hand-offs slowed 40 single cases in two processes
    from 3.7 to 4.5 s (alternated, 5 runs each, OpenBLAS's default threads).
    """
    global _NUMPY_BLAS
    if _NUMPY_BLAS is None:
        _NUMPY_BLAS = _openblas_threads(tuple(p for p in _loaded_openblas() if "scipy_openblas" in p))
    with _one_thread(_NUMPY_BLAS):
        return f()
