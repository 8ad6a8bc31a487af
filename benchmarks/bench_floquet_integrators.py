"""Floquet integrators on a brake-doublet-like system: accuracy vs steps and cost.

Run:  python benchmarks/bench_floquet_integrators.py

Pinned to one BLAS thread.  Prints, for each method, the Floquet exponent
against the steps per revolution, and the wall time needed to reach a
relative error of 1e-6 against a tightly converged reference, as ratios to the
naive cost (piecewise-left, k = 720, the paper's choice) measured in the same run.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import contextlib  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.reduced.periodic import PeriodicSystem  # noqa: E402

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # env vars above already pin BLAS
    threadpool_limits = None

TARGET = 1e-6
METHODS = [("piecewise", "left"), ("piecewise", "midpoint"), ("magnus4", "left"), ("magnus6", "left")]
STEPS = [180 * 2**j for j in range(11)]  # 180 .. 184320


def doublet_system(
    f_n: float = 4629.0,
    split: float = 0.2e-2,
    n: int = 4,
    speed: float = 3.0,
    contact: float = 2e7,
    contact_variation: float = 1e7,
    skew: float = 1e7,
    damping: float = 1.0,
) -> PeriodicSystem:
    r"""2-dof doublet :math:`\ddot q + C(t)\dot q + K(t)q = 0` over one revolution.

    .. math::

        K = \mathrm{diag}(\omega_n^2, \omega_n'^2) - n^2\Omega^2 I + k_0 I
            + k_1 R(2n\Omega t) + s\,J,\qquad
        C = 2n\Omega\,J + d\,(I + \tfrac12 R(2n\Omega t)),

    with :math:`R(\phi)=[[\cos\phi,\sin\phi],[\sin\phi,-\cos\phi]]`,
    :math:`J=[[0,1],[-1,0]]`, :math:`\omega_n' = \omega_n(1+\text{split})`.
    """
    w1 = 2.0 * math.pi * f_n
    w2 = w1 * (1.0 + split)
    I = np.eye(2)
    J = np.array([[0.0, 1.0], [-1.0, 0.0]])
    Rc = np.array([[1.0, 0.0], [0.0, -1.0]])
    Rs = np.array([[0.0, 1.0], [1.0, 0.0]])
    K0 = np.diag([w1**2, w2**2]) - (n * speed) ** 2 * I + contact * I + skew * J
    C0 = 2 * n * speed * J + damping * I
    z = np.zeros((2, 2))
    return PeriodicSystem(
        period=2.0 * math.pi / speed,
        harmonics=np.array([0, 2 * n]),
        K_cos=np.stack([K0, contact_variation * Rc]),
        K_sin=np.stack([z, contact_variation * Rs]),
        C_cos=np.stack([C0, 0.5 * damping * Rc]),
        C_sin=np.stack([z, 0.5 * damping * Rs]),
        frequency_scale=w1,
        reference_frequency=w1,
    )


def timed(system, k, method, sample, repeat=7):
    best, x = np.inf, None
    for _ in range(repeat if k <= 12000 else 1):  # best of `repeat`
        t = time.perf_counter()
        x = float(floquet_analysis(system, FloquetSettings(steps=k, method=method, sample=sample, over="revolution")).floquet_exponent)
        best = min(best, time.perf_counter() - t)
    return x, best


def main():
    system = doublet_system()
    ref, _ = timed(system, 92160, "magnus4", "left", 1)
    check, _ = timed(system, 46080, "magnus4", "left", 1)
    print(f"reference: magnus4 k=92160  floquet exponent = {ref:.12f} 1/s "
          f"(k=46080 differs by {abs(check - ref):.1e})")
    _, naive = timed(system, 720, "piecewise", "left", 5)
    print(f"naive cost: piecewise-left k=720 = {naive * 1e3:.2f} ms\n")
    summary = []
    for method, sample in METHODS:
        name = f"{method}-{sample}" if method == "piecewise" else method
        print(f"{name}:\n  {'k':>7} {'exponent 1/s':>18} {'rel.err':>9} {'time ms':>9}")
        reached = None
        for k in STEPS:
            x, t = timed(system, k, method, sample)
            err = abs(x - ref) / abs(ref)
            print(f"  {k:>7} {x:>18.10f} {err:>9.1e} {t * 1e3:>9.2f}")
            if err < TARGET:
                reached = (k, t)
                break
        summary.append((name, reached))
    base = next(r for n, r in summary if n == "piecewise-left")
    print(f"\ncost to reach relative error {TARGET:g} (ratios vs piecewise-left k=720 "
          f"and vs piecewise-left at the target):")
    print(f"  {'method':<20} {'k':>7} {'time ms':>9} {'/naive720':>10} {'/pw-left':>9}")
    for name, r in summary:
        if r is None:
            print(f"  {name:<20} {'not reached by k=' + str(STEPS[-1]):>30}")
            continue
        k, t = r
        rel = f"{t / base[1]:>9.3f}" if base else f"{'-':>9}"
        print(f"  {name:<20} {k:>7} {t * 1e3:>9.2f} {t / naive:>10.2f} {rel}")


if __name__ == "__main__":
    ctx = threadpool_limits(1) if threadpool_limits else contextlib.nullcontext()
    with ctx:
        main()
