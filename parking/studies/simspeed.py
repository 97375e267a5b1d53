"""The simulation's speed: where a parking's time goes, and its real-time factor before and after a change.

Not a result of the paper (which runs VREP and reports no simulation speed):
the project's own benchmark of its closed loop (Section 3.2's sense, control,
actuate, step), on the parkings of Table 1 (Section 4).

* :func:`loop_times`: every Table 1 parking once and one parking repeated,
  with the simulated time, the wall and CPU time of the simulation loop
  (planning excluded) and a digest of everything the run computed.
* :func:`breakdown`: one parking's loop split into its parts by replaying
  them one at a time: Chipmunk's step, the wheels with pymunk's Python around
  the step, the controller, the sonar; the rest is the loop itself.
* :func:`measure`: both of them for several code trees (e.g. the commit
  before a speed-up, from :func:`tree_at`, and this one), each in its own
  Python process, the trees taking turns, round after round, so that both
  see the same load on a shared machine.
* :func:`speed_table`, :func:`profile_table` and :func:`identical`: the
  medians and ratios, the breakdown in microseconds per physics step and as
  shares, and whether the trees' runs agree bit for bit.

Run as a script (``python parking/studies/simspeed.py``) it measures the
``parking`` package it imports and prints JSON: this is how :func:`measure`
runs an older tree, which has no copy of this file.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

#: The project's root (the tree this file belongs to).
ROOT = Path(__file__).resolve().parents[2]
#: The parts of a parking's loop that :func:`breakdown` times, in the order of the book's table.
PARTS = ("Chipmunk's step (cpSpaceStep)", "the wheels (Robot.apply_wheels, reading the body's state)",
         "World.step around them (pymunk's Space.step before)", "the controller (Follower.command)",
         "the sonar", "the loop itself (its rows and bookkeeping)")
#: The parking repeated by default: the longest backward parking of Table 1.
REPEATED = (14, "backward")


#: The metrics every compared tree computes from the drive (later ones add readings of the plan, such as
#: Eq. 10 on the planned path, which the loop does not touch); PGT, a time measured on the computer, is left out.
#: Each is (its name now, its name in the trees before parking.quantities renamed it): the compared trees are
#: older commits, whose Metrics still use the old names.
DIGEST_METRICS = (("driven_cm", "td_cm"), ("driven_manhattan_cm", "td_manhattan_cm"), ("f_d_driven_m", "f_d"),
                  ("f_t_s", "f_t"), "tt_min", "energy_j", "braking_j", "final_position_error_m",
                  "final_heading_error_deg", "contacts", "line_crossings")


def _metric(metrics, name):
    """The value of metric ``name`` (a name, or a pair of the name now and the name before) in any tree."""
    now, before = (name, name) if isinstance(name, str) else name
    return getattr(metrics, now) if hasattr(metrics, now) else getattr(metrics, before)


def _digest(run) -> str:
    """A digest of what a run's loop computed: its trajectory's bytes and the metrics of the drive."""
    h = hashlib.sha256(np.ascontiguousarray(run.trajectory.to_numpy(dtype=float)).tobytes())
    # Keyed by the older names, so that a digest is the one it was before the renaming (the results record them).
    fields = {(name if isinstance(name, str) else name[1]): _metric(run.metrics, name) for name in DIGEST_METRICS}
    h.update(repr(sorted(fields.items())).encode())
    h.update(repr((run.success, run.failure, run.emergency_stop, run.sim_time_s)).encode())
    return h.hexdigest()[:16]


@contextlib.contextmanager
def _timed_legs(mission, log: list, record: bool = False):
    """While active, every leg driven through ``mission.drive_route`` appends its loop's (wall s, CPU s[, recording]) to ``log``.

    With ``record`` it also records what the loop did, for :func:`breakdown`'s replay: the wheel commands
    of every physics step, the controller's calls and the sonar's, with the true pose at each.
    """
    original = mission.drive_route

    def timed(world, follower, sensor, config, target, rng, sonar):
        rec = None
        if record:
            rec = dict(steps=[], commands=[], sonar=[], occupied=world.occupied, start=world.robot.pose,
                       route=follower.route, control=follower.config, radius=follower.min_turn_radius_m,
                       config=config, sonar_method=None)
            step, command, wheels, body = world.step, follower.command, world.robot.apply_wheels, world.robot.body
            rec["set"] = []

            def wheels_recorded(*a):
                # What the wheels set: the velocities the body starts Chipmunk's step with.
                wheels(*a)
                rec["set"].append((tuple(body.velocity), body.angular_velocity))

            world.robot.apply_wheels = wheels_recorded
            world.step = lambda left, right, *rest: (rec["steps"].append((left, right)), step(left, right, *rest))[1]
            depth = [0]

            def recorded(*a):
                # Only the loop's calls: the follower calls itself when it moves on to the next segment.
                depth[0] += 1
                try:
                    out = command(*a)
                finally:
                    depth[0] -= 1
                if depth[0] == 0:
                    rec["commands"].append((a, out))
                return out

            follower.command = recorded
            if sonar is not None:
                # The loop asks echo_within (this tree) or nearest_ahead (older trees).
                name = "echo_within" if hasattr(sonar, "echo_within") else "nearest_ahead"
                ask = getattr(sonar, name)
                rec["sonar_method"] = name
                setattr(sonar, name, lambda *a: rec["sonar"].append((a, world.robot.pose)) or ask(*a))
        wall, cpu = time.perf_counter(), time.process_time()
        leg = original(world, follower, sensor, config, target, rng, sonar)
        log.append((time.perf_counter() - wall, time.process_time() - cpu, rec))
        if rec is not None:
            rec["end"] = _end(world)
        return leg

    mission.drive_route = timed
    try:
        yield log
    finally:
        mission.drive_route = original


def _model():
    """The model's pieces the measurement drives, from the tree on ``PYTHONPATH``: the package split by domain, or
    the flat package of the commits before it (each tree measured imports its own).

    Returns (mission, loop, Follower, Pose, SonarRing, World): ``mission`` has ``park`` and ``table1_pairs``;
    ``loop`` is the module whose ``drive_route`` the mission calls, which :func:`_timed_legs` wraps.
    """
    try:
        import parking.mission.drive_loop as loop
        import parking.mission.scenario as mission
        from parking.geometry import Pose
        from parking.sim.control import Follower
        from parking.sim.sensors import SonarRing
        from parking.sim.world import World
    except ImportError:  # a tree from before parking/mission/, parking/sim/ (kept to measure old commits)
        import importlib

        mission = loop = importlib.import_module("parking.mission")
        Follower = importlib.import_module("parking.control").Follower
        Pose = importlib.import_module("parking.scene").Pose
        SonarRing = importlib.import_module("parking.sensors").SonarRing
        World = importlib.import_module("parking.sim").World
    return mission, loop, Follower, Pose, SonarRing, World


def _end(world) -> tuple:
    """The robot's final state: pose and velocities."""
    body = world.robot.body
    return tuple(body.position) + (body.angle,) + tuple(body.velocity) + (body.angular_velocity,)


