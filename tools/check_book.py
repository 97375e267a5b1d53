"""Check a built book: every page loads its scripts, styles and images locally.

Fails when an HTML page refers to a resource on another host (a CDN) or to a
local file that is not there. Links (<a href>) to other sites are allowed: a
reader may follow them, the page does not need them to render.
"""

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
    if problems:
        sys.exit("book check failed:\n  " + "\n  ".join(problems))
    print(f"book check: {len(pages)} pages, every script, style and image is local and present")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "book/_build/html")
