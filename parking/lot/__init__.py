"""The lot as data (Section 3.1 and Figure 1 of the paper): everything else is derived from it.

:mod:`~parking.lot.model` holds the lot (walls, slots, entrance, camera) read
from a TOML file checked against :mod:`~parking.lot.schema`;
:mod:`~parking.lot.generate` makes new lots from a few numbers;
:mod:`~parking.lot.topview` renders the top-view image the paper's planner
sees and thresholds it; :mod:`~parking.lot.gridmap` is the occupancy grid
with the Eq. 8-9 pixel-metre transforms.
"""

from parking.lot.generate import generate_lot
from parking.lot.gridmap import GridMap
from parking.lot.model import WAYS, Lot, Pose, Slot, load_lot
from parking.lot.topview import read_image, render_topview, threshold, write_image

__all__ = ["GridMap", "Lot", "Pose", "Slot", "WAYS", "generate_lot", "load_lot", "read_image", "render_topview",
           "threshold", "write_image"]