def comparable_config():
    """The mission's configuration with the forward path ending at the slot's mouth, where this tree has the
    choice (``ManoeuvreConfig.forward_path``): the code before that choice always drove so, and the
    trees compared must drive the same parkings."""
    from dataclasses import fields

    from parking.config import ManoeuvreConfig, MissionConfig

    if "forward_path" in {f.name for f in fields(ManoeuvreConfig)}:
        return MissionConfig(manoeuvre=ManoeuvreConfig(forward_path="to_mouth"))
    return MissionConfig()


def loop_times(lot, pairs=None, repeated=REPEATED, repeats: int = 10, occupancy: str = "filling") -> list[dict]:
    """Each (slot, way) of ``pairs`` (default: Table 1's 22) once, then ``repeated`` ``repeats`` times.

    One row per parking: ``kind`` ("table1" or "repeated"), slot, way, the
    simulated time ``sim_s``, the wall and CPU time of its simulation loop
    (planning excluded; ``loop_wall_ms``, ``loop_cpu_ms``) and the ``digest``
    of what it computed. Planning's numba kernels
    are warmed first, by one untimed parking.
    """
    from parking.studies.table1 import occupied_for

    mission, loop, *_ = _model()
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1; got {repeats}")
    pairs = list(mission.table1_pairs(lot) if pairs is None else pairs)
    config = comparable_config()
    mission.park(lot, *repeated, occupied=occupied_for(lot, repeated[0], occupancy), config=config)   # warm-up
    rows = []
    for kind, todo in (("table1", pairs), ("repeated", [tuple(repeated)] * repeats)):
        for slot, way in todo:
            log = []
            with _timed_legs(loop, log):
                run = mission.park(lot, slot, way, occupied=occupied_for(lot, slot, occupancy), config=config)
            rows.append(dict(kind=kind, slot=slot, way=way, sim_s=run.sim_time_s,
                             loop_wall_ms=1e3 * sum(w for w, _c, _r in log),
                             loop_cpu_ms=1e3 * sum(c for _w, c, _r in log), digest=_digest(run)))
    return rows


