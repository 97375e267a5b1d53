"""Check the PDFs of the book (make pdf) by reading them back.

    python tools/check_pdf.py book/_build/pdf/book.pdf book/_build/pdf/book-appendix.pdf

With Debian's poppler-utils (pdfinfo, pdftoppm, pdftotext) and pypdf, for each PDF:

* pages: more than ``MIN_PAGES``; every page renders (pdftoppm, at a low
  resolution) and has ink on it;
* the cover (page 1): the title and contributors of CITATION.cff, and the
  version, commit, date and licence of this checkout (book/_ext/provenance.py);
* page numbers: the page labels are "Cover", then 2, 3, ... and every page
  but the cover prints its label, alone, in its foot (the bottom margin);
* bookmarks: one for the title of every document of this PDF
  (:func:`documents`, from book/_toc.yml) and no top one for a document of the other;
  every bookmark leads to a page;
* the contents (the pages after the cover up to the first bookmarked page): each
  line ends with a page number, and that is the page of the bookmark of the same
  title; a contents line for every bookmark of the two top levels;
* no interface and no local link: no "Show code cell source" (nor "Hide", nor
  "Copy to clipboard") in the text, no link annotation to the local server or
  to a file, and the text names no ``127.0.0.1`` or ``localhost``;
* no table cell split inside a word or a number: every word of every printed
  table cell (as tools/make_pdf.py recorded them, ``book.cells.json`` beside
  ``book.pdf``) is found whole in the PDF's text, as often as the cells hold it
  (``cell_problems``). A cell printed "Tr" over "ue" leaves "True" short;
* every figure's smallest text at 7 pt or more as printed (``figure_problems``):
  each image drawn on a page is measured in the PDF (its width on the page,
  from the transformation it is drawn with) and matched by its pixel size to
  the figure file it came from, which records its smallest text and its
  resolution (as for tools/check_book_browser.py's 9 px on screen).
"""

from __future__ import annotations

import json
import re
import subprocess
import unicodedata
from collections import Counter
import sys
import tempfile
from pathlib import Path

import yaml
from PIL import Image, ImageStat
from pypdf import PdfReader

BOOK = Path(__file__).resolve().parent.parent / "book"
sys.path.insert(0, str(BOOK / "_ext"))
import provenance  # noqa: E402  (what the cover must say)

MIN_PAGES = {"main": 60, "appendix": 60}
# A page whose grey levels vary less than this is empty paper.
MIN_INK_STDDEV = 1.0
#: The documents of the appendix PDF: the part of the executed notebooks and the API reference. The rest
#: (the first page, the reproduction, the glossary, the own-experiment page) is the main PDF.
APPENDIX_PARTS = ("The executed notebooks",)
APPENDIX_FILES = ("api",)
INTERFACE_TEXT = ("Show code cell source", "Hide code cell source", "Copy to clipboard", "Show code cell output")
LOCAL = re.compile(r"^(?:https?://(?:127\.0\.0\.1|localhost|\[::1\])|file:)", re.I)


def _toc() -> dict:
    return yaml.safe_load((BOOK / "_toc.yml").read_text(encoding="utf-8"))


def _part_files(part: dict) -> list[str]:
    files = []
    for chapter in part.get("chapters", []):
        if "file" in chapter:
            files.append(chapter["file"])
        elif "glob" in chapter:
            files += sorted(p.relative_to(BOOK).with_suffix("").as_posix()
                            for p in BOOK.glob(chapter["glob"] + ".*") if p.suffix in (".md", ".ipynb"))
    return files


def documents(kind: str) -> list[str]:
    """The documents (book/_toc.yml names) of the main PDF (``"main"``) or the appendix (``"appendix"``)."""
    toc = _toc()
    main, appendix = [toc["root"]], []
    for part in toc.get("parts", []):
        for name in _part_files(part):
            (appendix if part.get("caption") in APPENDIX_PARTS or name in APPENDIX_FILES else main).append(name)
    return {"main": main, "appendix": appendix}[kind]


