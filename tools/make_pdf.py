"""Print the single-page build of the book to two PDFs with Debian's headless Chromium.

    python tools/make_pdf.py book/_build/singlehtml book/_build/pdf

writes ``book.pdf`` (the chapters: the book's first page, the reproduction,
the glossary and the own-experiment page) and ``book-appendix.pdf`` (the API
reference and the executed notebooks), which documents go where being
``check_pdf.documents`` (from book/_toc.yml). Each has a cover (title and
contributors from CITATION.cff; version, commit, date and licence from
book/_ext/provenance.py, as in the HTML footers), a contents with page
numbers, page numbers on every page but the cover, and a bookmark for every
heading.

The page is served from a local HTTP server (as tools/check_book_browser.py
does), so MathJax runs; the PDF is printed once every image has loaded and
every equation is typeset. Before printing, the page is made fit for paper in
the browser (``PREPARE_JS``): the other PDF's documents are taken out; the
code cells' "Show code cell source" toggles (their code is in the notebooks)
and every button are removed and other folded blocks opened; a link inside
the PDF stays a link to its target, any other link to the local server (a
download, an image, a page of the other PDF) is printed as its text, and links
to other sites are kept. Then the page is laid out as for print and checked:
a table or image wider than the printed text column fails the build (a cut
table), with its caption.

What Chromium does itself: the bookmarks (``generateDocumentOutline`` of
``Page.printToPDF``, from the headings) and the page numbers (the CSS page
margin boxes of book/_static/publish.css, ``@bottom-center``; none on the
cover, ``@page :first``). What it cannot: a contents with page numbers, since
a page is laid out before it is printed. So it is printed twice: the first
print's bookmarks tell on which page each heading landed, the numbers are
written into the contents (whose lines keep their width), and the page is
printed again. Last, pypdf gives the PDF page labels that match the printed
numbers (the cover "Cover", then 2, 3, ...) and its title and authors;
tools/check_pdf.py reads all of it back.
"""

from __future__ import annotations

import base64
import io
import logging
import sys
import time
from pathlib import Path

from pypdf import PdfReader, PdfWriter
from pypdf.generic import NameObject, TextStringObject

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "book" / "_ext"))
import check_book_browser as browser  # noqa: E402  (the server and the driver)
import check_pdf  # noqa: E402  (which documents go to which PDF, and reading a PDF's outline)
import provenance  # noqa: E402  (the cover's metadata, as in the HTML footers)

# Chromium's PDFs declare a trailer /Size smaller than their object count; pypdf reads them all the same and
# would log "Object count ... exceeds defined trailer size" at each of the four reads of a build.
logging.getLogger("pypdf").setLevel(logging.ERROR)

READY_JS = """
const maths = document.querySelectorAll('div.math.notranslate, span.math.notranslate');
const typeset = Array.from(maths).filter(m => m.querySelector('.MathJax, .MathJax_Display, .MathJax_CHTML, .MathJax_SVG'));
const hub = window.MathJax && window.MathJax.Hub;
return {ready: document.readyState === 'complete',
        images: Array.from(document.images).every(i => i.complete && i.naturalWidth > 0),
        maths: maths.length, typeset: typeset.length,
        busy: hub ? (hub.queue.pending > 0 || hub.queue.running > 0) : false};
"""

