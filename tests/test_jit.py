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


def test_the_first_compilation_is_announced_once_and_only_for_the_prefix(monkeypatch):
    from numba import njit
    from numba.core import event

    monkeypatch.setattr(jit, "_ANNOUNCERS", {})
    said: list[str] = []
    jit.announce_compilation(said.append, prefix="probe.")
    jit.announce_compilation(lambda note: said.append("a second note"), prefix="probe.")
    try:
        elsewhere: dict = {"__name__": "elsewhere"}
        exec("def once(values):\n    return values.sum()", elsewhere)
        assert njit(elsewhere["once"])(np.ones(3)) == 3.0 and said == []  # not a module of the prefix
        probe: dict = {"__name__": "probe.loops"}
        exec("def twice(v):\n    return 2 * v.sum()\n\ndef thrice(v):\n    return 3 * v.sum()", probe)
        assert njit(probe["twice"])(np.ones(3)) == 6.0 and njit(probe["thrice"])(np.ones(3)) == 9.0
    finally:
        event.unregister("numba:compile", jit._ANNOUNCERS["probe."])
    assert said == [jit.COMPILING_NOTE]


def test_a_loop_compiled_is_announced_and_one_read_from_the_cache_is_not(tmp_path):
    """Two processes, one cache: the first compiles (the note), the second reads (no note)."""
    code = textwrap.dedent(
        """
        import numpy as np
        from octgrasp_nlp.core import jit
        jit.announce_compilation(print)
        from octgrasp_nlp.exact.link_kernel import component_labels
        print(component_labels(3, np.array([[0, 2]])).tolist())
        """
    )
    env = {"NUMBA_CACHE_DIR": str(tmp_path), "PATH": "/usr/bin:/bin"}
    first, second = (
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
        for _ in range(2)
    )
    assert (first, second) == (f"{jit.COMPILING_NOTE}\n[0, 1, 0]\n", "[0, 1, 0]\n")


def test_the_command_line_says_it_compiles_on_a_terminal(tmp_path):
    """On a terminal (a pseudo-terminal here) with an empty cache, the note comes before any
    result; the run is stopped once it has come (the compilation would take 10-30 s)."""
    import os
    import pty
    import select
    import signal
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(root))
    leader, follower = pty.openpty()
    command = [sys.executable, "-m", "octgrasp_nlp", "grasp", "problems/objects/box.toml", "--planes", "4"]
    run = subprocess.Popen(command, cwd=root, env=env, stdout=subprocess.PIPE, stderr=follower)
    os.close(follower)
    seen, ends = b"", time.monotonic() + 120
    try:
        while jit.COMPILING_NOTE.encode() not in seen and time.monotonic() < ends and run.poll() is None:
            if select.select([leader], [], [], 0.5)[0]:
                seen += os.read(leader, 4096)
    finally:
        run.send_signal(signal.SIGKILL)
        run.wait()
        os.close(leader)
    assert jit.COMPILING_NOTE.encode() in seen, seen
