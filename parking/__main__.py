"""Command line: ``python -m parking <command>``.

    python -m parking lot [--lot paper] [--occupied 2 3 4] [--out top.png] [--grid grid.png]
        load and validate a lot, list its slots, optionally write its top view
        and its (inflated) occupancy grid as PNG files.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import __version__
from .config import Pioneer3DX, PlannerConfig
from .scene import LotError, load_lot
from .topview import render_topview, threshold, write_image


def _lot(args) -> int:
    lot = load_lot(args.lot)
    image = render_topview(lot, occupied=args.occupied, resolution_px=args.resolution)
    print(f"{lot.name}: {len(lot.slots)} slots ({lot.source})")
    for s in lot.slots:
        print(f"  slot {s.number:2d}  {s.kind:13s}  {', '.join(s.ways_of_parking):17s}  "
              f"approach ({s.approach.x_m:+.3f}, {s.approach.y_m:+.3f}) m")
    if args.out:
        print(f"top view -> {write_image(args.out, image)}")
    if args.grid:
        grid = threshold(image)
        if args.inflate:
            grid = grid.inflate(PlannerConfig().inflation_radius_m(Pioneer3DX()))
        picture = np.repeat((255 * (1 - grid.occupancy))[:, :, None], 3, axis=2).astype(np.uint8)
        print(f"grid ({grid.occupancy.mean():.1%} obstacle) -> {write_image(args.grid, picture)}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("lot", help="load a lot, list its slots, draw it")
    p.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    p.add_argument("--occupied", type=int, nargs="*", default=[], help="slot numbers holding a parked car")
    p.add_argument("--resolution", type=int, default=None, help="image size in px (default: the lot's camera)")
    p.add_argument("--out", help="write the top-view image here (PNG)")
    p.add_argument("--grid", help="write the occupancy grid here (PNG, obstacles black)")
    p.add_argument("--inflate", action="store_true", help="inflate the grid by the robot's radius first")
    p.set_defaults(run=_lot)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (LotError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