# Make the page one of the two PDFs (arguments: the documents to keep, the cover's lines, the placeholder
# page number). Returns what it did, for the log and for the checks.
PREPARE_JS = """
const [keep, cover, placeholder] = arguments;
const article = document.querySelector('article.bd-article');
// 1. The documents of the other PDF go (each is a <span id="document-NAME"> and the <section> after it).
const spans = Array.from(article.querySelectorAll('span[id^="document-"]'));
const kept = new Set(keep);
let removed = 0;
for (const span of spans) {
  const name = span.id.slice('document-'.length);
  if (!kept.has(name)) {
    const section = span.nextElementSibling;
    if (section && section.tagName === 'SECTION') section.remove();
    span.remove();
    removed++;
  }
}
// The book's first page (the root document, not a <span id="document-..."> of its own) belongs to the chapters.
const root = article.querySelector(':scope > section');
if (!kept.has('intro')) {
  for (const child of Array.from(root.childNodes)) {
    if (!(child.classList && child.classList.contains('toctree-wrapper'))) child.remove();
  }
} else {
  // Its title is the book's (h1) and its sections h2, like the chapters: one level down, so that in
  // the bookmarks and the contents it is one chapter beside the others, with its sections under it.
  const own = Array.from(root.querySelectorAll('h1, h2, h3, h4, h5')).filter(h => !h.closest('.toctree-wrapper'));
  for (const h of own.reverse()) {
    const lower = document.createElement('h' + (Number(h.tagName[1]) + 1));
    for (const a of h.attributes) lower.setAttribute(a.name, a.value);
    while (h.firstChild) lower.appendChild(h.firstChild);
    h.replaceWith(lower);
  }
}
// The page around the article (header, sidebars, footers) is hidden in print, but Chromium's bookmarks
// would still list its headings (the sidebar's captions): it goes.
for (const e of Array.from(document.querySelectorAll(
    '.bd-header, .bd-sidebar-primary, .bd-sidebar-secondary, .bd-header-article, .bd-footer, .bd-footer-article, '
    + '.bd-footer-content, .prev-next-footer, #pst-skip-link, #pst-back-to-top, .search-button__wrapper, dialog, '
    // The book theme's own print header: the page's title and a contents without page numbers.
    + '#jb-print-docs-body'))) e.remove();
// The parts' captions of the toctree ("The reproduction", ...) are headings to Chromium too; the
// chapters' numbers carry the parts in print.
for (const e of Array.from(article.querySelectorAll('.toctree-wrapper p.caption'))) e.remove();
// 2. No interface in print: the folded code cells' toggles (with the code they fold), every button; other
// folded blocks open.
let toggles = 0;
for (const d of Array.from(article.querySelectorAll('details.hide.above-input, details.hide.below-input'))) {
  d.remove(); toggles++;
}
for (const b of Array.from(document.querySelectorAll('button, .copybtn, .toggle-button'))) b.remove();
for (const d of article.querySelectorAll('details')) d.open = true;
// 3. Links: inside this PDF kept (as a bare fragment), to the local server printed as text, others kept.
const ids = new Set(Array.from(article.querySelectorAll('[id]')).map(e => e.id));
let internal = 0, unwrapped = 0, external = 0;
for (const a of Array.from(article.querySelectorAll('a[href]'))) {
  const url = new URL(a.getAttribute('href'), location.href);
  if (url.origin === location.origin) {
    const id = decodeURIComponent(url.hash.slice(1));
    if (url.pathname === location.pathname && id && ids.has(id)) {
      a.setAttribute('href', '#' + id); internal++;
    } else {
      const span = document.createElement('span');
      span.className = 'pdf-unlinked';
      while (a.firstChild) span.appendChild(a.firstChild);
      a.replaceWith(span); unwrapped++;
    }
  } else if (/^(https?|mailto):$/.test(url.protocol)) {
    external++;
  } else {
    a.replaceWith(...a.childNodes); unwrapped++;
  }
}
// 4. The cover, then the contents: every chapter and its sections (h2 and h3 of what is left), each a
// link to its section and a page number to be filled in after the first print.
const front = document.createElement('div');
front.className = 'pdf-front';
const coverDiv = document.createElement('div');
coverDiv.className = 'pdf-cover';
for (const [cls, text] of cover) {
  const p = document.createElement('p');
  p.className = cls; p.textContent = text;
  coverDiv.appendChild(p);
}
front.appendChild(coverDiv);
const nav = document.createElement('nav');
nav.className = 'pdf-contents';
const head = document.createElement('p');
head.className = 'pdf-contents-title'; head.textContent = 'Contents';
nav.appendChild(head);
const entries = [];
for (const h of article.querySelectorAll('h2, h3')) {
  const section = h.closest('section[id]');
  if (!section) continue;
  const copy = h.cloneNode(true);
  copy.querySelectorAll('.headerlink').forEach(e => e.remove());
  const title = copy.textContent.replace(/\\s+/g, ' ').trim();
  const line = document.createElement('a');
  line.className = 'pdf-contents-entry level-' + h.tagName[1];
  line.setAttribute('href', '#' + section.id);
  const t = document.createElement('span'); t.className = 'pdf-contents-text'; t.textContent = title;
  const n = document.createElement('span'); n.className = 'pdf-page'; n.textContent = placeholder;
  line.appendChild(t); line.appendChild(n);
  nav.appendChild(line);
  entries.push({title: title, level: Number(h.tagName[1])});
}
front.appendChild(nav);
article.insertBefore(front, article.firstChild);
// Without the first page, the first document's own page break follows the contents': one is enough (two
// would leave a blank page between them, around the document's empty <span> anchor).
if (!kept.has('intro')) nav.style.breakAfter = 'auto';
document.title = cover[0][1] + (cover[1] ? ' - ' + cover[1][1] : '');
const headings = Array.from(article.querySelectorAll('h1, h2, h3, h4, h5, h6')).map(h => {
  const copy = h.cloneNode(true);
  copy.querySelectorAll('.headerlink').forEach(e => e.remove());
  return copy.textContent.replace(/\\s+/g, ' ').trim();
});
return {headings: headings, removed: removed, toggles: toggles, internal: internal, unwrapped: unwrapped, external: external,
        entries: entries};
"""

