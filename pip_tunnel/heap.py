"""The process's C heap: memory that numpy freed, given back to the system."""
from __future__ import annotations

__all__ = ["release_heap"]


def release_heap() -> None:
    """Give the free memory of the C heap back to the system (glibc ``malloc_trim``; elsewhere nothing): the
    many per-column buffers of a lattice, freed, stay in the heap otherwise (measured 0.3 GB for H25)."""
    global _TRIM
    if _TRIM is None:
        try:
            import ctypes

            _TRIM = ctypes.CDLL("libc.so.6").malloc_trim
        except (OSError, AttributeError):
            _TRIM = False
    if _TRIM:
        _TRIM(0)


_TRIM = None
