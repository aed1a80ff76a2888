"""numba started once, before a process pool forks.

The search's hot loops are compiled by numba (:mod:`..exact.link_kernel`,
:mod:`..exact.closedform_kernel`, :mod:`..core.fk_kernel`, :mod:`..objects.floor_lookup`,
:mod:`..objects.tube_kernel`, :mod:`..objects.hull_area`, :mod:`..objects.mincircle_kernel`,
:mod:`.witness_kernel`, :mod:`.screen_kernel`) and cached on disk.  A process pays for them
on first use: numba's own start, 0.3-0.5 s (its typing and lowering registries, read on
the first call of any compiled function), then about 10 ms a loop read from the cache (some
20 s of compilation the very first time, once per installation).  A pool's workers are forked
from the process that creates it (Linux), so starting numba there first makes the workers
inherit it instead of each paying again.
"""

from __future__ import annotations

import numpy as np

from ..exact.link_kernel import component_labels


def start_numba() -> None:
    """Start numba in this process: one call of a compiled loop, with the argument types the
    search passes it (so the call reads the loop the search reads: no compilation of its own)."""
    component_labels(1, np.zeros((0, 2), dtype=np.int64))
