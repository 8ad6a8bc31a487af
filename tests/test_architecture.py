"""The layout is the pipeline: an import-graph test that fails when a module imports the wrong way.

Layers, bottom to top (a module may import its own layer and the ones below)::

    errors, output, quantities, threads < parameters < meshes < fem < reduced < floquet
        < analysis < study < files < plotting < report < cli

Also checked: no module imports another module's private name (``_x``); the
numerics (every layer below ``files``) import neither plotting, the CLI,
argparse nor matplotlib; the floquet kernels import only
``discsqueal.reduced.periodic``, ``discsqueal.errors``, ``discsqueal.threads`` (BLAS threads) and
``discsqueal.floquet``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "discsqueal"

LAYERS = {
    "errors": 0, "output": 0, "quantities": 0, "threads": 0,
    "parameters": 1,
    "meshes": 2,
    "fem": 3,
    "reduced": 4,
    "floquet": 5,
    "analysis": 6,
    "study": 7,
    "files": 8,
    "plotting": 9,
    "report": 10,
    "cli": 11,
}
#: Package entry points that may import anything below them.
EXEMPT = {"discsqueal", "discsqueal.__main__"}
NUMERICS_MAX = LAYERS["files"] - 1
FORBIDDEN_IN_NUMERICS = ("matplotlib", "argparse", "discsqueal.plotting", "discsqueal.cli")


def _modules() -> list[tuple[str, Path]]:
    out = []
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append((".".join(parts), p))
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> list[tuple[str, list[str], int]]:
    """(absolute module, imported names, line) of every import in the file (function bodies included)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                found.append((a.name, [], node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.append((mod, [a.name for a in node.names], node.lineno))
    return found


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "discsqueal" or len(parts) < 2:
        return None
    return LAYERS.get(parts[1])


@pytest.mark.parametrize("name,path", MODULES, ids=[m for m, _ in MODULES])
def test_imports_point_downstream(name, path):
    if name in EXEMPT:
        return
    own = _layer(name)
    assert own is not None, f"{name}: not in a known layer (add it to LAYERS in this test and to docs)"
    bad = []
    for mod, names, line in _imports(name, path):
        targets = [mod] + ([f"{mod}.{n}" for n in names] if mod == "discsqueal" else [])
        for t in targets:
            lay = _layer(t)
            if lay is not None and lay > own:
                bad.append(f"line {line}: imports {t} (layer {lay} above {own})")
    assert not bad, f"{name} imports upward: " + "; ".join(bad)


@pytest.mark.parametrize("name,path", MODULES, ids=[m for m, _ in MODULES])
def test_no_private_names_across_modules(name, path):
    bad = []
    for mod, names, line in _imports(name, path):
        if not mod.startswith("discsqueal"):
            continue
        if any(part.startswith("_") for part in mod.split(".")[1:] if part not in ("__main__",)):
            bad.append(f"line {line}: private module {mod}")
        bad += [f"line {line}: {mod}.{n}" for n in names if n.startswith("_") and n != "__version__"]
    assert not bad, f"{name} imports private names: " + "; ".join(bad)


@pytest.mark.parametrize("name,path", MODULES, ids=[m for m, _ in MODULES])
def test_numerics_never_import_plotting_or_cli(name, path):
    lay = _layer(name)
    if name in EXEMPT or lay is None or lay > NUMERICS_MAX:
        return
    bad = [f"line {line}: {mod}" for mod, _, line in _imports(name, path)
           if any(mod == f or mod.startswith(f + ".") for f in FORBIDDEN_IN_NUMERICS)]
    assert not bad, f"{name} (numerics) imports plotting/CLI: " + "; ".join(bad)


def test_floquet_kernels_import_only_periodic_and_errors():
    allowed = ("discsqueal.reduced.periodic", "discsqueal.errors", "discsqueal.threads", "discsqueal.floquet")
    for name, path in MODULES:
        if not name.startswith("discsqueal.floquet"):
            continue
        for mod, _, line in _imports(name, path):
            if mod.startswith("discsqueal"):
                assert mod.startswith(allowed), f"{name} line {line} imports {mod}"


def test_the_checker_catches_violations(tmp_path):
    """The rules above can fail: a synthetic module that imports upward, privately and plotting."""
    bad = tmp_path / "discsqueal" / "fem" / "bad.py"
    bad.parent.mkdir(parents=True)
    bad.write_text("from ..analysis.maps import stability_map\nfrom .eigen import _factorise\nimport matplotlib\n")
    found = _imports("discsqueal.fem.bad", bad)
    assert ("discsqueal.analysis.maps", ["stability_map"], 1) in found
    assert _layer("discsqueal.analysis.maps") > _layer("discsqueal.fem.bad")
    assert any(n.startswith("_") for _, names, _ in found for n in names)
    assert any(m == "matplotlib" for m, _, _ in found)