FILL_JS = """
const numbers = arguments[0];
const spans = document.querySelectorAll('nav.pdf-contents .pdf-page');
if (spans.length !== numbers.length) return spans.length;
spans.forEach((s, i) => { s.textContent = numbers[i]; });
return -1;
"""

# Laid out for print: what sticks out of the text column.
OVERFLOW_JS = """
const column = (document.querySelector('article') || document.body).getBoundingClientRect();
const out = [];
for (const t of document.querySelectorAll('article table')) {
  const r = t.getBoundingClientRect();
  if (r.width > column.width + 2 || t.scrollWidth > t.clientWidth + 2) {
    const c = t.querySelector('caption');
    out.push('table ' + JSON.stringify((c ? c.innerText : t.className).slice(0, 70)) + ': ' + Math.round(t.scrollWidth)
             + ' px in a ' + Math.round(column.width) + ' px column');
  }
}
for (const i of document.querySelectorAll('article img')) {
  if (i.getBoundingClientRect().width > column.width + 2) out.push('image ' + i.getAttribute('src'));
}
return out;
"""

TIMEOUT_S = 180
#: Printed in the contents before the first print: as wide as any page number of the book (tabular figures).
PLACEHOLDER = "000"

PARTS = {
    "book.pdf": ("main", "The chapters"),
    "book-appendix.pdf": ("appendix", "Appendix: the API reference and the executed notebooks"),
}


def cover_lines(p: dict, subtitle: str) -> list[tuple[str, str]]:
    """The cover's lines, (CSS class, text), from :func:`provenance.provenance`."""
    return [
        ("pdf-title", p["title"]),
        ("pdf-subtitle", subtitle),
        ("pdf-authors", ", ".join(p["contributors"])),
        ("pdf-version", f"Version {p['version']}, commit {provenance.commit_text(p)} of {p['date']}"),
        ("pdf-licence", p["statement"]),
        ("pdf-made", "Printed from the HTML book by make pdf; the HTML book, this PDF and the replication "
                     "article are built from the same repository and results."),
    ]


