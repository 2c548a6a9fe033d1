"""Per-thread scratch buffers for the hot loops of the learning core.

Large fresh numpy temporaries (a few hundred kB and up) are fresh pages from the operating
system, and their page faults cost more than the arithmetic done in them: ask()+tell()
spent most of its time there. The loops write into these reused buffers instead.
"""

from __future__ import annotations

import threading

import numpy as np

_LOCAL = threading.local()


def workspace(name: str, *shape: int, dtype: type = np.float64) -> np.ndarray:
    """A C-contiguous float array of ``shape`` owned by this thread under ``name``, reused by
    the next call with that name (its contents are undefined; one user at a time).

    The view last handed out under each name is kept with its shape, so asking again for
    the same shape (most calls: a round asks for 40 or so) returns that very view without
    slicing and reshaping afresh."""
    key = (name, dtype)
    try:
        last = _LOCAL.last.get(key)
    except AttributeError:
        _LOCAL.last, _LOCAL.buffers = {}, {}
        last = None
    if last is not None and last[0] == shape:
        return last[1]
    size = 1
    for n in shape:
        size *= n
    buffers: dict[tuple[str, type], np.ndarray] = _LOCAL.buffers
    buf = buffers.get(key)
    if buf is None or len(buf) < size:
        buf = buffers[key] = np.empty(max(size, 1), dtype=dtype)
    view = buf[:size].reshape(shape)
    _LOCAL.last[key] = (shape, view)
    return view


def workspace32(name: str, *shape: int) -> np.ndarray:
    """:func:`workspace` in single precision."""
    return workspace(name, *shape, dtype=np.float32)
