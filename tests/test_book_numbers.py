"""book/_ext/papernumbers.py: per-chapter numbers close up round the paper's own, and none outside a chapter."""

import importlib.util
from pathlib import Path
from types import SimpleNamespace

from docutils import nodes

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("papernumbers", ROOT / "book" / "_ext" / "papernumbers.py")
papernumbers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(papernumbers)


def _doc(*tables):
    doc = nodes.document(None, None)
    for node_id, classes in tables:
        doc += nodes.table(ids=[node_id], classes=list(classes))
    return doc


def test_the_reproduction_loses_its_number_and_the_chapter_closes_up():
    docs = {"table1": _doc(("t1", ["paper-numbered"]), ("a", []), ("b", [])),
            "lot": _doc(("slots", []))}
    env = SimpleNamespace(get_doctree=docs.__getitem__, toc_fignumbers={
        "table1": {"table": {"t1": (4, 1), "a": (4, 2), "b": (4, 3)}},
        "lot": {"table": {"slots": (1, 1)}}})
    changed = papernumbers.renumber(None, env)
    assert env.toc_fignumbers["table1"]["table"] == {"a": (4, 1), "b": (4, 2)}
    assert env.toc_fignumbers["lot"]["table"] == {"slots": (1, 1)}
    assert changed == ["table1"]


def test_a_number_outside_a_numbered_chapter_is_dropped():
    # The landing page is not a numbered chapter: Sphinx would number its table "Table 1", the paper's number.
    docs = {"intro": _doc(("claims", []))}
    env = SimpleNamespace(get_doctree=docs.__getitem__, toc_fignumbers={"intro": {"table": {"claims": (1,)}}})
    assert papernumbers.renumber(None, env) == ["intro"]
    assert env.toc_fignumbers["intro"]["table"] == {}


def test_one_chapter_over_two_pages_is_numbered_through():
    docs = {"ch": _doc(("x", ["paper-numbered"]), ("y", [])), "ch_part": _doc(("z", []))}
    env = SimpleNamespace(get_doctree=docs.__getitem__, toc_fignumbers={
        "ch": {"figure": {"x": (2, 1), "y": (2, 2)}}, "ch_part": {"figure": {"z": (2, 3)}}})
    papernumbers.renumber(None, env)
    assert env.toc_fignumbers["ch"]["figure"] == {"y": (2, 1)}
    assert env.toc_fignumbers["ch_part"]["figure"] == {"z": (2, 2)}
