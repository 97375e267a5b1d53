"""What one run's results depend on, found statically: the Snakefile declares these as the job's inputs.

* **Code**: the package modules the notebook imports, and the modules those
  import, transitively (:func:`imported_modules`, an ``ast`` walk over the
  notebook's code cells and then over the package's source; importing
  ``parking.x`` runs ``parking/__init__.py`` too, so it counts). A notebook
  that never imports ``parking.plotting`` does not rerun when it changes.
  Each module is fingerprinted by its syntax tree (:func:`code_fingerprint`):
  comments, blank lines and formatting change nothing, so editing a comment
  reruns nothing.
* **Data**: the files behind the ``parking.paths`` names that the notebook or
  one of its modules uses (``paths.PAPER_TABLE1``, ``paths.BENCHMARKS``, ...;
  :data:`DATA_FILES`), and the lot files its parameters name (``lot_name =
  "paper"`` is ``data/scenes/paper_lot.toml``; a path to a ``.toml`` file
  anywhere is that file), plus any other parameter that names an existing
  file. A new file in ``data/scenes`` is an input of no run that does not
  name it.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
from pathlib import Path

from parking import paths

# The files behind each parking.paths name, as globs under the project root. SCENES is not here: which
# lot a run reads is given by its parameters (lot_files); the output locations are not inputs.
DATA_FILES = {
    "PAPER_TABLE1": ("data/paper/table1.csv",),
    "BENCHMARKS": ("data/benchmarks/**/*",),
    "MOVINGAI": ("data/benchmarks/movingai/**/*",),
    "WARTHOG": ("data/benchmarks/warthog.csv",),
    "DATA": ("data/paper/**/*", "data/benchmarks/**/*"),
    "ROOT": ("data/paper/**/*", "data/benchmarks/**/*"),
}


def notebook_source(path) -> str:
    """The code cells of a notebook, IPython magics and shell escapes left out."""
    nb = json.loads(Path(path).read_text(encoding="utf-8"))
    cells = []
    for cell in nb.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        src = cell.get("source", "")
        src = "".join(src) if isinstance(src, list) else src
        cells.append("\n".join(line for line in src.splitlines() if not line.lstrip().startswith(("%", "!"))))
    return "\n".join(cells)


@functools.lru_cache(maxsize=None)
def _tree(path: Path, mtime_ns: int) -> ast.AST:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def tree(path) -> ast.AST:
    """A module's syntax tree, parsed once per version of the file (every run's closure shares them)."""
    path = Path(path)
    return _tree(path, path.stat().st_mtime_ns)


def _module_file(name: str, src_dir: Path) -> Path | None:
    base = src_dir.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(tree: ast.AST, module: str, is_package: bool, package: str) -> set[str]:
    """Dotted names of the package's modules that ``tree`` (module ``module``) may import."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = module.split(".") if module else []
                if not is_package:
                    parts = parts[:-1]
                parts = parts[:len(parts) - (node.level - 1)] if node.level > 1 else parts
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)  # a submodule, if it is one
    ours = set()
    for name in found:
        if name == package or name.startswith(package + "."):
            parts = name.split(".")
            ours.update(".".join(parts[:i]) for i in range(1, len(parts) + 1))  # parents run first
    return ours


@functools.lru_cache(maxsize=None)
def _module_imports(path: Path, mtime_ns: int, name: str, package: str) -> frozenset:
    return frozenset(_imports(tree(path), name, path.name == "__init__.py", package))


def imported_modules(source: str, package: str = "parking", src_dir: Path = paths.ROOT) -> list[Path]:
    """The files of the package's modules that code ``source`` imports, directly or not, sorted."""
    src_dir = Path(src_dir)
    todo = _imports(ast.parse(source), "", False, package)
    seen: dict[str, Path] = {}
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name, src_dir)
        if path is None:
            continue  # an attribute imported from a module, not a module
        seen[name] = path
        todo |= _module_imports(path, path.stat().st_mtime_ns, name, package) - set(seen)
    return sorted(seen.values())


def code_fingerprint(path) -> str:
    """A hash of a module's syntax tree: the same for two versions that differ only in comments or layout."""
    path = Path(path)
    return _fingerprint(path, path.stat().st_mtime_ns)


@functools.lru_cache(maxsize=None)
def _fingerprint(path: Path, mtime_ns: int) -> str:
    return hashlib.sha256(ast.dump(tree(path)).encode()).hexdigest()[:16]


