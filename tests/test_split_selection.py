"""Selection rule: N equal, equally spaced holes split the n doublet only if 2n is a multiple of N.

Paper disc (a = 30 mm, b = 150 mm, h = 28 mm, grey cast iron), holes of radius
9 mm on the pitch circle r = 110 mm (friction ring), coarse sector-symmetric
Argyris meshes.  The numerical floor is the largest split of the hole-free
disc meshed with the same settings.  Numbers measured are in docs/fe.md
(regenerate: ``python tests/test_split_selection.py``).
"""

from __future__ import annotations

import functools

import pytest

from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.identify import identify_modes
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_disc

SETTINGS = MeshSettings(size=0.025, boundary_size=0.005, hole_boundary_size=0.002, grading=0.5)
BAND_HZ = (900.0, 10500.0)  # n = 0..6, m = 0 (and a few m = 1 modes)
N_MAX = 6


@functools.lru_cache(maxsize=None)
def splits(count: int) -> dict[int, float]:
    """n -> split in percent (m = 0) for ``count`` holes (0: no holes)."""
    patterns = (BoltHolePattern(count, 0.009, 0.110, offset=0.1),) if count else ()
    g = DiscGeometry(seo_kang_disc(), bolt_patterns=patterns)
    table = identify_modes(solve_modes(mesh_disc(g, SETTINGS), band_hz=BAND_HZ))
    return {d.n: d.split_percent for d in table.doublets if d.m == 0 and d.n <= N_MAX}


def floor() -> float:
    return max(splits(0).values())


def test_floor_is_round_off():
    s = splits(0)
    assert set(s) == set(range(1, N_MAX + 1))
    assert floor() < 1e-7  # percent


@pytest.mark.parametrize("count", [4, 5, 6])
def test_selection_rule(count):
    s = splits(count)
    assert set(s) == set(range(1, N_MAX + 1))
    fl = floor()
    for n, eps in s.items():
        if (2 * n) % count == 0:
            assert eps > 100 * fl, (count, n, eps, fl)
            assert eps > 1e-3  # a physical split, percent
        else:  # round-off: near the hole-free floor (itself one draw of round-off, 3e-10 to 2e-9 %), far below 1e-3
            assert eps < max(10 * fl, 1e-7), (count, n, eps, fl)


if __name__ == "__main__":  # pragma: no cover - prints the docs/fe.md table
    print(f"floor (no holes): {floor():.2e} %")
    for c in (4, 5, 6):
        print(c, {n: f"{e:.3g}" for n, e in sorted(splits(c).items())})
