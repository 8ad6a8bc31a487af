"""Start-up cost: a single-point ``stability`` never imports numba; the numba kernel's on-disk cache hits."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python(code: str, **env: str) -> str:
    e = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", **env)
    return subprocess.run([sys.executable, "-c", code], env=e, check=True, capture_output=True, text=True).stdout


def test_stability_point_does_not_import_numba():
    out = _python(
        "import sys, io, contextlib\n"
        "from discsqueal.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    code = main(['stability', '--n', '4', '--split', '0.2', '--friction', '0.3', '--json'])\n"
        "print(code, 'numba' in sys.modules)\n")
    assert out.split() == ["0", "False"]


#: Code run in fresh processes: one call of a compiled kernel, then the kernel's on-disk cache statistics.
CACHE_RUNS = {
    "expm": ("from discsqueal.floquet import kernels\n"
             "X = np.random.default_rng(1).standard_normal((64, 4, 4))\n"
             "kernels.expm_scaled_small(X)\n", "kernels.expm_scaled_batch"),
    "continued fraction": ("from discsqueal.floquet import continued_fraction as cf\n"
                           "B = np.random.default_rng(1).standard_normal((2, 3, 4, 4)) + 0j\n"
                           "B[:, [0, 2], :2, :] = 0.0\n"
                           "C = cf.coefficients(np.array([-1, 0, 1]), B)\n"
                           "cf.mcf(C, 4, 1.0, np.ones((2, 1), complex), np.array([-1, 0]), np.zeros(2, int), "
                           "np.zeros(2), np.ones(2), 1e-12, 20, 4, 1e-9)\n", "cf.hill_mcf"),
}


@pytest.mark.skipif(not __import__("discsqueal.floquet.kernels", fromlist=["AVAILABLE"]).AVAILABLE,
                    reason="numba not installed")
@pytest.mark.parametrize("kernel", CACHE_RUNS)
def test_kernel_cache_hits_and_does_not_grow(tmp_path, kernel):
    """Each compiled kernel (the batched expm of maps, the continued fraction of the 2x2 Hill path) is compiled
    once per machine: three fresh processes on one cache directory."""
    call, name = CACHE_RUNS[kernel]
    code = ("import json, numpy as np\n" + call + f"st = {name}.stats\n"
            "print(json.dumps({'hits': sum(st.cache_hits.values()), 'misses': sum(st.cache_misses.values())}))\n")
    first = json.loads(_python(code, NUMBA_CACHE_DIR=str(tmp_path)))
    files = sorted(p.name for p in tmp_path.rglob("*") if p.is_file())
    second = json.loads(_python(code, NUMBA_CACHE_DIR=str(tmp_path)))
    third = json.loads(_python(code, NUMBA_CACHE_DIR=str(tmp_path)))
    assert first["misses"] >= 1  # compiled once ...
    assert second == third == {"hits": 1, "misses": 0}  # ... then loaded from the cache by every new process
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == files  # no file per run


def test_compiled_and_numpy_paths_agree():
    from discsqueal.floquet import expm, kernels

    if not kernels.AVAILABLE:
        pytest.skip("numba not installed")
    X = np.random.default_rng(2).standard_normal((200, 4, 4)) * np.logspace(-3, 2, 200)[:, None, None]
    E1, l1 = kernels.expm_scaled_small(X)
    old = expm.COMPILED_MIN_BATCH
    try:
        expm.COMPILED_MIN_BATCH = 10**12  # force numpy
        E2, l2 = expm.expm_scaled(X)
    finally:
        expm.COMPILED_MIN_BATCH = old
    a, b = E1 * np.exp(l1)[:, None, None], E2 * np.exp(l2)[:, None, None]
    scale = np.abs(b).max(axis=(1, 2))[:, None, None]
    assert np.max(np.abs(a - b) / scale) < 1e-12  # round-off of up to 9 squarings