def title_of(name: str) -> str | None:
    """The first heading of a document of the book (a Markdown page or a notebook)."""
    page = BOOK / f"{name}.md"
    if page.is_file():
        text = page.read_text(encoding="utf-8")
    elif (page := BOOK / f"{name}.ipynb").is_file():
        cells = json.loads(page.read_text(encoding="utf-8"))["cells"]
        text = next(("".join(c["source"]) for c in cells if c["cell_type"] == "markdown"), "")
    else:
        return None
    m = re.search(r"^#\s+(.+)$", text, re.M)
    return m.group(1).replace("`", "").strip() if m else None


def toc_titles(kind: str = "main") -> list[str]:
    return [t for t in (title_of(n) for n in documents(kind)) if t]


def _normal(text: str) -> str:
    text = text.replace("\u2019", "'").replace("\u2018", "'").replace("\u201c", '"').replace("\u201d", '"')
    return re.sub(r"\s+", " ", text).strip()


def same_title(bookmark: str, title: str) -> bool:
    """A bookmark's title is a heading's text: its section number may stand before it, its "#" after it."""
    b = _normal(bookmark).rstrip("#").strip()
    t = _normal(title)
    return b == t or re.sub(r"^(?:\d+\.)+\s*", "", b) == re.sub(r"^(?:\d+\.)+\s*", "", t)


def outline_entries(reader: PdfReader) -> list[dict]:
    """Every bookmark in order: title, level (0 at the top) and page index (None when it leads nowhere)."""
    out = []

    def walk(items, level):
        for item in items:
            if isinstance(item, list):
                walk(item, level + 1)
                continue
            try:
                page = reader.get_destination_page_number(item)
            except Exception:  # noqa: BLE001 - a bookmark without a page
                page = None
            out.append({"title": str(item.title), "level": level, "page": page if page is not None and page >= 0 else None})

    walk(reader.outline, 0)
    return out


def page_count(path: Path) -> int:
    """The number of pages of a PDF (pdfinfo)."""
    info = subprocess.run(["pdfinfo", str(path)], check=True, capture_output=True, text=True).stdout
    return int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))


def page_problems(path: Path, pages: int) -> list[str]:
    """Pages that do not render (pdftoppm, at a low resolution) or have no ink on them."""
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["pdftoppm", "-r", "20", "-gray", "-png", str(path), f"{tmp}/p"], check=True)
        images = sorted(Path(tmp).glob("p-*.png"))
        if len(images) != pages:
            problems.append(f"{len(images)} of {pages} pages rendered")
        for image in images:
            with Image.open(image) as im:
                if ImageStat.Stat(im.convert("L")).stddev[0] < MIN_INK_STDDEV:
                    problems.append(f"page {int(image.stem.split('-')[1])} is blank")
    return problems


def page_texts(path: Path, layout: bool = False) -> list[str]:
    """The text of every page (pdftotext; pages are separated by form feeds)."""
    args = ["pdftotext"] + (["-layout"] if layout else []) + [str(path), "-"]
    text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    pages = text.split("\f")
    return pages[:-1] if pages and not pages[-1].strip() else pages


def cover_problems(cover_text: str, p: dict) -> list[str]:
    """What the cover (the text of page 1) lacks of the title, contributors, version, commit, date and licence."""
    text = _normal(cover_text)
    wanted = [("the title", p["title"])] + [("a contributor", c) for c in p["contributors"]] + [
        ("the version", f"Version {p['version']}"), ("the commit", p["commit"]), ("the date", p["date"]),
        ("the licence", p["statement"])]
    return [f"the cover does not show {what} {value!r}" for what, value in wanted if _normal(value) not in text]


#: The foot of a page, where its number is printed: the bottom margin of @page (book/_static/publish.css).
FOOT_PT = 16 / 25.4 * 72


def foot_texts(path: Path) -> list[str]:
    """The text in the foot of every page (pdftotext cropped to the bottom margin; points at 72 dpi)."""
    feet = []
    for number, page in enumerate(PdfReader(str(path)).pages, 1):
        width, height = float(page.mediabox.width), float(page.mediabox.height)
        feet.append(subprocess.run(
            ["pdftotext", "-f", str(number), "-l", str(number), "-r", "72", "-x", "0", "-y", str(int(height - FOOT_PT)),
             "-W", str(int(width)), "-H", str(int(FOOT_PT) + 1), str(path), "-"],
            check=True, capture_output=True, text=True).stdout)
    return feet