def _path_chain(node) -> tuple[str, tuple[str, ...]] | None:
    """``paths.NAME / "a" / "b"`` as ("NAME", ("a", "b")); a bare ``paths.NAME`` as ("NAME", ())."""
    parts = []
    while isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
        if not (isinstance(node.right, ast.Constant) and isinstance(node.right.value, str)):
            return None
        parts.append(node.right.value)
        node = node.left
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "paths":
        return node.attr, tuple(reversed(parts))
    return None


def path_refs(source: str, modules: list[Path]) -> set[tuple[str, tuple[str, ...]]]:
    """The ``parking.paths`` names used by ``source`` or one of ``modules``, each with the constant parts
    joined to it (``paths.DATA / "paper" / "table1.csv"`` is ("DATA", ("paper", "table1.csv")))."""
    refs = set()
    for parsed in [ast.parse(source)] + [tree(m) for m in modules]:
        refs |= _refs(parsed)
    return refs


@functools.lru_cache(maxsize=None)
def _refs(parsed: ast.AST) -> frozenset:
    """The references of one syntax tree (trees are cached, so is this)."""
    refs = set()
    inner = set()
    for node in ast.walk(parsed):  # breadth first: the outermost '/' of a chain comes first
        if isinstance(node, ast.BinOp) and id(node) not in inner:
            chain = _path_chain(node)
            if chain is not None:
                refs.add(chain)
                sub = node.left
                while isinstance(sub, ast.BinOp):
                    inner.add(id(sub))
                    sub = sub.left
                inner.add(id(sub))
    for node in ast.walk(parsed):
        if id(node) in inner:
            continue
        if isinstance(node, ast.BinOp) and _path_chain(node) is not None:
            continue
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "paths":
            refs.add((node.attr, ()))
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[-1] == "paths":
            refs.update((alias.name, ()) for alias in node.names)
    return frozenset(refs)


# Where each parking.paths name points, under the project root, for a reference with more parts.
BASES = {"ROOT": ".", "DATA": "data", "BENCHMARKS": "data/benchmarks", "MOVINGAI": "data/benchmarks/movingai",
         "WARTHOG": "data/benchmarks/warthog.csv",
         "PAPER_TABLE1": "data/paper/table1.csv"}


def data_files(refs, root: Path = paths.ROOT) -> list[Path]:
    """The data files behind ``refs`` (from :func:`path_refs`): a file or every file of a directory when
    the reference names one (``paths.DATA / "paper"``), else the globs of :data:`DATA_FILES`."""
    root = Path(root)
    files = set()
    for name, parts in refs:
        if parts and name in BASES:
            target = root / BASES[name] / Path(*parts)
            if target.is_file():
                files.add(target)
                continue
            if target.is_dir():
                files.update(target.rglob("*"))
                continue
        files.update(p for pattern in DATA_FILES.get(name, ()) for p in root.glob(pattern))
    return sorted(p for p in files if p.is_file() and not p.name.startswith(".") and "__pycache__" not in p.parts)


def _strings(value):
    if isinstance(value, str):
        yield value
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _strings(v)
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)


def lot_files(parameters: dict, cwd: Path, scenes: Path = paths.SCENES) -> list[Path]:
    """The lot files a run's parameters name, resolved as :func:`parking.lot.model.load_lot` does (relative
    paths from the notebook's directory, where papermill runs it), and any other existing file a string
    parameter names. A lot parameter (its name has ``lot`` in it) naming no lot raises ``ValueError``."""
    cwd, scenes = Path(cwd), Path(scenes)
    found = set()
    for key, value in parameters.items():
        for text in _strings(value):
            if not text or "\n" in text or len(text) > 4096:
                continue
            candidate = Path(text) if Path(text).is_absolute() else cwd / text
            if candidate.suffix == ".toml" or len(Path(text).parts) > 1:
                if candidate.is_file():
                    found.add(candidate.resolve())
                elif "lot" in key:
                    raise ValueError(f"parameter {key!r}: lot file not found: {candidate}")
                continue
            if "lot" in key:
                named = [scenes / f"{stem}.toml" for stem in (f"{text}_lot", text)]
                hit = next((p for p in named if p.is_file()), None)
                if hit is None:
                    raise ValueError(f"parameter {key!r}: no lot named {text!r} in {scenes}")
                found.add(hit.resolve())
            elif candidate.is_file():
                found.add(candidate.resolve())
    return sorted(found)