def breakdown(lot, slot: int = REPEATED[0], way: str = REPEATED[1], occupancy: str = "filling",
              repeats: int = 5) -> dict:
    """Where one parking's loop spends its CPU time, in seconds per part of :data:`PARTS` (medians of ``repeats``).

    The parking is driven once while its loop is recorded, then ``repeats``
    times as it normally runs, timed. Each part is then replayed alone,
    ``repeats`` times, and timed as a whole (CPU time, which a shared machine
    disturbs less than the wall clock; no clock inside the loops): the
    recorded wheel commands on a fresh world through ``World.step``; the same
    through ``Robot.apply_wheels`` and ``cpSpaceStep`` alone; ``cpSpaceStep``
    alone, the body given the velocities the wheels gave it (less the giving);
    the controller's calls on a fresh follower; the sonar's calls with the
    robot put where it was (less the putting). Differences between these give
    the parts. The replays must reproduce the run exactly (the final state,
    every command); what the parts do not account for is the loop itself.
    """
    import pymunk
    from pymunk._chipmunk_cffi import lib

    from parking.studies.table1 import occupied_for

    mission, loop, Follower, Pose, SonarRing, World = _model()

    if repeats < 1:
        raise ValueError(f"repeats must be at least 1; got {repeats}")
    occupied = occupied_for(lot, slot, occupancy)
    config = comparable_config()
    mission.park(lot, slot, way, occupied=occupied, config=config)   # warm-up, untimed
    log = []
    with _timed_legs(loop, log, record=True):
        mission.park(lot, slot, way, occupied=occupied, config=config)
    (_w, _c, rec), = log
    loops = []
    for _ in range(repeats):
        timing = []
        with _timed_legs(loop, timing):
            mission.park(lot, slot, way, occupied=occupied, config=config)
        loops.append(sum(c for _w, c, _r in timing))
    config = rec["config"]
    dt = config.sim.dt_s

    def fresh_world():
        return World(lot, rec["occupied"], Pose(*rec["start"]), config.robot, config.dynamics, config.sim)

    cpu = time.process_time
    steps, sets = rec["steps"], rec["set"]
    parts = {p: [] for p in PARTS}
    for _ in range(repeats):
        # 1. The world's step as the loop calls it: the wheels, pymunk's Python, Chipmunk's step.
        world = fresh_world()
        step = world.step
        t0 = cpu()
        for left, right in steps:
            step(left, right)
        world_s = cpu() - t0
        if _end(world) != rec["end"]:
            raise RuntimeError("the replayed physics did not reproduce the run")
        # 2. The wheels and Chipmunk's step, without pymunk's Python around it.
        world = fresh_world()
        wheels, space, b = world.robot.apply_wheels, world.space._space, world.robot.body._body
        space_step, set_v, set_w = lib.cpSpaceStep, lib.cpBodySetVelocity, lib.cpBodySetAngularVelocity
        t0 = cpu()
        for left, right in steps:
            wheels(left, right, dt)
            space_step(space, dt)
        wheels_chipmunk_s = cpu() - t0
        # 3. Chipmunk's step alone: the body given the velocities the wheels set; less 4., the setting alone.
        world = fresh_world()
        space, b = world.space._space, world.robot.body._body
        t0 = cpu()
        for v, w in sets:
            set_v(b, v)
            set_w(b, w)
            space_step(space, dt)
        chipmunk_s = cpu() - t0
        if _end(world) != rec["end"]:
            raise RuntimeError("the replayed Chipmunk steps did not reproduce the run")
        t0 = cpu()
        for v, w in sets:
            set_v(b, v)
            set_w(b, w)
        chipmunk_s -= cpu() - t0
        parts[PARTS[0]].append(chipmunk_s)
        parts[PARTS[1]].append(wheels_chipmunk_s - chipmunk_s)
        parts[PARTS[2]].append(world_s - wheels_chipmunk_s)
        # 5. The controller's calls on a fresh follower.
        command = Follower(rec["route"], rec["control"], rec["radius"]).command
        t0 = cpu()
        for args, _out in rec["commands"]:
            command(*args)
        parts[PARTS[3]].append(cpu() - t0)
        # 6. The sonar's calls, the robot put where it was for each (older trees read its pose); less the putting.
        sonar_s = 0.0
        if rec["sonar_method"]:
            world = fresh_world()
            sonar = SonarRing(world, config.safety.max_range_m)
            ask, body = getattr(sonar, rec["sonar_method"]), world.robot.body
            where = [(pymunk.Vec2d(x, y), theta) for _a, (x, y, theta) in rec["sonar"]]
            t0 = cpu()
            for (args, _pose), (position, theta) in zip(rec["sonar"], where):
                body.position, body.angle = position, theta
                ask(*args)
            sonar_s = cpu() - t0
            t0 = cpu()
            for position, theta in where:
                body.position, body.angle = position, theta
            sonar_s -= cpu() - t0
        parts[PARTS[4]].append(sonar_s)
    follower = Follower(rec["route"], rec["control"], rec["radius"])
    if [follower.command(*args) for args, _out in rec["commands"]] != [out for _a, out in rec["commands"]]:
        raise RuntimeError("the replayed controller did not reproduce the run")
    out = {p: float(np.median(v)) for p, v in parts.items() if v}
    loop_s = float(np.median(loops))
    out[PARTS[5]] = loop_s - sum(out.values())
    out.update(loop_s=loop_s, steps=len(rec["steps"]), commands=len(rec["commands"]), sonar_calls=len(rec["sonar"]),
               slot=slot, way=way)
    return out


