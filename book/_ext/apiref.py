"""The API reference (book/api.md): the package's docstrings as Sphinx reads them.

Two things. First, the docstrings are written as plain text, with the
parameters and fields as ``name: what it is`` lines whose continuations are
indented; reStructuredText reads those as broken definition lists (and an
absolute value ``|x|`` as a substitution). ``_plain_fields`` turns such a run of
lines into a bullet list and escapes the bars, in what autodoc reads only (the
source is not changed).

Second, it resolves references to names the package re-exports.

The docstrings say ``parking.plan`` or, inside ``parking.control``, ``Drive``:
names that are importable there but documented where they are defined
(``parking.astar.plan``, ``parking.route.Drive``). When Sphinx finds no target,
this imports the name, takes the module that defines it, and resolves the
reference to that definition.
"""

import importlib
import re

FIELD = re.compile(r"^[A-Za-z_`\"][\w ,.()*\"'`=/-]{0,60}: ")


def _plain_fields(app, what, name, obj, options, lines):
    out, in_list = [], False
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if not line.strip():
            in_list = False
            out.append(line)
            continue
        indented = line.startswith(" ")
        starts = not indented and FIELD.match(line)
        if starts and (in_list or nxt.startswith(" ") or FIELD.match(nxt)):
            if not in_list and out and out[-1].strip():
                out.append("")
            in_list = True
            out.append("- " + line)
        elif in_list and indented:
            out.append("  " + line.strip())
        else:
            if in_list and not indented:
                out.append("")
                in_list = False
            out.append(line)
    def table(l):
        l = l.strip()
        return l.startswith("+-") or (l.startswith("|") and l.endswith("|") and l.count("|") > 2)
    lines[:] = [l if table(l) else re.sub(r"(?<!\\)\|", r"\\|", l) for l in out]


def _locate(name: str):
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for attr in parts[i:]:
                obj = getattr(obj, attr)
        except AttributeError:
            return None
        module = getattr(obj, "__module__", None)
        qualname = getattr(obj, "__qualname__", None)
        if module and qualname and not isinstance(obj, type(importlib)):
            return f"{module}.{qualname}"
        return None
    return None


def _missing(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"]
    candidates = [target]
    if node.get("py:module"):
        candidates.append(f"{node['py:module']}.{target}")
    domain = env.get_domain("py")
    for name in candidates:
        if not name.startswith("parking"):
            continue
        real = _locate(name)
        if real and real != target:
            found = domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], real, node, contnode)
            if found is None and node["reftype"] != "obj":
                found = domain.resolve_xref(env, node["refdoc"], app.builder, "obj", real, node, contnode)
            if found is not None:
                return found
    return None


def _skip_schema(app, what, name, obj, skip, options):
    """The lot file's pydantic schema classes are documented as the schema itself
    (data/scenes/lot.schema.json, described in the lot chapter), not member by member:
    their annotated types would only list pydantic's internals."""
    try:
        from pydantic import BaseModel
    except ImportError:  # pragma: no cover - pydantic is pinned
        return None
    if isinstance(obj, type) and issubclass(obj, BaseModel):
        return True
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_schema)
    app.connect("autodoc-process-docstring", _plain_fields)
    app.connect("missing-reference", _missing)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
