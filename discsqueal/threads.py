"""BLAS threads: the package's one adapter to threadpoolctl.

The sparse solves of the FE stage and the dense eigen-decompositions of the
N-mode Floquet spectra run with BLAS pinned to one thread.  Threaded BLAS gains
little on these sizes and, on a busy 2-core machine, costs several times the
CPU: the FE path took 41 s wall instead of 10 s (issue 13), and the five-bolt
verdict's 35- to 79-mode spectra took longer with two threads on an idle machine than with one
(docs/nmode.md, "Cost of the FE verdict").
"""

from __future__ import annotations

from typing import Any

__all__ = ["one_blas_thread"]


def one_blas_thread() -> Any:
    """Context manager pinning BLAS to one thread (``threadpoolctl.threadpool_limits``); nests."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")
