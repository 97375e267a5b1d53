"""Put what the book needs into book/ before Sphinx runs.

First the workflow's results (parking.workflow.publish): the tables, figures and
executed notebooks of the runs that workflow/Snakefile last completed go to
data/results, book/generated and book/notebooks (the book's last part), and
whatever else is there (a removed run's, a temporary file) is removed.

MathJax comes from the pinned jupyter-server-mathjax wheel (MathJax 2.7), so the
rendered book typesets its equations without reaching a CDN. It goes to
book/_extra (copied to the site root by html_extra_path), not book/_static:
Jupyter Book adds every .js file under _static to every page. Last, it fails
early, with a message, when a figure the chapters refer to has not been made.
"""

import re
import shutil
import sys
from pathlib import Path

import jupyter_server_mathjax

from parking.workflow import publish

BOOK = Path(__file__).resolve().parent.parent / "book"


def copy_mathjax() -> None:
    src = Path(jupyter_server_mathjax.__file__).parent / "static"
    dst = BOOK / "_extra" / "mathjax"
    if not (dst / "MathJax.js").is_file():
        shutil.rmtree(dst, ignore_errors=True)
        shutil.copytree(src, dst)


def check_generated() -> None:
    missing = []
    for page in BOOK.glob("*.md"):
        for ref in re.findall(r"(generated/[\w./-]+)", page.read_text(encoding="utf-8")):
            if not (BOOK / ref).is_file():
                missing.append(f"{page.name}: {ref}")
    if missing:
        sys.exit("the book refers to generated files that do not exist (run `make experiments`):\n  " + "\n  ".join(missing))


def publish_results() -> None:
    try:
        counts = publish.publish()
    except publish.PublishError as exc:
        sys.exit(f"error: {exc}")
    print(f"published {counts['files']} files ({counts['copied']} copied, {counts['removed']} removed)")


if __name__ == "__main__":
    publish_results()
    copy_mathjax()
    check_generated()
