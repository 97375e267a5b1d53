"""The modules of the parking package import each other without a cycle.

The graph is read from the source with ``ast`` (nothing is imported): one node
per module of ``parking/**/*.py``, one edge per intra-package import, relative
(``from .astar import plan``, ``from . import paths``) or absolute
(``import parking.grid.jps``, ``from parking.grid.context import Plan``), at module
level and inside functions alike. A deferred import inside a function hides a
cycle from the interpreter but not from this test.
"""

import ast
import graphlib
from pathlib import Path

import pytest

PACKAGE = "parking"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE


def module_names(root: Path, package: str) -> dict[str, Path]:
    """Dotted module name -> source file, for every .py file under root."""
    names = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = path
    return names


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    """Module -> the set of package modules it imports (anywhere in its body).

    ``from X import name`` is an edge to the submodule X.name when there is one,
    else to X (name is an attribute of X). Importing a.b.c also runs the
    ``__init__`` of a.b and a, so those are edges too, except where a.b or a
    encloses the importer and is only implied: a module's enclosing packages
    are always initialised before it. Naming a package explicitly
    (``from . import name`` for a name its ``__init__`` defines) is an edge.
    """
    modules = module_names(root, package)
    graph = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        # The package a relative import of level 1 starts from.
        here = name.split(".") if is_package else name.split(".")[:-1]
        enclosing = {".".join(here[:i]) for i in range(1, len(here) + 1)}
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here[: len(here) - (node.level - 1)]
                    assert base, f"{path}:{node.lineno}: relative import beyond the top-level package"
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    targets.append(sub if sub in modules else source)
            for target in targets:
                if target != package and not target.startswith(package + "."):
                    continue
                # The longest prefix that is a module, and the packages above it.
                parts = target.split(".")
                while ".".join(parts) not in modules and len(parts) > 1:
                    parts.pop()
                for i in range(1, len(parts)):
                    prefix = ".".join(parts[:i])
                    if prefix in modules and prefix not in enclosing:
                        graph[name].add(prefix)
                if ".".join(parts) in modules and ".".join(parts) != name:
                    graph[name].add(".".join(parts))
    return graph


def find_cycle(graph: dict[str, set[str]]):
    """A cycle of the graph as a list of modules, or None."""
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        return exc.args[1]
    return None


def test_parking_has_no_import_cycle():
    graph = import_graph(ROOT, PACKAGE)
    assert "parking.grid.jps" in graph["parking.grid.astar"]  # the parser sees the edges
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_planner_layering():
    # gridsearch is the bottom layer of the grid search; jps builds on it, and
    # astar (the public plan()) on both.
    graph = import_graph(ROOT, PACKAGE)
    assert graph["parking.grid.context"] == {"parking.config"}  # the names of heuristics and algorithms
    assert graph["parking.grid.jps"] == {"parking.grid.context"}
    assert graph["parking.grid.astar"] == {"parking.grid.context", "parking.grid.jps"}


@pytest.mark.parametrize(
    "files, cycle",
    [
        # A deferred (function-level) relative import closes the loop.
        ({"a.py": "from .b import x\n", "b.py": "def f():\n    from .a import y\n"}, True),
        # `from . import c` names the submodule pkg.c; absolute imports count too.
        ({"a.py": "from . import c\n", "c.py": "import pkg.a\n"}, True),
        # A module importing its package's __init__, which imports it back.
        ({"__init__.py": "from .a import x\n", "a.py": "from pkg import version\n"}, True),
        # Subpackages and level-2 imports.
        ({"sub/__init__.py": "", "sub/m.py": "from ..a import x\n", "a.py": "from .sub.m import y\n"}, True),
        ({"a.py": "from .b import x\nimport numpy\n", "b.py": "import os\nfrom . import c\n", "c.py": ""}, False),
    ],
)
def test_cycle_detection(tmp_path, files, cycle):
    root = tmp_path / "pkg"
    for name, text in {"__init__.py": "", **files}.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    assert (find_cycle(import_graph(root, "pkg")) is not None) == cycle
