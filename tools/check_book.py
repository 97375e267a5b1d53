"""Check a built book: every page loads its scripts, styles and images locally, and reads well.

Fails when an HTML page refers to a resource on another host (a CDN) or to a
local file that is not there. Links (<a href>) to other sites are allowed: a
reader may follow them, the page does not need them to render. Also fails

* on an image whose alt text is empty or is a file name (``alt_problems``);
* on an executed notebook page (``notebooks/``) with a code cell that is not
  folded, a pandas table cut with "..." or "…", an absolute path under /tmp, or
  a number printed with 12 or more decimals (``notebook_page_problems``);
* on a chapter that names a notebook (``experiments/NN_name.ipynb``) without
  linking its executed page and offering the ``.ipynb`` for download
  (``download_problems``; book/_ext/downloads.py writes both);
* when the notebooks do not follow the chapters: read in the table of
  contents' order, the chapters must name the notebooks of experiments/ in the
  order of their numbers, each notebook in one chapter (``order_problems``);
* on words that only make sense to the project's own contributors, such as
  "issue 14", "an earlier version of this chapter" or "this session", in the
  text a reader sees (``history_problems``): what changed and why belongs in
  CHANGELOG.md, which the book links.
"""

import importlib.util
import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class _Resources(HTMLParser):
    def __init__(self):
        super().__init__()
        self.urls = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "img", "iframe", "source") and a.get("src"):
            self.urls.append(a["src"])
        if tag == "link" and a.get("href") and (a.get("rel") or "") in ("stylesheet", "preload", "icon"):
            self.urls.append(a["href"])


class _Page(HTMLParser):
    """The images (src, alt), the code cells and the text of a page's cell outputs."""

    def __init__(self):
        super().__init__()
        self.images, self.cells, self.cut_cells, self.output_text = [], [], 0, []
        self._stack = []  # (tag, classes) of the open elements
        self._cell_text = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = set((a.get("class") or "").split())
        if tag == "img":
            self.images.append((a.get("src") or "", a.get("alt")))
            return
        if tag in ("br", "hr", "meta", "link", "input", "col", "source", "wbr"):
            return
        if tag == "div" and "cell" in classes:
            self.cells.append(classes)
        if tag in ("td", "th") and self._in_output():
            self._cell_text = []
        self._stack.append((tag, classes))

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell_text is not None:
            if "".join(self._cell_text).strip() in ("...", "\u2026"):
                self.cut_cells += 1
            self._cell_text = None
        for k in range(len(self._stack) - 1, -1, -1):
            if self._stack[k][0] == tag:
                del self._stack[k:]
                break

    def handle_data(self, data):
        if self._cell_text is not None:
            self._cell_text.append(data)
        if self._in_output():
            self.output_text.append(data)

    def _in_output(self):
        return any("cell_output" in classes for _, classes in self._stack)


# A file name or path as alt text: what Sphinx writes when a figure has no :alt:.
FILE_NAME_ALT = re.compile(r"^\S*\.(png|gif|svg|jpe?g|pdf|webp)$|^\S*/\S*$|_images/", re.IGNORECASE)
# Pandas' text repr of a cut frame: a row of "..." only, or its "[N rows x M columns]" footer.
CUT_TEXT = re.compile(r"^\s*(\.\.\.|\u2026)(\s+(\.\.\.|\u2026))+\s*$|^\[\d+ rows x \d+ columns\]$", re.MULTILINE)
LONG_DECIMALS = re.compile(r"(?<![\w.])-?\d+\.\d{12,}")


def alt_problems(images) -> list[str]:
    """Images ((src, alt) pairs) whose alt text is missing, empty or a file name rather than a description."""
    problems = []
    for src, alt in images:
        text = (alt or "").strip()
        name = Path(urlsplit(src).path).name
        if not text:
            problems.append(f"image {src!r} has no alt text")
        elif FILE_NAME_ALT.search(text) or text == name or text == Path(name).stem:
            problems.append(f"image {src!r} has a file name for its alt text ({text!r}), not a description")
    return problems


