"""Check the PDF of the book (make pdf): every page renders and is not blank, and nothing is missing.

    python tools/check_pdf.py book/_build/pdf/book.pdf

With Debian's poppler-utils (pdfinfo, pdftoppm, pdftotext): the page count
is above ``MIN_PAGES``; every page renders (pdftoppm, at a low resolution)
and has ink on it; the text holds the title of every page of the book's table
of contents (the first heading of each file of book/_toc.yml) and "Table 1".
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml
from PIL import Image, ImageStat

BOOK = Path(__file__).resolve().parent.parent / "book"
MIN_PAGES = 100
# A page whose grey levels vary less than this is empty paper.
MIN_INK_STDDEV = 1.0


def toc_titles() -> list[str]:
    toc = yaml.safe_load((BOOK / "_toc.yml").read_text(encoding="utf-8"))
    files = [toc["root"]] + [c["file"] for part in toc.get("parts", []) for c in part.get("chapters", []) if "file" in c]
    titles = []
    for name in files:
        page = BOOK / f"{name}.md"
        m = re.search(r"^# (.+)$", page.read_text(encoding="utf-8"), re.M) if page.is_file() else None
        if m:
            titles.append(m.group(1).replace("`", "").strip())
    return titles


def _normal(text: str) -> str:
    return re.sub(r"\s+", " ", text.replace("\u2019", "'").replace("\u2018", "'")).strip()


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


def main(pdf: str) -> int:
    path = Path(pdf)
    if not path.is_file():
        print(f"error: no PDF at {path} (make pdf)", file=sys.stderr)
        return 2
    pages = page_count(path)
    problems = []
    if pages <= MIN_PAGES:
        problems.append(f"{pages} pages, expected more than {MIN_PAGES}")
    problems += page_problems(path, pages)
    text = _normal(subprocess.run(["pdftotext", str(path), "-"], check=True, capture_output=True, text=True).stdout)
    for title in toc_titles() + ["Table 1"]:
        if _normal(title) not in text:
            problems.append(f"the text does not contain {title!r}")
    if problems:
        print(f"{path}: problems:\n  " + "\n  ".join(problems), file=sys.stderr)
        return 1
    print(f"{path}: {pages} pages, every page renders and has ink, the {len(toc_titles())} page titles and "
          f"'Table 1' are in its text")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "book/_build/pdf/book.pdf"))
