"""User objective terms for tests/test_optimize.py (``optimize_terms:function`` in a SPEC).

Importable by Dask workers too: the tests put this folder on their PYTHONPATH.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

OPTIMUM = {"reflexes.gain_sol": 1.35, "reflexes.gain_vas": 1.05}


def quadratic(result) -> float:
    """Known minimum 0 at OPTIMUM (squared distance in units of 0.1)."""
    return sum(((result.params[k] - v) / 0.1) ** 2 for k, v in OPTIMUM.items())


def kill_worker_once(result) -> float:
    """SIGKILLs the process it runs in, the first time only (a marker file remembers)."""
    marker = Path(os.environ["GEYER_SIM_TEST_KILL_MARKER"])
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return 0.0
    os.close(fd)
    os.kill(os.getpid(), signal.SIGKILL)
    return 0.0


def always_fails(result) -> float:
    """Raises every time; each call appends a line to GEYER_SIM_TEST_CALLS."""
    with open(os.environ["GEYER_SIM_TEST_CALLS"], "a") as f:
        f.write("call\n")
    raise RuntimeError("this term always fails")
