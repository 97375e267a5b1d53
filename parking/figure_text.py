"""What a saved figure records of its text, so that the book can check that the text is legible.

The book shows figures at the width of its page; how large their text comes out on the screen
depends on the figure's size, its resolution and its font sizes. Every figure the notebooks save
records the size of its smallest text and its resolution
(:func:`parking.io.save_figure` in a PNG's text chunk,
:func:`parking.plotting.animate_run` in a GIF's comment), and ``tools/check_book_browser.py``
computes from them how many pixels that text takes where the page shows the image.
Not a figure of the paper: it serves the book's presentation only.
"""

from __future__ import annotations

import json

#: The PNG text key (and GIF comment) under which a saved figure records the size of its smallest
#: text, so that the book's browser check (tools/check_book_browser.py) can tell how large that text is shown.
FIGURE_TEXT_KEY = "parking-figure-text"


def smallest_font_pt(fig) -> float:
    """The size (pt) of the smallest visible, non-empty text in a matplotlib figure (tick labels included).

    The figure is drawn first, so that the tick labels exist. A figure with no text gives 0.
    """
    from matplotlib.text import Text

    fig.draw_without_rendering()
    sizes = [t.get_fontsize() for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())]
    return float(min(sizes)) if sizes else 0.0


def figure_text_record(fig, dpi: float) -> str:
    """What a saved figure records of its text: ``{"smallest_font_pt": ..., "dpi": ...}`` as JSON."""
    return json.dumps({"smallest_font_pt": round(smallest_font_pt(fig), 2), "dpi": float(dpi)})
