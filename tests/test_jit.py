"""core.jit.compiled: numba's cache on disk where there is one, and without it a warning and a
loop that still runs (a read-only install run by a user without a writable home)."""

import logging
import subprocess
import sys
import textwrap

import numpy as np

from octgrasp_nlp.core import jit


def test_a_loop_numba_cannot_cache_compiles_without_a_cache_and_warns_once(monkeypatch, caplog):
    # A function whose source numba cannot place (defined by exec: no file) has no cache locator,
    # as a module in a read-only directory has for a user whose ~/.cache is read-only too.
    monkeypatch.setattr(jit, "_WARNED", [])
    namespace: dict = {}
    exec(
        "def twice(values):\n    total = 0.0\n    for v in values:\n        total += 2 * v\n    return total", namespace
    )
    with caplog.at_level(logging.WARNING, logger="octgrasp_nlp"):
        looped = jit.compiled(namespace["twice"])
        again = jit.compiled(error_model="numpy")(namespace["twice"])
    assert looped(np.arange(4.0)) == 12.0 and again(np.ones(3)) == 6.0
    said = [r.getMessage() for r in caplog.records if r.name == "octgrasp_nlp"]
    assert len(said) == 1 and "NUMBA_CACHE_DIR" in said[0]


def test_the_kernels_import_with_numbas_cache_in_a_directory_of_its_own(tmp_path):
    """NUMBA_CACHE_DIR honoured: the search's loops cached there, no warning."""
    code = textwrap.dedent(
        """
        import warnings
        warnings.simplefilter("error")
        import numpy as np
        from octgrasp_nlp.exact.link_kernel import component_labels
        print(component_labels(3, np.array([[0, 2]])).tolist())
        """
    )
    env = {"NUMBA_CACHE_DIR": str(tmp_path), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "[0, 1, 0]"
    assert any(tmp_path.rglob("*.nbi"))  # the cache is there