def label_problems(labels: list[str], feet: list[str]) -> list[str]:
    """The page labels are "Cover", 2, 3, ...; each page but the cover prints its label in its foot, alone."""
    problems = []
    if len(labels) != len(feet):
        return [f"{len(labels)} page labels for {len(feet)} pages"]
    if labels and labels[0] != "Cover":
        problems.append(f"page 1 is labelled {labels[0]!r}, not 'Cover'")
    for i, (label, foot) in enumerate(zip(labels, feet)):
        if i == 0:
            if foot.strip():
                problems.append(f"the cover prints {foot.strip()!r} in its foot")
            continue
        if label != str(i + 1):
            problems.append(f"page {i + 1} is labelled {label!r}")
        if _normal(foot) != label:
            problems.append(f"page {i + 1} does not print its number {label} in its foot (it prints {_normal(foot)!r})")
    return problems


CONTENTS_LINE = re.compile(r"^\s*(\S.*?)\s{2,}(\d+)\s*$")


def contents_lines(texts_layout: list[str], first_body_page: int) -> list[tuple[str, str]]:
    """(title, page number) of each line of the contents: the pages after the cover before ``first_body_page``."""
    lines = []
    for text in texts_layout[1:first_body_page]:
        for line in text.splitlines():   # the page's number, alone on its line, is no entry
            m = CONTENTS_LINE.match(line)
            if m:
                lines.append((m.group(1), m.group(2)))
    return lines


def contents_problems(lines: list[tuple[str, str]], marks: list[dict], labels: list[str]) -> list[str]:
    """Each contents line's number is the page label of the bookmark of its title; every top bookmark is listed."""
    problems, start = [], 0
    if not lines:
        return ["no contents with page numbers after the cover"]
    for title, number in lines:
        shown = title.rstrip("…").rstrip(".").strip()
        for i in range(start, len(marks)):
            bookmark = _normal(marks[i]["title"]).rstrip("#").strip()
            if same_title(bookmark, title) or (title.endswith("…") and bookmark.startswith(shown)):
                page = marks[i]["page"]
                if page is None or labels[page] != number:
                    problems.append(f"the contents puts {title!r} on page {number}, its bookmark on "
                                    f"{labels[page] if page is not None else 'no page'}")
                start = i + 1
                break
        else:
            problems.append(f"the contents line {title!r} (page {number}) has no bookmark")
    listed = len(lines)
    top = [m for m in marks if m["level"] <= 1]
    if listed < len(top):
        problems.append(f"the contents has {listed} lines for {len(top)} bookmarks of the two top levels")
    return problems


def link_problems(reader: PdfReader) -> tuple[list[str], int, int]:
    """Link annotations to the local server or to files; and the numbers of internal and external links."""
    problems, internal, external = [], 0, 0
    for number, page in enumerate(reader.pages, 1):
        for ref in page.get("/Annots") or []:
            annot = ref.get_object()
            if annot.get("/Subtype") != "/Link":
                continue
            action = annot.get("/A")
            action = action.get_object() if action is not None else None
            uri = str(action.get("/URI", "")) if action is not None else ""
            if uri:
                if LOCAL.match(uri):
                    problems.append(f"page {number} links to {uri[:80]!r}")
                else:
                    external += 1
            elif "/Dest" in annot or (action is not None and action.get("/S") == "/GoTo"):
                internal += 1
    return problems, internal, external


def cells_path(pdf: Path) -> Path:
    """Where tools/make_pdf.py records the printed table cells of ``pdf``: book.pdf -> book.cells.json."""
    return pdf.with_name(pdf.stem + ".cells.json")


#: What may stand around a word in a cell without being part of it.
_EDGES = ".!?()[]{},;:\"'\u201c\u201d\u2018\u2019"


def words(text: str) -> list[str]:
    """The words of a text as the PDF's text would give them: NFKC-normalised, split at white space and
    brackets, stripped of punctuation at their edges (a word of one character is too common to tell anything)."""
    out = []
    text = text.replace("\u2060", "").replace("\u00ad", "")   # the word joiners of make_pdf, soft hyphens
    # Brackets separate words too: pdftotext may set a space where a code name meets its "(" in another font.
    for word in re.split(r"[\s()\[\]{}]+", unicodedata.normalize("NFKC", text)):
        word = word.strip(_EDGES)
        if len(word) > 1:
            out.append(word)
    return out