def contents_numbers(pdf: bytes, entries: list[dict]) -> list[str]:
    """The page label on which each contents entry's heading landed, from the PDF's bookmarks, in order."""
    reader = PdfReader(io.BytesIO(pdf))
    marks = check_pdf.outline_entries(reader)
    labels = reader.page_labels
    numbers, start = [], 0
    for entry in entries:
        for i in range(start, len(marks)):
            if check_pdf.same_title(marks[i]["title"], entry["title"]):
                numbers.append(labels[marks[i]["page"]] if marks[i]["page"] is not None else "?")
                start = i + 1
                break
        else:
            raise RuntimeError(f"no bookmark for the contents entry {entry['title']!r} (bookmarks from the "
                               f"last match on: {[m['title'] for m in marks[start:start + 5]]})")
    return numbers


def print_pdf(driver) -> bytes:
    printed = driver.execute_cdp_cmd("Page.printToPDF", {
        "printBackground": True, "preferCSSPageSize": True, "displayHeaderFooter": False,
        "generateDocumentOutline": True,
    })
    return base64.b64decode(printed["data"])


def _squeeze(text: str) -> str:
    return "".join(text.split())


def heading_title(bookmark: str, headings: dict[str, str]) -> str:
    """The heading a bookmark's title was taken from.

    Chromium builds a bookmark's title from the heading's laid-out text: the space where a heading
    wraps is lost ("areproduction"), and a heading split by a page break is named twice
    ("DownloadsDownloads"). Matched without spaces (and halved when doubled) to the page's headings.
    """
    key = _squeeze(bookmark)
    half = key[:len(key) // 2]
    if key not in headings and len(key) % 2 == 0 and half * 2 == key:
        key = half
    return headings.get(key, bookmark)


def _fix_outline(writer: PdfWriter, headings: list[str]) -> None:
    by_key = {_squeeze(h): h for h in headings}
    outlines = writer._root_object.get("/Outlines")
    stack = [outlines.get_object().get("/First")] if outlines is not None else []
    while stack:
        ref = stack.pop()
        if ref is None:
            continue
        item = ref.get_object()
        item[NameObject("/Title")] = TextStringObject(heading_title(str(item.get("/Title", "")), by_key))
        stack += [item.get("/Next"), item.get("/First")]


def finish(pdf: bytes, p: dict, subtitle: str, headings: list[str]) -> bytes:
    """The bookmarks named as their headings, page labels as printed (the cover "Cover", then the physical
    page numbers) and the document's metadata."""
    writer = PdfWriter(clone_from=PdfReader(io.BytesIO(pdf)))
    _fix_outline(writer, headings)
    pages = len(writer.pages)
    writer.set_page_label(0, 0, prefix="Cover")
    if pages > 1:
        writer.set_page_label(1, pages - 1, style="/D", start=2)
    writer.add_metadata({"/Title": f"{p['title']}: {subtitle}", "/Author": ", ".join(p["contributors"]),
                         "/Subject": f"Version {p['version']}, commit {provenance.commit_text(p)} of {p['date']}. "
                                     f"{p['statement']}"})
    out = io.BytesIO()
    writer.write(out)
    return out.getvalue()


def load(driver, url: str) -> dict:
    driver.get(url)
    deadline = time.monotonic() + TIMEOUT_S
    while True:
        state = driver.execute_script(READY_JS)
        if (state["ready"] and state["images"] and not state["busy"] and state["typeset"] >= state["maths"]) \
                or time.monotonic() > deadline:
            return state
        time.sleep(0.5)


def make(driver, url: str, kind: str, subtitle: str, p: dict) -> tuple[bytes, dict]:
    state = load(driver, url)
    if state["typeset"] < state["maths"] or not state["images"]:
        raise RuntimeError(f"page not ready after {TIMEOUT_S} s: {state}")
    done = driver.execute_script(PREPARE_JS, check_pdf.documents(kind), cover_lines(p, subtitle), PLACEHOLDER)
    # A4 less the margins of @page, at 96 px per inch: lay the page out as it will print.
    driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    driver.set_window_size(int((210 - 24) / 25.4 * 96) + 16, 1200)
    time.sleep(1.0)
    overflow = driver.execute_script(OVERFLOW_JS)
    if overflow:
        raise RuntimeError("wider than the printed page (cut in the PDF):\n  " + "\n  ".join(overflow))
    first = finish(print_pdf(driver), p, subtitle, done["headings"])
    numbers = contents_numbers(first, done["entries"])
    if any(len(n) > len(PLACEHOLDER) for n in numbers):
        raise RuntimeError(f"a page number wider than the placeholder {PLACEHOLDER!r}: {max(numbers, key=len)}")
    left = driver.execute_script(FILL_JS, numbers)
    if left != -1:
        raise RuntimeError(f"the contents has {left} page numbers for {len(numbers)} entries")
    second = finish(print_pdf(driver), p, subtitle, done["headings"])
    if contents_numbers(second, done["entries"]) != numbers:
        raise RuntimeError("the second print moved the headings: the contents' page numbers would be wrong")
    done["maths"] = state["maths"]
    return second, done


def print_page(site: str, pdf: str) -> int:
    """Print the one page of ``site`` as it is to ``pdf`` (the article, tools/make_article.py: its cover is its own)."""
    root = Path(site).resolve()
    pages = [p for p in root.glob("*.html") if p.name != "index.html"]
    if len(pages) != 1:
        print(f"error: expected one page in {root}, found {[p.name for p in pages]}", file=sys.stderr)
        return 2
    server, base_url = browser._serve(root)
    driver = browser._driver()
    try:
        state = load(driver, base_url + pages[0].name)
        if state["typeset"] < state["maths"] or not state["images"]:
            print(f"error: page not ready after {TIMEOUT_S} s: {state}", file=sys.stderr)
            return 1
        driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
        driver.set_window_size(int((210 - 24) / 25.4 * 96) + 16, 1200)
        time.sleep(1.0)
        overflow = driver.execute_script(OVERFLOW_JS)
        if overflow:
            print("error: wider than the printed page (cut in the PDF):\n  " + "\n  ".join(overflow), file=sys.stderr)
            return 1
        data = print_pdf(driver)
    finally:
        driver.quit()
        server.shutdown()
    out = Path(pdf)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp.pdf")
    tmp.write_bytes(data)
    tmp.replace(out)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB, {state['maths']} equations typeset)")
    return 0


