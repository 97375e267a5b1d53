"""Command line: ``python -m parking <command>``.

    python -m parking lot [--lot paper] [--occupied 2 3 4] [--out top.png] [--grid grid.png]
        load and validate a lot, list its slots, optionally write its top view
        and its (inflated) occupancy grid as PNG files.

    python -m parking plan --slot 8 [--way parallel] [--heuristic diagonal] [--connectivity 8]
                           [--algorithm astar|jps|jps_plus] [--smooth] [--csv path.csv]
        plan from the lot's entrance to where the slot's manoeuvre begins, in
        configuration space, and report the path's length, the nodes expanded
        and the time.

    python -m parking generate-lot --seed 3 --out lot.toml [--size 7] [--slots 18] [--islands 1]
                                   [--resolution 664] [--entrance west]
        generate a lot of the paper's kind (parking.lotgen), check it as any
        lot is checked, and write it as a lot file.

    python -m parking park --slot 6 --way parallel [--occupied 5,7] [--json]
    python -m parking scenario --free 1,5,10 [--way backward] [--json]
        park once, or let the mission choose the slot, in the physics world.

    python -m parking tpcap data/benchmarks/tpcap/Case1.csv [--json]
        plan a TPCAP benchmark case with Hybrid A* (car-like, Reeds-Shepp).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from . import __version__
from .config import ALGORITHMS, HEURISTICS, ManoeuvreConfig, MissionConfig, PlannerConfig
from .planner import cspace, plan_route, route_goal, warm_kernels
from .scene import WAYS, LotError, load_lot
from .topview import render_topview, threshold, write_image


class _DeprecatedAlias(argparse.Action):
    """An old flag that still works, with a note on stderr naming the new one."""

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"note: {option_string} is deprecated; use {self.metavar}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def _lot(args) -> int:
    if args.resolution is not None and not 8 <= args.resolution <= MAX_RESOLUTION_PX:
        raise ValueError(f"--resolution must be between 8 and {MAX_RESOLUTION_PX} px; got {args.resolution}")
    lot = load_lot(args.lot)
    image = render_topview(lot, occupied=_flat(args.occupied), resolution_px=args.resolution)
    print(f"{lot.name}: {len(lot.slots)} slots ({lot.source})")
    for s in lot.slots:
        print(f"  slot {s.number:2d}  {s.kind:13s}  {', '.join(s.ways_of_parking):17s}  "
              f"approach ({s.approach.x_m:+.3f}, {s.approach.y_m:+.3f}) m")
    if args.out:
        print(f"top view -> {write_image(args.out, image)}")
    if args.grid:
        grid = threshold(image, camera=lot.camera)
        if args.inflate:
            config = MissionConfig()
            grid = grid.inflate(config.planner.inflation_radius_m(config.robot))
        picture = np.repeat((255 * (1 - grid.occupancy))[:, :, None], 3, axis=2).astype(np.uint8)
        print(f"grid ({grid.occupancy.mean():.1%} obstacle) -> {write_image(args.grid, picture)}")
    return 0


def _plan(args) -> int:
    lot = load_lot(args.lot)
    slot = lot.slot(args.slot) if args.slot in {s.number for s in lot.slots} else None
    if slot is None:
        raise ValueError(f"--slot {args.slot}: lot {lot.name!r} has slots 1 to {len(lot.slots)}")
    occupied = _flat(args.occupied)
    if slot.number in occupied:
        raise ValueError(f"--slot {slot.number} is taken: it is among the --occupied slots")
    way = args.way or slot.ways_of_parking[0]
    config = MissionConfig()
    planner = PlannerConfig(heuristic=args.heuristic, connectivity=args.connectivity, algorithm=args.algorithm)
    grid = cspace(lot, occupied, config)
    goal = route_goal(slot, way, config.manoeuvre)
    warm_kernels()  # load (or compile) the numba kernels first, so the time is the plan's
    route = plan_route(grid, lot.start_pose.as_tuple(), goal.as_tuple(), planner, smooth=args.smooth)
    if not route.found:
        print(f"slot {slot.number}: no path from the entrance on the inflated grid")
        return 1
    print(f"slot {slot.number} ({slot.kind}, {way}): {route.length_m:.3f} m, {len(route.path_m)} cells, "
          f"{route.cells.expanded} expanded, {1e3 * route.pgt_s:.2f} ms ({args.algorithm}, {args.heuristic}, "
          f"{args.connectivity}-connected{', smoothed' if args.smooth else ''})")
    if args.csv:
        points = route.smoothed_m if args.smooth else route.path_m
        np.savetxt(args.csv, points, delimiter=",", header="x_m,y_m", comments="", fmt="%.6f")
        print(f"path -> {args.csv}")
    return 0


def _generate_lot(args) -> int:
    from .lotgen import describe, generate_lot_dict, lot_from_dict, write_lot

    _check_seed(args.seed)
    params = {k: v for k, v in (("size_m", args.size), ("slots", args.slots), ("islands", args.islands),
                                ("entrance", args.entrance)) if v is not None}
    if args.resolution is not None:
        params.update(resolution_px=args.resolution, m_per_px=None)
    raw = generate_lot_dict(args.seed, **params)
    lot = lot_from_dict(raw)  # every check a lot file gets, before anything is written
    info = describe(lot)
    path = write_lot(raw, args.out)
    load_lot(path)  # and the file as written loads
    print(f"{lot.name}: {info['size_m']:g} m across, {info['slots']} slots ({info['perpendicular']} perpendicular, "
          f"{info['parallel']} parallel), {info['islands']} island(s), camera {info['resolution_px']} px at "
          f"{info['m_per_px']:.8g} m/px -> {path}")
    return 0


EXIT_LOT_FULL = 3


MAX_RESOLUTION_PX = 8192


def _check_seed(seed: int) -> None:
    if seed < 0:
        raise ValueError(f"--seed must be a whole number >= 0; got {seed}")


def _slot_list(text: str) -> list[int]:
    """'2,3' or '2' or '' -> slot numbers (argparse type: a bad value is a usage error)."""
    try:
        return [int(part) for part in text.replace(" ", "").split(",") if part]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected slot numbers separated by commas, got {text!r}") from None


def _flat(groups) -> list[int]:
    return [n for group in groups for n in group]


def _config(args) -> MissionConfig:
    try:  # the radius is checked where it is declared (ManoeuvreConfig); the message names the flag too
        manoeuvre = ManoeuvreConfig(min_turn_radius_m=args.turn_radius)
    except ValueError as exc:
        raise ValueError(f"--turn-radius (metres): {exc}") from None
    return MissionConfig(manoeuvre=manoeuvre)


def _print_run(run, as_json: bool) -> None:
    summary = run.summary()
    if as_json:
        # JSON has no NaN or infinity: a value that is not finite is written as null.
        clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in summary.items()}
        print(json.dumps(clean, allow_nan=False))
        return
    m = run.metrics
    rows = [
        ("slot", f"{run.slot} ({run.way})"),
        ("success", "yes" if run.success else f"no: {run.failure}"),
        ("contacts with walls or cars", f"{m.contacts}"),
        ("slot-line crossings", f"{m.line_crossings}"),
        ("final position error", f"{m.final_position_error_m * 100:.2f} cm"),
        ("final heading error", f"{m.final_heading_error_deg:.2f} deg"),
        ("TD, driven path", f"{m.td_cm:.0f} cm"),
        ("TD, Manhattan", f"{m.td_manhattan_cm:.0f} cm"),
        ("F_D (Eq. 10)", f"{m.f_d:.1f} m"),
        ("F_t (Eq. 11)", f"{m.f_t:.1f} s"),
        ("TT", f"{m.tt_min:.3f} min"),
        ("PGT (A* + smoothing)", f"{m.pgt_ms:.2f} ms"),
        ("energy delivered by the wheels", f"{m.energy_j:.2f} J"),
        ("real-time factor", f"{run.real_time_factor:.0f}x"),
    ]
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"{key:<{width}}  {value}")


def _park(args) -> int:
    from .mission import park

    _check_seed(args.seed)
    if args.way is None:
        raise ValueError(f"--way is required: one of {', '.join(WAYS)}")
    lot = load_lot(args.lot)
    run = park(lot, args.slot, args.way, occupied=_flat(args.occupied), seed=args.seed, config=_config(args))
    _print_run(run, args.json)
    return 0 if run.success else 1


def _scenario(args) -> int:
    from .mission import run_scenario

    _check_seed(args.seed)
    lot = load_lot(args.lot)
    result = run_scenario(lot, _flat(args.free), way=args.way, seed=args.seed, config=_config(args))
    if result.slot is None:
        print(f"the lot is full: all {len(result.readings)} slot sensors report a car; nowhere to park",
              file=sys.stderr)
        return EXIT_LOT_FULL
    if not args.json:
        print(f"free slots {', '.join(map(str, result.free))}: the mission chooses slot {result.slot} ({result.way})")
    _print_run(result.run, args.json)
    return 0 if result.run.success else 1


def _tpcap(args) -> int:
    from .tpcap import main as tpcap_main

    return tpcap_main(args.rest)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m parking", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("lot", help="load a lot, list its slots, draw it")
    p.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    p.add_argument("--occupied", type=_slot_list, nargs="*", default=[], help="slots holding a car, e.g. 2,3")
    p.add_argument("--resolution", type=int, default=None, help="image size in px (default: the lot's camera)")
    p.add_argument("--out", help="write the top-view image here (PNG)")
    p.add_argument("--grid", help="write the occupancy grid here (PNG, obstacles black)")
    p.add_argument("--inflate", action="store_true", help="inflate the grid by the robot's radius first")
    p.set_defaults(run=_lot)
    q = sub.add_parser("plan", help="plan from the entrance to a slot")
    q.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    q.add_argument("--slot", type=int, required=True, help="slot number")
    q.add_argument("--occupied", type=_slot_list, nargs="*", default=[], help="slots holding a car, e.g. 2,3")
    q.add_argument("--way", choices=WAYS, help="way of parking (default: the slot's first, forward or parallel)")
    q.add_argument("--heuristic", default=PlannerConfig.heuristic, choices=HEURISTICS)
    q.add_argument("--connectivity", type=int, default=PlannerConfig.connectivity, choices=(4, 8))
    q.add_argument("--algorithm", default=PlannerConfig.algorithm, choices=ALGORITHMS)
    q.add_argument("--smooth", action="store_true", help="smooth the path (Eq. 6-7), keeping it off obstacles")
    q.add_argument("--csv", help="write the path's (x, y) metres here")
    q.set_defaults(run=_plan)
    g = sub.add_parser("generate-lot", help="generate a lot of the paper's kind and write it as a lot file")
    g.add_argument("--seed", type=int, required=True, help="the generator's seed: one seed, one lot")
    g.add_argument("--out", required=True, help="the lot file to write (.toml)")
    g.add_argument("--size", type=float, help="outer size in m (default: drawn, about 4 to 12)")
    g.add_argument("--slots", type=int, help="number of slots (default: drawn, 6 to 40)")
    g.add_argument("--islands", type=int, choices=(0, 1, 2, 3), help="number of islands (default: drawn)")
    g.add_argument("--entrance", choices=("east", "north", "west", "south"), help="entrance wall (default: drawn)")
    g.add_argument("--resolution", type=int, help="camera image size in px (default: Eq. 8's 0.01075269 m/px)")
    g.set_defaults(run=_generate_lot)
    k = sub.add_parser("park", help="park once in the physics world and print the metrics")
    k.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    k.add_argument("--slot", type=int, required=True, help="slot number")
    k.add_argument("--way", choices=WAYS, help="way of parking (required)")
    k.add_argument("--style", dest="way", choices=WAYS, action=_DeprecatedAlias, metavar="--way", help=argparse.SUPPRESS)
    k.add_argument("--occupied", type=_slot_list, nargs="*", default=[], help="slots holding a car, e.g. 2,3")
    k.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (none by default)")
    k.add_argument("--turn-radius", type=float, default=0.0,
                   help="minimum turning radius in m (0: the Pioneer turns on the spot)")
    k.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    k.set_defaults(run=_park)
    c = sub.add_parser("scenario", help="cars everywhere but --free; the mission chooses and parks")
    c.add_argument("--lot", default="paper", help="lot name in data/scenes or path to a .toml file")
    c.add_argument("--free", type=_slot_list, nargs="*", default=[], help="the free slots, e.g. 1,5,10")
    c.add_argument("--way", default="forward", choices=("forward", "backward"),
                   help="way of parking a perpendicular slot")
    c.add_argument("--preference", dest="way", choices=("forward", "backward"), action=_DeprecatedAlias,
                   metavar="--way", help=argparse.SUPPRESS)
    c.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (none by default)")
    c.add_argument("--turn-radius", type=float, default=0.0,
                   help="minimum turning radius in m (0: the Pioneer turns on the spot)")
    c.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    c.set_defaults(run=_scenario)
    t = sub.add_parser("tpcap", add_help=False, help="solve a TPCAP parking case with Hybrid A*: tpcap CASE.csv [--json]")
    t.add_argument("rest", nargs=argparse.REMAINDER)
    t.set_defaults(run=_tpcap)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (LotError, OSError, ValueError, MemoryError) as exc:
        print(f"error: {exc}".splitlines()[0] if str(exc) else f"error: {type(exc).__name__}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
