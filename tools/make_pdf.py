"""Print the single-page build of the book to one PDF with Debian's headless Chromium.

    python tools/make_pdf.py book/_build/singlehtml book/_build/pdf/book.pdf

The page is served from a local HTTP server (as tools/check_book_browser.py
does), so MathJax runs; the PDF is written once every image has loaded and
every equation is typeset. The print rules are in book/_static/publish.css
(``@media print``). Before printing, the page is laid out as for print and
checked: a table or image wider than the printed text column fails the build
(a cut table), with its caption.
"""

from __future__ import annotations

import base64
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_book_browser as browser  # noqa: E402  (the server and the driver)

READY_JS = """
const maths = document.querySelectorAll('div.math.notranslate, span.math.notranslate');
const typeset = Array.from(maths).filter(m => m.querySelector('.MathJax, .MathJax_Display, .MathJax_CHTML, .MathJax_SVG'));
const hub = window.MathJax && window.MathJax.Hub;
return {ready: document.readyState === 'complete',
        images: Array.from(document.images).every(i => i.complete && i.naturalWidth > 0),
        maths: maths.length, typeset: typeset.length,
        busy: hub ? (hub.queue.pending > 0 || hub.queue.running > 0) : false};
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


def main(site: str, pdf: str) -> int:
    root = Path(site).resolve()
    pages = [p for p in root.glob("*.html") if p.name != "index.html"]
    if len(pages) != 1:
        print(f"error: expected the one page of a singlehtml build in {root}, found {[p.name for p in pages]}",
              file=sys.stderr)
        return 2
    server, base_url = browser._serve(root)
    driver = browser._driver()
    try:
        driver.get(base_url + pages[0].name)
        deadline = time.monotonic() + TIMEOUT_S
        while True:
            state = driver.execute_script(READY_JS)
            if (state["ready"] and state["images"] and not state["busy"] and state["typeset"] >= state["maths"]) \
                    or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        if state["typeset"] < state["maths"] or not state["images"]:
            print(f"error: page not ready after {TIMEOUT_S} s: {state}", file=sys.stderr)
            return 1
        # A4 less the margins of @page, at 96 px per inch: lay the page out as it will print.
        driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
        driver.set_window_size(int((210 - 24) / 25.4 * 96) + 16, 1200)
        time.sleep(1.0)
        overflow = driver.execute_script(OVERFLOW_JS)
        if overflow:
            print("error: wider than the printed page (cut in the PDF):\n  " + "\n  ".join(overflow), file=sys.stderr)
            return 1
        printed = driver.execute_cdp_cmd("Page.printToPDF", {
            "printBackground": True, "preferCSSPageSize": True, "displayHeaderFooter": False,
        })
    finally:
        driver.quit()
        server.shutdown()
    out = Path(pdf)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp.pdf")
    tmp.write_bytes(base64.b64decode(printed["data"]))
    tmp.replace(out)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB, {state['maths']} equations typeset)")
    return 0


if __name__ == "__main__":
    sys.exit(main(*(sys.argv[1:] or ["book/_build/singlehtml", "book/_build/pdf/book.pdf"])))
