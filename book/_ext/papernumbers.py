"""Numbers that cannot be confused with the paper's: per chapter, and none on our reproductions.

The chapters are numbered (``numbered: 1`` in ``_toc.yml``), so Sphinx's
``numfig`` numbers tables and figures per chapter: "Table 4.2", "Fig. 5.1",
never the "Table 1" or "Figure 4" of the paper. Two kinds of captioned
table or figure get no automatic number at all, and the numbers after them
close up (4.1, 4.2, ... with no gap):

* our reproductions of the paper's own Table 1 and Figures 4 and 5, marked
  with the class ``paper-numbered`` (``:class:`` of a csv-table, ``:figclass:``
  of a figure): their captions carry the paper's name, "Table 1 (reproduced)",
  and a second, automatic number beside it would only confuse;
* any table or figure outside a numbered chapter (the landing page): Sphinx
  would number it "Table 1", "Fig. 1", the paper's numbers.

A cross-reference to an unnumbered one must name it (``{ref}``); ``{numref}``
fails the build, which runs with warnings as errors.
"""

from __future__ import annotations

from docutils import nodes

CLASS = "paper-numbered"


def _marked_ids(env, docname: str) -> set[str]:
    doctree = env.get_doctree(docname)
    return {node["ids"][0] for node in doctree.findall(nodes.Element)
            if CLASS in node.get("classes", ()) and node.get("ids")}


def renumber(app, env) -> list[str]:
    """Drop the numbers of marked and unchaptered nodes, close up the rest; the pages whose numbers changed."""
    numbers = env.toc_fignumbers
    groups: dict[tuple, list] = {}
    changed = set()
    for docname, by_type in numbers.items():
        marked = _marked_ids(env, docname)
        for figtype, ids in by_type.items():
            for node_id, number in list(ids.items()):
                if node_id in marked or len(number) < 2:
                    del ids[node_id]
                    changed.add(docname)
                else:
                    groups.setdefault((figtype, number[:-1]), []).append((number[-1], docname, node_id))
    for (figtype, prefix), members in groups.items():
        for n, (old, docname, node_id) in enumerate(sorted(members), start=1):
            if old != n:
                numbers[docname][figtype][node_id] = (*prefix, n)
                changed.add(docname)
    return sorted(changed)


def setup(app):
    # After Sphinx's toctree collector (priority 500) has assigned the numbers.
    app.connect("env-get-updated", renumber, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
