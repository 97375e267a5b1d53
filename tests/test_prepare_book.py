"""tools/prepare_book.py: what it removes from a built book, and what it leaves."""

import importlib.util

from parking.paths import ROOT

_spec = importlib.util.spec_from_file_location("prepare_book", ROOT / "tools" / "prepare_book.py")
prepare_book = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(prepare_book)


def test_built_pages_without_a_source_are_removed_and_the_rest_kept(tmp_path):
    book = tmp_path / "book"
    html = book / "_build" / "html"
    for rel in ("intro.md", "notebooks/04_table1.ipynb"):
        (book / rel).parent.mkdir(parents=True, exist_ok=True)
        (book / rel).write_text("x")
    kept = ["intro.html", "notebooks/04_table1.html", "index.html", "search.html", "genindex.html",
            "_static/x.html"]
    gone = ["notebooks/05_table1.html", "old_chapter.html"]
    for rel in kept + gone + ["_sources/notebooks/05_table1.ipynb"]:
        (html / rel).parent.mkdir(parents=True, exist_ok=True)
        (html / rel).write_text("<html></html>")
    assert prepare_book.remove_orphan_pages(book) == len(gone)
    assert all((html / rel).is_file() for rel in kept)
    assert not any((html / rel).exists() for rel in gone)
    assert not (html / "_sources" / "notebooks" / "05_table1.ipynb").exists()
