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


def test_a_notebook_page_shows_a_chapter_figure_under_the_chapter_number_only():
    figures = {"f.png": {"chapter": "figures", "label": "fig-f", "alt": "Three panels against time.", "width": "100%",
                         "caption": "Look at the error: it falls to zero."}}
    cell = prepare_book.figures_cell(["f.png", "g.png"], figures)
    assert "{figure}" not in cell  # no second number: an unnumbered image
    assert "```{image} ../generated/figures/f.png\n:alt: Three panels against time.\n:width: 100%\n```" in cell
    assert "{numref}`fig-f` in {doc}`../figures`: Look at the error: it falls to zero." in cell
    assert "`g.png`, shown in no chapter" in cell


def test_the_chapters_figures_are_read_with_their_label_and_caption():
    figures = prepare_book.chapter_figures()
    # Every generated figure a chapter shows has a label, so that its notebook page can refer to its number.
    assert figures and all(f["label"] and f["caption"] for f in figures.values()), \
        [n for n, f in figures.items() if not (f["label"] and f["caption"])]