def tree_at(commit: str, dest, repo=ROOT) -> Path:
    """The project's files at ``commit`` (``git archive``), unpacked under ``dest``; returns the tree's root."""
    dest = Path(dest)
    archive = dest / f"{commit}.tar"
    dest.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["git", "-C", str(repo), "archive", "--format=tar", "-o", str(archive), commit],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise ValueError(f"commit {commit!r} is not in the repository at {repo}: {done.stderr.strip()}")
    root = dest / commit
    with tarfile.open(archive) as tar:
        tar.extractall(root, filter="data")
    archive.unlink()
    return root


def measure(trees: dict, rounds: int = 3, repeats: int = 10, profile_repeats: int = 5,
            python: str = sys.executable, timeout_s: float = 900.0) -> tuple[pd.DataFrame, pd.DataFrame]:
    """:func:`loop_times` and :func:`breakdown` for each tree of ``trees`` (label -> tree root), ``rounds`` times.

    Each tree runs in its own process, with ``PYTHONPATH`` set to it and one
    thread, the trees in turn within each round. Returns (loop rows, breakdown
    rows), both labelled with ``tree`` and ``round``.
    """
    if not trees:
        raise ValueError("no trees to measure")
    if rounds < 1:
        raise ValueError(f"rounds must be at least 1; got {rounds}")
    loops, profiles = [], []
    for r in range(rounds):
        for label, root in trees.items():
            root = Path(root)
            if not (root / "parking" / "__init__.py").is_file():
                raise ValueError(f"tree {label!r}: no parking package under {root}")
            env = dict(os.environ, PYTHONPATH=str(root), OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1",
                       OMP_NUM_THREADS="1")
            done = subprocess.run([python, str(Path(__file__).resolve()), "--repeats", str(repeats),
                                   "--profile-repeats", str(profile_repeats)],
                                  capture_output=True, text=True, env=env, cwd=root, timeout=timeout_s)
            if done.returncode != 0:
                raise RuntimeError(f"tree {label!r} failed:\n{done.stderr[-3000:]}")
            found = json.loads(done.stdout.strip().splitlines()[-1])
            if Path(found["package"]).resolve() != (root / "parking" / "__init__.py").resolve():
                raise RuntimeError(f"tree {label!r} imported {found['package']}, not its own package")
            loops += [dict(tree=label, round=r, **row) for row in found["loops"]]
            profiles.append(dict(tree=label, round=r, **found["breakdown"]))
    return pd.DataFrame(loops), pd.DataFrame(profiles)