def cell_problems(pdf_text: str, tables: list[dict]) -> list[str]:
    """Words of table cells that the PDF's text holds fewer times, whole, than the cells do: split ones.

    Each word must occur in the PDF's text at least as often as in all the cells together (the prose may
    hold it too, never less). A cell wrapped inside a word ("Tr" / "ue") or a number ("15,32" / "0")
    leaves its word short.
    """
    found = Counter(words(pdf_text))
    wanted, where = Counter(), {}
    for table in tables:
        for cell in table["cells"]:
            for word in words(cell):
                wanted[word] += 1
                where.setdefault(word, (table["name"], cell))
    problems = []
    for word, n in wanted.items():
        if found[word] < n:
            name, cell = where[word]
            problems.append(f"table {name!r}: {word!r} is printed whole {found[word]} of {n} times "
                            f"(split inside a word or a number?); first in the cell {cell[:60]!r}")
    return problems


#: The smallest text a figure may print, in pt (tools/make_pdf.py sets wide figures on landscape pages for it).
MIN_FIGURE_PT = 7.0
#: Where the figures the PDF shows come from: the built book's images, which record their text's size.
FIGURE_DIRS = (BOOK / "_build" / "singlehtml" / "_images", BOOK / "_build" / "html" / "_images")


def _multiply(m, n):
    a, b, c, d, e, f = m
    a2, b2, c2, d2, e2, f2 = n
    return (a * a2 + b * c2, a * b2 + b * d2, c * a2 + d * c2, c * b2 + d * d2,
            e * a2 + f * c2 + e2, e * b2 + f * d2 + f2)


def placed_images(reader: PdfReader) -> list[dict]:
    """Every image drawn on every page: its page (from 1), pixel size and drawn width on the page (pt).

    The content streams are read with their transformations (``cm``, ``q``/``Q``, and the matrices of the
    form XObjects an image may be drawn inside); an image fills the unit square of the transformation it
    is drawn with, so its drawn width is the length of that transformation's first row.
    """
    from pypdf.generic import ContentStream

    found = []

    def walk(contents, resources, ctm, page_number, depth=0):
        xobjects = resources.get("/XObject", {}) if resources else {}
        xobjects = xobjects.get_object() if hasattr(xobjects, "get_object") else xobjects
        stack, m = [], ctm
        for operands, op in ContentStream(contents, reader).operations:
            if op == b"q":
                stack.append(m)
            elif op == b"Q":
                m = stack.pop() if stack else ctm
            elif op == b"cm":
                m = _multiply(tuple(float(x) for x in operands), m)
            elif op == b"Do" and operands[0] in xobjects:
                x = xobjects[operands[0]].get_object()
                if x.get("/Subtype") == "/Image":
                    found.append({"page": page_number, "pixels": (int(x["/Width"]), int(x["/Height"])),
                                  "width_pt": (m[0] ** 2 + m[1] ** 2) ** 0.5})
                elif x.get("/Subtype") == "/Form" and depth < 8:
                    matrix = tuple(float(v) for v in x.get("/Matrix", [1, 0, 0, 1, 0, 0]))
                    walk(x, x.get("/Resources"), _multiply(matrix, m), page_number, depth + 1)

    for number, page in enumerate(reader.pages, 1):
        contents = page.get_contents()
        if contents is not None:
            walk(contents, page.get("/Resources").get_object() if page.get("/Resources") else None,
                 (1, 0, 0, 1, 0, 0), number)
    return found


