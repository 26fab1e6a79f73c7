"""The import graph of the burnish distribution has no circles.

Every ``import`` and ``from ... import`` in the source (module level, inside functions, and under
``if TYPE_CHECKING:``) is an edge from the importing module to each burnish module it names.
A circle there means two rooms that cannot be read, tested or moved apart; the two that this
check was written against were ``scratches`` ↔ ``scratch_pits`` and ``samples.catalog`` ↔
``samples.scenes_*``. Tests are left out (they import whatever they check).
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def package_folders() -> dict[str, Path]:
    """pyproject.toml's ``package-dir``: dotted package name → repository folder."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    return {name: ROOT / folder for name, folder in config["package-dir"].items()}


def source_modules() -> dict[str, Path]:
    """Dotted module name → source file, for every module of the distribution except tests."""
    folders = package_folders()
    modules = {}
    for package, folder in folders.items():
        for path in folder.rglob("*.py"):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if "tests" in parts or "node_modules" in parts:
                continue
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join([package, *parts])] = path
    return modules


def imports_of(module: str, path: Path, known: set[str]) -> set[str]:
    """The burnish modules that ``module`` (source at ``path``) imports anywhere in its body."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:   # relative: level 1 is this package, 2 its parent, ...
                anchor = package[:len(package) - (node.level - 1)]
                base = ".".join([*anchor, base] if base else anchor)
            names = [base, *(f"{base}.{alias.name}" for alias in node.names)]
        else:
            continue
        found.update(name for name in names if name in known and name != module)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = source_modules()
    return {name: imports_of(name, path, set(modules)) for name, path in modules.items()}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm, iterative)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_circles_finds_a_circle_of_two_and_a_longer_one():
    """The checker itself: a ↔ b and c → d → e → c are found, the tail f → a is not part of one."""
    graph = {"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}}
    assert sorted(circles(graph)) == [["a", "b"], ["c", "d", "e"]]


def test_imports_of_resolves_relative_and_lazy_imports(tmp_path):
    """``from . import x`` in a package, ``from ..y import z`` inside a function, and a
    TYPE_CHECKING import all count as edges."""
    source = tmp_path / "mod.py"
    source.write_text("from . import sibling\n"
                      "from typing import TYPE_CHECKING\n"
                      "if TYPE_CHECKING:\n    from burnish.tools.other import Thing\n"
                      "def f():\n    from ..up import name\n")
    known = {"burnish.tools.sub.sibling", "burnish.tools.other", "burnish.tools.up"}
    assert imports_of("burnish.tools.sub.mod", source, known) == known


def test_the_distribution_has_no_import_circles():
    """Over every source module of burnish (burnish/, conformance/, tools/, viewer/, schema/)."""
    graph = import_graph()
    assert len(graph) > 100, f"only {len(graph)} modules found: is package-dir read correctly?"
    assert "burnish.tools.validate.rules" in graph
    found = circles(graph)
    if found:
        pytest.fail("import circles (each list imports itself round):\n" +
                    "\n".join(" ↔ ".join(component) for component in found))