def main(site: str, outdir: str) -> int:
    root = Path(site).resolve()
    pages = [p for p in root.glob("*.html") if p.name != "index.html"]
    if len(pages) != 1:
        print(f"error: expected the one page of a singlehtml build in {root}, found {[p.name for p in pages]}",
              file=sys.stderr)
        return 2
    p = provenance.provenance()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    server, base_url = browser._serve(root)
    driver = browser._driver()
    try:
        for name, (kind, subtitle) in PARTS.items():
            try:
                pdf, done = make(driver, base_url + pages[0].name, kind, subtitle, p)
            except RuntimeError as exc:
                print(f"error: {name}: {exc}", file=sys.stderr)
                return 1
            tmp = out / (name + ".tmp")
            tmp.write_bytes(pdf)
            tmp.replace(out / name)
            print(f"wrote {out / name} ({len(pdf) / 1e6:.1f} MB, {len(done['entries'])} contents entries, "
                  f"{done['maths']} equations typeset; {done['toggles']} code toggles removed; links: "
                  f"{done['internal']} inside the PDF, {done['external']} to other sites, "
                  f"{done['unwrapped']} printed as text)")
    finally:
        driver.quit()
        server.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(*(sys.argv[1:] or ["book/_build/singlehtml", "book/_build/pdf"])))
