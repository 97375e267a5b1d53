"""Command line: ``python -m parking <command>``.

    python -m parking lot [--lot paper] [--occupied 2 3 4] [--out top.png] [--grid grid.png]
        load and validate a lot, list its slots, optionally write its top view
        and its (inflated) occupancy grid as PNG files.

    python -m parking plan --slot 8 [--heuristic diagonal] [--connectivity 8]
                           [--algorithm astar|jps] [--smooth] [--csv path.csv]
        plan from the lot's entrance to a slot's approach point on the inflated
        grid and report the path's length, the nodes expanded and the time.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from . import __version__
from .astar import heuristic_names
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


def _plan(args) -> int:
    lot = load_lot(args.lot)
    slot = lot.slot(args.slot) if args.slot in {s.number for s in lot.slots} else None
    if slot is None:
        raise ValueError(f"--slot {args.slot}: lot {lot.name!r} has slots 1 to {len(lot.slots)}")
    grid = threshold(render_topview(lot, occupied=args.occupied))
    cspace = grid.inflate(PlannerConfig().inflation_radius_m(Pioneer3DX()))
    start, goal = lot.start_pose.as_tuple(), slot.approach.as_tuple()
    def run():
        return cspace.plan(start, goal, heuristic=args.heuristic, connectivity=args.connectivity,
                           algorithm=args.algorithm, smooth=args.smooth)

    run()  # the first call loads (or compiles) the numba kernels; time the second
    t0 = time.perf_counter()
    route = run()
    elapsed_ms = (time.perf_counter() - t0) * 1e3
    if not route.found:
        print(f"slot {slot.number}: no path from the entrance on the inflated grid")
        return 1
    print(f"slot {slot.number} ({slot.kind}): {route.length_m:.3f} m, {len(route.path_m)} cells, "
          f"{route.cells.expanded} expanded, {elapsed_ms:.2f} ms ({args.algorithm}, {args.heuristic}, "
          f"{args.connectivity}-connected{', smoothed' if args.smooth else ''})")
    if args.csv:
        points = route.smoothed_m if args.smooth else route.path_m
        np.savetxt(args.csv, points, delimiter=",", header="x_m,y_m", comments="", fmt="%.6f")
        print(f"path -> {args.csv}")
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
    q = sub.add_parser("plan", help="plan from the entrance to a slot")
    q.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    q.add_argument("--slot", type=int, required=True, help="slot number")
    q.add_argument("--occupied", type=int, nargs="*", default=[], help="slot numbers holding a parked car")
    q.add_argument("--heuristic", default="diagonal", choices=heuristic_names)
    q.add_argument("--connectivity", type=int, default=8, choices=(4, 8))
    q.add_argument("--algorithm", default="astar", choices=("astar", "jps"))
    q.add_argument("--smooth", action="store_true", help="smooth the path (Eq. 6-7), keeping it off obstacles")
    q.add_argument("--csv", help="write the path's (x, y) metres here")
    q.set_defaults(run=_plan)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (LotError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
