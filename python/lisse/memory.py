"""lisse's one memory limit: every request whose size comes from user input (refinement,
tessellation, implicit grids, file headers) is estimated in C++ and refused above it with
lisse.MemoryLimitError (a MemoryError and a ValueError) naming the estimate and the limit.

The limit is the last set_memory_limit(bytes); else the environment variable LISSE_MEMORY_LIMIT
(bytes, "512M", "4G", or a share of physical memory such as "50%"); else 80 % of the machine's
physical memory."""
from __future__ import annotations

import numbers

from . import _lisse

MemoryLimitError = _lisse.MemoryLimitError


def set_memory_limit(nbytes: int | None) -> None:
    """Sets the limit in bytes for this process (all threads); None restores the default
    (LISSE_MEMORY_LIMIT, else 80 % of physical memory).

    >>> lisse.set_memory_limit(2 << 30)   # refuse requests estimated above 2 GiB
    """
    from ._validate import shown as _shown
    if nbytes is None:
        _lisse.core.set_memory_limit(0)
        return
    if isinstance(nbytes, bool) or not isinstance(nbytes, numbers.Integral) or nbytes <= 0:
        raise ValueError(f"nbytes: expected a positive integer number of bytes or None, got {_shown(nbytes)}")
    _lisse.core.set_memory_limit(min(int(nbytes), 2**63 - 1))


def get_memory_limit() -> int:
    """The limit in force, in bytes."""
    return _lisse.core.get_memory_limit()


def check_memory(nbytes: int, what: str, hint: str = "", limit: int | None = None) -> None:
    """Raises MemoryLimitError "<what> needs about <estimate>, more than the memory limit of
    <limit><hint>" when nbytes exceeds `limit` (default: the limit in force)."""
    nbytes = min(int(nbytes), 2**63 - 1)
    _lisse.core.check_memory(nbytes, what=what, hint=hint,
                             limit=0 if limit is None else min(int(limit), 2**63 - 1))
