"""Figures for the notebooks and the book: each ``draw_*`` takes an optional
matplotlib axis, draws on it and returns it; nothing here calls ``plt.show``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # headless: figures are saved, never shown
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .gridmap import GridMap  # noqa: E402
from .scene import Lot  # noqa: E402
from .topview import camera_scale  # noqa: E402


def _axis(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    return ax


def draw_topview(image: np.ndarray, lot: Lot | None = None, grid: GridMap | None = None, ax=None,
                 numbers: bool = True, title: str | None = None):
    """The top-view image, with slot numbers and the start pose when ``lot`` is given.

    ``grid`` supplies the image's pixel transform (defaults to the paper's).
    """
    ax = _axis(ax)
    ax.imshow(image, interpolation="nearest")
    if lot is not None:
        frame = grid if grid is not None else GridMap(
            np.zeros((1, 1)), camera_scale(lot, image.shape[1])[1], lot.camera.offset_m)
        if numbers:
            for slot in lot.slots:
                r, c = frame.to_pixel(slot.centre_m)
                ax.text(c, r, str(slot.number), ha="center", va="center", fontsize=9, weight="bold",
                        color="black", bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
        s = lot.start_pose
        r, c = frame.to_pixel((s.x_m, s.y_m))
        length_px = 0.3 / frame.m_per_px
        ax.annotate("", xy=(c + length_px * np.cos(s.heading_rad), r - length_px * np.sin(s.heading_rad)),
                    xytext=(c, r), arrowprops=dict(arrowstyle="->", color="black", lw=2))
        ax.text(c, r + 0.25 / frame.m_per_px, "start", ha="center", fontsize=8)
    _pixel_axes(ax, title)
    return ax


def draw_grid(grid: GridMap, ax=None, title: str | None = None, base: GridMap | None = None):
    """An occupancy grid: obstacles black, free white; cells that ``base`` leaves
    free but ``grid`` blocks (the inflation) in grey."""
    ax = _axis(ax)
    shown = np.where(grid.occupancy > 0, 0.0, 1.0)
    if base is not None:
        shown[(grid.occupancy > 0) & (base.occupancy == 0)] = 0.6
    ax.imshow(shown, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    _pixel_axes(ax, title)
    return ax


def _pixel_axes(ax, title):
    ax.set_xlabel("column (px)")
    ax.set_ylabel("row (px)")
    if title:
        ax.set_title(title)


def save(fig, path) -> None:
    """Save a figure as PNG at a fixed size and DPI, so reruns give the same file size."""
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