def speed_table(loops: pd.DataFrame, before: str = "before", after: str = "after", dt_s: float = 1 / 60) -> pd.DataFrame:
    """Real-time factors (simulated over loop time), wall and CPU: per tree, and after over before.

    For Table 1, a parking's factor is the median over the rounds and the
    table gives the median over the parkings; for the repeated parking, the
    median over every repeat of every round.
    """
    f = loops.assign(wall_rtf=1e3 * loops.sim_s / loops.loop_wall_ms, cpu_rtf=1e3 * loops.sim_s / loops.loop_cpu_ms)
    rows = []
    for label in (before, after):
        t = f[f.tree == label]
        if t.empty:
            raise ValueError(f"no rows for tree {label!r}")
        per_run = t[t.kind == "table1"].groupby(["slot", "way"])[["wall_rtf", "cpu_rtf"]].median()
        rep = t[t.kind == "repeated"]
        slot, way = rep.slot.iloc[0], rep.way.iloc[0]
        rows.append({"code": label, "Table 1 runs": len(per_run), "rounds": int(t["round"].nunique()),
                     "median real-time factor, wall (Table 1)": float(per_run.wall_rtf.median()),
                     "median real-time factor, CPU (Table 1)": float(per_run.cpu_rtf.median()),
                     f"real-time factor, wall (slot {slot} {way}, {len(rep)} runs)": float(rep.wall_rtf.median()),
                     f"real-time factor, CPU (slot {slot} {way}, {len(rep)} runs)": float(rep.cpu_rtf.median()),
                     "CPU µs per physics step (Table 1)": float(1e3 * t[t.kind == "table1"].loop_cpu_ms.sum()
                                                              / (t[t.kind == "table1"].sim_s.sum() / dt_s))})
    table = pd.DataFrame(rows)
    measures = [c for c in table.columns if c not in ("code", "Table 1 runs", "rounds")]
    # After over before for a real-time factor; before over after for a time: both are speed-ups.
    ratio = {c: (table[c].iloc[1] / table[c].iloc[0] if "real-time" in c else table[c].iloc[0] / table[c].iloc[1])
             for c in measures}
    table[measures] = table[measures].round({c: (2 if "µs" in c else 0) for c in measures})
    ratio = {c: round(v, 2) for c, v in ratio.items()}
    ratio.update({"code": f"{after} / {before}", "Table 1 runs": table["Table 1 runs"].iloc[1],
                  "rounds": table["rounds"].iloc[1]})
    return pd.concat([table, pd.DataFrame([ratio])], ignore_index=True)


def profile_table(profiles: pd.DataFrame) -> pd.DataFrame:
    """The breakdown per tree: µs per physics step and the share of the loop, for each part (medians of rounds)."""
    rows = []
    for label, t in profiles.groupby("tree", sort=False):
        steps, loop = t.steps.iloc[0], float(t.loop_s.median())
        for part in PARTS:
            s = float(t[part].median())
            rows.append({"code": label, "part": part, "CPU µs per physics step": round(1e6 * s / steps, 2),
                         "share of the loop's CPU time (%)": round(100 * s / loop, 1)})
        rows.append({"code": label, "part": "the whole loop", "CPU µs per physics step": round(1e6 * loop / steps, 2),
                     "share of the loop's CPU time (%)": 100.0})
    return pd.DataFrame(rows)