def figure_records(dirs=FIGURE_DIRS) -> dict[tuple[int, int], tuple[float, float]]:
    """(width, height) in pixels -> (smallest text in pt, dpi) of the book's figure files (the smallest text
    of any two files of one size)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from check_book_browser import figure_text

    records = {}
    for folder in dirs:
        for path in sorted(folder.glob("*")) if folder.is_dir() else ():
            if path.suffix.lower() not in (".png", ".gif", ".jpg", ".jpeg"):
                continue
            record = figure_text(path)
            if record is None:
                continue
            with Image.open(path) as image:
                size = image.size
            if size not in records or record[0] * record[1] < records[size][0] * records[size][1]:
                records[size] = record
    return records


def figure_problems(images: list[dict], records: dict) -> tuple[list[str], int]:
    """Images whose smallest text prints under MIN_FIGURE_PT, and how many images were measured."""
    problems, measured = [], 0
    for image in images:
        record = records.get(image["pixels"])
        if record is None:
            continue   # not one of the book's figures (or one that records no text: the HTML check fails it)
        measured += 1
        smallest_pt, dpi = record
        printed = smallest_pt * (image["width_pt"] / 72) / (image["pixels"][0] / dpi)
        if printed < MIN_FIGURE_PT - 0.05:
            problems.append(f"page {image['page']}: a figure of {image['pixels'][0]} x {image['pixels'][1]} px prints "
                            f"its smallest text ({smallest_pt:g} pt at {dpi:g} dpi) at {printed:.1f} pt, "
                            f"under {MIN_FIGURE_PT:g} pt")
    return problems, measured


def check(path: Path, kind: str) -> tuple[list[str], str]:
    """What is wrong with the PDF ``path`` of the given kind, and a summary of what was checked."""
    problems = []
    pages = page_count(path)
    if pages <= MIN_PAGES[kind]:
        problems.append(f"{pages} pages, expected more than {MIN_PAGES[kind]}")
    problems += page_problems(path, pages)
    reader = PdfReader(str(path))
    texts = page_texts(path)
    text = _normal(" ".join(texts))
    problems += cover_problems(texts[0] if texts else "", provenance.provenance())
    labels = list(reader.page_labels)
    problems += label_problems(labels, foot_texts(path))
    marks = outline_entries(reader)
    if not marks:
        problems.append("no bookmarks")
    problems += [f"the bookmark {m['title']!r} leads to no page" for m in marks if m["page"] is None]
    other = "appendix" if kind == "main" else "main"
    for title in toc_titles(kind):
        if not any(same_title(m["title"], title) for m in marks):
            problems.append(f"no bookmark for {title!r}")
    for title in toc_titles(other):   # a document's title is a top bookmark (a section may share its words)
        if any(same_title(m["title"], title) for m in marks if m["level"] == 0):
            problems.append(f"a bookmark for {title!r}, which belongs to the other PDF")
    first_body = min((m["page"] for m in marks if m["page"] is not None), default=1)
    lines = contents_lines(page_texts(path, layout=True), first_body)
    problems += contents_problems(lines, marks, labels)
    if kind == "main" and "Table 1" not in text:
        problems.append("the text does not contain 'Table 1'")
    for words in INTERFACE_TEXT:
        if (n := text.count(words)):
            problems.append(f"the text shows {words!r} {n} times")
    for host in ("127.0.0.1", "localhost:"):
        if host in text:
            problems.append(f"the text names {host}")
    links, internal, external = link_problems(reader)
    problems += links
    record = cells_path(path)
    if record.is_file():
        tables = json.loads(record.read_text(encoding="utf-8"))
        problems += cell_problems(" ".join(texts), tables)
    else:
        tables = []
        problems.append(f"no record of the printed table cells ({record.name}, written by tools/make_pdf.py)")
    n_cells = sum(len(t["cells"]) for t in tables)
    small, n_figures = figure_problems(placed_images(reader), figure_records())
    problems += small
    summary = (f"{pages} pages, every page renders and has ink; the cover names the title, contributors, version, "
               f"commit, date and licence; page labels Cover, 2-{pages} printed at every foot; {len(marks)} "
               f"bookmarks, one for each of its {len(toc_titles(kind))} documents; {len(lines)} contents lines with "
               f"the pages of their bookmarks; {internal} links inside the PDF, {external} to other sites, none "
               f"local; no interface text; {n_cells} cells of {len(tables)} tables read back whole; "
               f"{n_figures} figures measured, their text at {MIN_FIGURE_PT:g} pt or more")
    return problems, summary


def main(paths: list[str]) -> int:
    status = 0
    for pdf in paths:
        path = Path(pdf)
        kind = "appendix" if path.stem.endswith("appendix") else "main"
        if not path.is_file():
            print(f"error: no PDF at {path} (make pdf)", file=sys.stderr)
            return 2
        problems, summary = check(path, kind)
        if problems:
            print(f"{path}: problems:\n  " + "\n  ".join(problems), file=sys.stderr)
            status = 1
        else:
            print(f"{path}: {summary}")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["book/_build/pdf/book.pdf", "book/_build/pdf/book-appendix.pdf"]))