def notebook_page_problems(page) -> list[str]:
    """What a reader should not meet on an executed notebook's page (a parsed ``_Page``)."""
    problems = []
    unfolded = sum(1 for classes in page.cells if not {"tag_hide-input", "tag_remove-input", "tag_remove-cell"} & classes)
    if unfolded:
        problems.append(f"{unfolded} code cell(s) not folded (no hide-input tag)")
    text = "".join(page.output_text)
    cut = page.cut_cells + len(CUT_TEXT.findall(text))
    if cut:
        problems.append(f"{cut} cut table(s) in the output: a pandas frame shown with '...' instead of in full")
    for path in sorted(set(re.findall(r"/tmp/[^\s'\"<>]*", text)))[:3]:
        problems.append(f"an absolute build path is printed: {path}")
    for number in sorted(set(LONG_DECIMALS.findall(text)))[:3]:
        problems.append(f"a number is printed with floating-point noise: {number}")
    return problems


# Words that tell the project's history rather than the reproduction: the book says what is, CHANGELOG.md
# what changed. Case-insensitive, on whole words.
CONTRIBUTOR_WORDS = re.compile("|".join(rf"\b(?:{w})\b" for w in (
    r"issues? #?\d+", r"(?:the|this|our|project['’]s) issue['’]s", r"the issue (?:asked|asks|measured|quotes?)",
    r"pull requests?", r"PR #?\d+",
    r"this session", r"(?:an? |the )?(?:earlier|previous|older|former) (?:versions?|readings?|code|runs?|commits?)",
    r"once read", r"what changed", r"until (?:the|this) (?:change|commit|planner had)",
    r"before (?:these|the|this) (?:changes?|commit|study|study layer|speed-up)", r"now uses",
)), re.IGNORECASE)
# What is not the page's text: code (notebook cells' inputs and printed outputs included) and the site's
# furniture (navigation, footers).
_NOT_TEXT = re.compile(r"<(script|style|pre|nav|footer|header)\b.*?</\1>", re.S | re.IGNORECASE)


def page_text(html: str) -> str:
    """The text a reader sees in a page's article: no markup, code, navigation or footers."""
    main = re.search(r"<article\b.*</article>", html, re.S)
    text = _NOT_TEXT.sub(" ", main.group(0) if main else html)
    text = re.sub(r"<[^>]+>", " ", text)
    from html import unescape
    return re.sub(r"\s+", " ", unescape(text))


def history_problems(text: str) -> list[str]:
    """Phrases of ``text`` that speak of the project's history or its contributors' work, with their context."""
    problems = []
    for m in CONTRIBUTOR_WORDS.finditer(text):
        context = text[max(0, m.start() - 40):m.end() + 40].strip()
        problems.append(f"project history in the text ({m.group(0)!r}: \"...{context}...\"); "
                        f"say what is, and put what changed in CHANGELOG.md")
    return problems


NOTEBOOK_MENTION = re.compile(r"experiments/(\d\d_\w+)\.ipynb")
EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"
_spec = importlib.util.spec_from_file_location("downloads", EXPERIMENTS.parent / "book" / "_ext" / "downloads.py")
_downloads = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_downloads)
#: The pages that are not chapters, which book/_ext/downloads.py gives no Downloads section.
NOT_CHAPTERS = _downloads.NOT_CHAPTERS


def download_problems(html: str) -> list[str]:
    """A chapter's notebooks that it names but does not link (executed page) or offer (.ipynb download).

    A name inside a literal block (``<pre>``: a command to type, a page to write) is not the chapter
    naming its notebook, as book/_ext/downloads.py does not link it either.
    """
    problems = []
    hrefs = re.findall(r'<a [^>]*href="([^"]+)"', html)
    prose = re.sub(r"<pre\b.*?</pre>", "", html, flags=re.S)
    for stem in sorted(set(NOTEBOOK_MENTION.findall(prose))):
        if not (EXPERIMENTS / f"{stem}.ipynb").is_file():
            continue  # an example name, such as the new-notebook page's
        if not any(re.search(rf"(^|/)notebooks/{stem}\w*\.html", h) for h in hrefs):
            problems.append(f"names experiments/{stem}.ipynb but does not link its executed page")
        if not any(re.search(rf"_downloads/\w+/{stem}\.ipynb$", h) for h in hrefs):
            problems.append(f"names experiments/{stem}.ipynb but does not offer it for download")
    return problems