def timing_claims(loops: pd.DataFrame, profiles: pd.DataFrame, before: str = "before", after: str = "after",
                  floor: float = 1000.0, speedup: float = 2.0, physics_share_pct: float = 10.0) -> dict:
    """The chapter's timing claims as :class:`parking.studies.timing.Comparison`\\ s (``{claim: {member: ...}}``):

    * one parking over ``floor`` times real time in CPU time, after: every run of the ``after`` tree (each
      Table 1 parking in each round; each repeat of the repeated parking);
    * the loop at least ``speedup`` times as fast: each run's CPU real-time factor after over before, paired
      by round and parking (by round and repeat for the repeated parking), so that both saw the same load;
    * Chipmunk's step under ``physics_share_pct`` % of the loop's CPU time: its share in each round, per tree.

    The factors and ratios are judged on a logarithmic scale, the share on its own.
    """
    from parking.studies import timing

    f = loops.assign(cpu_rtf=1e3 * loops.sim_s / loops.loop_cpu_ms)
    f = f.assign(run=f.groupby(["tree", "round", "kind", "slot", "way"]).cumcount())
    keys = ["round", "kind", "slot", "way", "run"]
    wide = f.pivot_table(index=keys, columns="tree", values="cpu_rtf", aggfunc="first")
    kinds = {"table1": "Table 1 parkings", "repeated": "the repeated parking"}
    share = profiles.assign(share=100 * profiles[PARTS[0]] / profiles.loop_s)
    return {f"over {floor:,.0f}x real time in CPU time, after (per run)":
                {name: timing.sample(wide.xs(kind, level="kind")[after], ">", floor, what=f"CPU real-time factor, {name}",
                                     log=True)
                 for kind, name in kinds.items()},
            f"at least {speedup:g}x as fast (CPU real-time factor after / before, per run paired by round)":
                {name: timing.sample(wide.xs(kind, level="kind").eval(f"`{after}` / `{before}`"), ">", speedup,
                                     what=f"after / before, {name}", log=True) for kind, name in kinds.items()},
            f"Chipmunk's step under {physics_share_pct:g} % of the loop (per round)":
                {label: timing.sample(g.share, "<", physics_share_pct, what=f"Chipmunk's share, {label}")
                 for label, g in share.groupby("tree", sort=False)}}


def timing_facts(claims: dict) -> dict:
    """The section's sentences, worded by :func:`timing_claims`' verdicts, and the claims' numbers."""
    from parking.studies import timing

    floor, speedup, share = claims.values()
    return {"over_1000x": "one parking ran at over 1,000 times real time on one core, counted in CPU time, "
                          + timing.tally(floor, "kinds of run", "{:,.0f}", "x"),
            "twice_as_fast": "the loop was at least twice as fast as before "
                             + timing.tally(speedup, "kinds of run", "{:.2f}", "x"),
            "physics_share": "Chipmunk's step was under a tenth of the loop "
                             + timing.tally(share, "versions", "{:.1f}", " %"),
            "timing": {claim: {m: c.record() for m, c in members.items()} for claim, members in claims.items()}}


def identical(loops: pd.DataFrame) -> bool:
    """Whether every run computed exactly the same thing in every tree and round (equal digests per parking)."""
    table1 = loops[loops.kind == "table1"]
    return bool((table1.groupby(["slot", "way"]).digest.nunique() == 1).all()
                and loops[loops.kind == "repeated"].digest.nunique() == 1)


def main(argv=None) -> None:
    import argparse

    parser = argparse.ArgumentParser(description="Time the parking package on sys.path; print JSON.")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--profile-repeats", type=int, default=5)
    args = parser.parse_args(argv)
    import parking

    lot = parking.load_lot()
    print(json.dumps({"package": parking.__file__,
                      "loops": loop_times(lot, repeats=args.repeats),
                      "breakdown": breakdown(lot, repeats=args.profile_repeats)}))


if __name__ == "__main__":
    # Run as a file: drop this file's directory from the path so that ``parking`` is the tree on PYTHONPATH.
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
    main()
