"""The API reference (book/api.md): the package's docstrings as Sphinx reads them.

Two things. First, the docstrings are written as plain text, with the
parameters and fields as ``name: what it is`` lines whose continuations are
indented; reStructuredText reads those as broken definition lists (and an
absolute value ``|x|`` as a substitution). ``_plain_fields`` turns such a run of
lines into a bullet list and escapes the bars, in what autodoc reads only (the
source is not changed).

Second, it resolves references to names the package re-exports.

The docstrings say ``parking.plan`` or, inside ``parking.sim.control``, ``Drive``:
names that are importable there but documented where they are defined
(``parking.grid.astar.plan``, ``parking.sim.route.Drive``). When Sphinx finds no target,
this imports the name, takes the module that defines it, and resolves the
reference to that definition.
"""

import importlib
import re

from sphinx.ext.autodoc import AttributeDocumenter, ClassDocumenter, Documenter
from sphinx.util.inspect import object_description
from sphinx.util.typing import stringify_annotation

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


def _is_config(obj) -> bool:
    """A configuration record of parking.config: a pydantic dataclass."""
    from pydantic.dataclasses import is_pydantic_dataclass

    return isinstance(obj, type) and is_pydantic_dataclass(obj)


def _type(info) -> str:
    """A field's type as the signature shows it: its constraints (pydantic's ``Annotated`` metadata) are left
    to the field's description, where they read as words."""
    return stringify_annotation(info.annotation, "smart")


def _config_signature(app, what, name, obj, options, signature, return_annotation):
    """The signature of a configuration record: each field with its plain type and its default."""
    if what != "class" or not _is_config(obj):
        return None
    args = [f"{n}: {_type(info)}" + ("" if info.is_required() else f" = {object_description(info.default)}")
            for n, info in obj.__pydantic_fields__.items()]
    return f"({', '.join(args)})", return_annotation


_BOUNDS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}


def _describe(cls, name: str) -> list[str]:
    """A configuration field in words: what it accepts (from its declared type), its unit and its source
    (from its field metadata, as the provenance table reads them)."""
    import dataclasses
    import typing

    info = cls.__pydantic_fields__[name]
    bounds = [f"{sign} {getattr(m, key):g}" for m in info.metadata for key, sign in _BOUNDS.items()
              if getattr(m, key, None) is not None]
    if typing.get_origin(info.annotation) is typing.Literal:
        accepts = "One of " + ", ".join(map(repr, typing.get_args(info.annotation)))
    elif info.annotation is float:
        finite = any(getattr(m, "allow_inf_nan", True) is False for m in info.metadata)
        accepts = ("A finite number" if finite else "A number") + (f" {' and '.join(bounds)}" if bounds else "")
    elif info.annotation is bool:
        accepts = "True or False"
    else:
        accepts = f"A :class:`{info.annotation.__qualname__}`"
    lines = [accepts + ".", ""]
    meta = {f.name: f.metadata for f in dataclasses.fields(cls)}[name]
    unit = meta.get("unit")
    if isinstance(unit, dict):
        unit = ", ".join(f"{gain} {u}" for gain, u in unit.items())
    if unit:
        lines.append(f"unit: {unit}")
    if meta.get("source"):
        lines.append(f"source: {meta['source']}" + "".join(f"; {g}: {s}" for g, s in meta.get("sources", {}).items()))
    return lines


class ConfigFieldDocumenter(AttributeDocumenter):
    """A field of a configuration record: its plain type and default, and :func:`_describe` as its text."""

    objtype = "configfield"
    directivetype = "attribute"
    priority = AttributeDocumenter.priority + 1

    @classmethod
    def can_document_member(cls, member, membername, isattr, parent):
        return (isinstance(parent, ClassDocumenter) and _is_config(parent.object)
                and membername in parent.object.__pydantic_fields__)

    def add_directive_header(self, sig):
        Documenter.add_directive_header(self, sig)
        info = self.parent.__pydantic_fields__[self.objpath[-1]]
        self.add_line("   :type: " + _type(info), self.get_sourcename())
        if not info.is_required():
            self.add_line("   :value: " + object_description(info.default), self.get_sourcename())

    def get_doc(self):
        return [_describe(self.parent, self.objpath[-1])]


def setup(app):
    app.add_autodocumenter(ConfigFieldDocumenter)
    app.connect("autodoc-process-signature", _config_signature)
    app.connect("autodoc-skip-member", _skip_schema)
    app.connect("autodoc-process-docstring", _plain_fields)
    app.connect("missing-reference", _missing)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