def order_problems(book: Path) -> list[str]:
    """Where the notebooks' numbers do not follow the chapters' order (book/_toc.yml, then each chapter's text)."""
    import yaml

    toc = yaml.safe_load((book / "_toc.yml").read_text(encoding="utf-8"))
    chapters = [c["file"] for part in toc.get("parts", []) for c in part.get("chapters", []) if "file" in c]
    seen, problems = {}, []
    for chapter in chapters:
        source = book / f"{chapter}.md"
        if not source.is_file():
            continue
        # Outside literal blocks, as downloads.py reads a chapter: the own-experiment page's commands name
        # its example notebook, which a reader who follows them creates, without that page being its chapter.
        text = "".join(line for line, literal in _downloads.myst_blocks.literal_flags(
            source.read_text(encoding="utf-8"), keepends=True) if not literal)
        for stem in sorted(set(NOTEBOOK_MENTION.findall(text))):
            if (EXPERIMENTS / f"{stem}.ipynb").is_file():
                seen.setdefault(stem, []).append(chapter)
    order = [stem for chapter in chapters for stem in sorted(s for s, where in seen.items() if where[0] == chapter)]
    if order != sorted(order):
        problems.append("the notebooks' numbers do not follow the chapters: in chapter order they are " + ", ".join(order))
    for stem, where in sorted(seen.items()):
        if len(where) > 1:
            problems.append(f"experiments/{stem}.ipynb is named by {len(where)} chapters ({', '.join(where)}); one is its own")
    for path in sorted(EXPERIMENTS.glob("[0-9][0-9]_*.ipynb")):
        if path.stem not in seen:
            problems.append(f"experiments/{path.name} is named by no chapter")
    return problems


def page_problems(root: Path, page: Path) -> list[str]:
    """The reading checks of one built page: alt texts everywhere, and the notebook checks in notebooks/."""
    html = page.read_text(encoding="utf-8")
    parsed = _Page()
    parsed.feed(html)
    problems = alt_problems(parsed.images)
    rel = page.relative_to(root)
    # The API reference is the package's docstrings, which speak to the code's contributors as well.
    if rel.stem not in {"search", "genindex", "py-modindex", "api"}:
        problems += history_problems(page_text(html))
    if rel.parts[0] == "notebooks":
        problems += notebook_page_problems(parsed)
    elif len(rel.parts) == 1 and rel.stem not in {"search", "genindex", "py-modindex", "index"} | NOT_CHAPTERS:
        problems += download_problems(html)
    return [f"{page.relative_to(root)}: {p}" for p in problems]


def main(root: str) -> None:
    root = Path(root)
    pages = sorted(p for p in root.rglob("*.html") if "_static" not in p.relative_to(root).parts)
    if not pages:
        sys.exit(f"no HTML pages under {root}")
    problems = []
    for page in pages:
        parser = _Resources()
        parser.feed(page.read_text(encoding="utf-8"))
        for url in parser.urls:
            parts = urlsplit(url)
            if parts.scheme or parts.netloc:
                if parts.scheme != "data":
                    problems.append(f"{page.relative_to(root)}: external resource {url}")
                continue
            target = (page.parent / unquote(parts.path)).resolve()
            if not target.exists():
                problems.append(f"{page.relative_to(root)}: missing local resource {url}")
        problems += page_problems(root, page)
    problems += order_problems(EXPERIMENTS.parent / "book")
    if problems:
        sys.exit("book check failed:\n  " + "\n  ".join(problems))
    print(f"book check: {len(pages)} pages, every script, style and image is local and present, every image has "
          f"a description, the notebook pages are folded, uncut, free of build paths and float noise, and every chapter "
          f"links the notebooks it names and offers them for download, in the order of their numbers, and no page "
          f"tells the project's history")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "book/_build/html")
