"""The simulation's speed: the fast paths against slow obvious twins on pymunk's public API, and the study."""

import math
import subprocess

import numpy as np
import pandas as pd
import pymunk
import pytest

import parking
from parking.config import MissionConfig
from parking.lot.model import Pose
from parking.sim.sensors import SONAR_BEAM_RADIUS_M, SonarRing
from parking.sim.world import World
from parking.studies import simspeed

DT = 1 / 60


def twin_step(world: World, left_cmd: float, right_cmd: float) -> None:
    """World.step as it was written first: pymunk's properties, min/max and ``Space.step``."""
    robot, w, dt = world.robot, world.robot.wheels, world.sim.dt_s
    step = robot._max_dw * dt
    left = min(max(left_cmd, -robot._max_w), robot._max_w)
    right = min(max(right_cmd, -robot._max_w), robot._max_w)
    w.left_rad_s = min(max(left, w.left_rad_s - step), w.left_rad_s + step)
    w.right_rad_s = min(max(right, w.right_rad_s - step), w.right_rad_s + step)
    body, r, track = robot.body, robot._r, robot._track
    s_left, s_right = r * w.left_rad_s, r * w.right_rad_s
    theta = body.angle
    c, s = math.cos(theta), math.sin(theta)
    vx, vy = body.velocity
    v_long, v_lat = c * vx + s * vy, -s * vx + c * vy
    omega = body.angular_velocity
    m, inertia = robot._mass, robot._moment
    j_long = m * ((s_right + s_left) / 2 - v_long)
    h_turn = inertia * ((s_right - s_left) / track - omega)
    j_right = j_long / 2 + h_turn / track
    j_left = j_long / 2 - h_turn / track
    j_lat = -m * v_lat
    limit = robot._tyre_force_n * dt
    lat_left = lat_right = j_lat / 2
    total_left, total_right = math.hypot(j_left, lat_left), math.hypot(j_right, lat_right)
    if total_left > limit:
        j_left, lat_left = j_left * limit / total_left, lat_left * limit / total_left
    if total_right > limit:
        j_right, lat_right = j_right * limit / total_right, lat_right * limit / total_right
    if total_left > limit or total_right > limit:
        w.slip_steps += 1
    j_lat = lat_left + lat_right
    v_left_before = v_long - omega * track / 2
    v_right_before = v_long + omega * track / 2
    dv_long = (j_left + j_right) / m
    domega = (j_right - j_left) * track / 2 / inertia
    v_left_after = v_left_before + dv_long - domega * track / 2
    v_right_after = v_right_before + dv_long + domega * track / 2
    for j, before, after in ((j_left, v_left_before, v_left_after), (j_right, v_right_before, v_right_after)):
        work = j * (before + after) / 2
        if work >= 0:
            w.energy_j += work
        else:
            w.braking_j -= work
    body.velocity = (vx + (c * (j_left + j_right) - s * j_lat) / m, vy + (s * (j_left + j_right) + c * j_lat) / m)
    body.angular_velocity = omega + domega
    world.space.step(dt)
    world.time_s += dt


def snapshot(world: World) -> tuple:
    b, w = world.robot.body, world.robot.wheels
    return (tuple(b.position), b.angle, tuple(b.velocity), b.angular_velocity, w.left_rad_s, w.right_rad_s,
            w.energy_j, w.braking_j, w.slip_steps, world.time_s, world.log.contacts, world.log.line_crossings,
            world.log.lines_crossed)


def test_world_step_is_bit_identical_to_the_public_api_twin_through_contacts_and_slip(lot):
    # Towards slot 2's car, north, at full command: the robot hits the car, spins its wheels, then turns and backs.
    x = float(lot.slot(2).centre_m[0])
    fast, slow = (World(lot, (2,), Pose(x, 1.2, math.pi / 2)) for _ in range(2))
    rng = np.random.default_rng(7)
    commands = [(8.0, 8.0)] * 240 + [(-3.0, 5.0)] * 60 + [tuple(rng.uniform(-9, 9, 2)) for _ in range(300)]
    for i, (left, right) in enumerate(commands):
        state = fast.robot.state() if i % 2 else None     # with the state handed in, and without
        fast.step(left, right, state)
        twin_step(slow, left, right)
        assert snapshot(fast) == snapshot(slow), f"step {i}"
    assert [c.what for c in fast.log.contacts][:1] == ["car"] and fast.robot.wheels.slip_steps > 0


def test_robot_state_is_what_pymunks_properties_say(lot):
    world = World(lot, (), Pose(0.3, -0.2, 0.7))
    for _ in range(30):
        world.step(4.0, 2.0)
    b = world.robot.body
    assert world.robot.state() == (b.position.x, b.position.y, b.angle, b.velocity.x, b.velocity.y,
                                   b.angular_velocity)
    assert world.robot.pose == (b.position.x, b.position.y, b.angle)


def test_a_world_and_its_sonar_still_pickle_and_step_the_same(lot):
    import pickle

    world = World(lot, (2,), Pose(float(lot.slot(2).centre_m[0]), 1.2, math.pi / 2))
    sonar = SonarRing(world, 1.0)
    for _ in range(20):
        world.step(5.0, 4.0)
    copy_world, copy_sonar = pickle.loads(pickle.dumps((world, sonar)))
    assert copy_sonar.world is copy_world
    for _ in range(200):
        world.step(6.0, 6.0)
        copy_world.step(6.0, 6.0)
    # pymunk's pickle does not carry Chipmunk's cached contacts, so the copy agrees closely, not bit for bit.
    assert copy_world.robot.state() == pytest.approx(world.robot.state(), abs=1e-9)
    assert copy_world.time_s == world.time_s and len(copy_world.log.contacts) == len(world.log.contacts)
    pose = world.robot.pose
    assert copy_sonar.nearest_ahead(1, 30.0, pose) == sonar.nearest_ahead(1, 30.0, pose) < 1.0


def twin_nearest(sonar: SonarRing, direction: int, cone_deg: float, pose) -> float:
    """The nearest echo in the cone through Space.segment_query_first, from the bearings alone."""
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    travel = 0.0 if direction > 0 else 180.0
    best = sonar.max_range_m
    for bearing, mx, my, dx, dy in sonar.mounts:
        if abs((bearing - travel + 180.0) % 360.0 - 180.0) > cone_deg + 1e-9:
            continue
        a = (x + c * mx - s * my, y + s * mx + c * my)
        u = (c * dx - s * dy, s * dx + c * dy)
        b = (a[0] + u[0] * sonar.max_range_m, a[1] + u[1] * sonar.max_range_m)
        hit = sonar.world.space.segment_query_first(a, b, SONAR_BEAM_RADIUS_M, sonar._filter)
        best = min(best, sonar.max_range_m if hit is None else hit.alpha * sonar.max_range_m)
    return best


def test_sonar_echo_within_agrees_with_every_query_along_a_random_walk(lot):
    """echo_within skips queries on a clearance bound; the twin queries every time, at every pose."""
    world = World(lot, [n for n in range(1, 15) if n % 2])
    sonar = SonarRing(world, 1.0)
    rng = np.random.default_rng(3)
    (x0, y0, x1, y1) = lot.interior_m
    x, y, theta = 0.0, 1.2, 0.0
    hits = skipped = 0
    for _ in range(3000):
        # Small steps (a few cm) with now and then a jump, so the cached clearance is both kept and renewed.
        if rng.random() < 0.02:
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        x = min(max(x + rng.normal(0, 0.02), x0), x1)
        y = min(max(y + rng.normal(0, 0.02), y0), y1)
        theta += rng.normal(0, 0.1)
        direction, reach = (1 if rng.random() < 0.5 else -1), rng.uniform(0.0, 0.5)
        pose = (x, y, theta)
        expected = twin_nearest(sonar, direction, 30.0, pose)
        assert sonar.nearest_ahead(direction, 30.0, pose) == expected
        got = sonar.echo_within(direction, 30.0, reach, pose)
        assert got == (expected if expected < reach else None)
        hits += got is not None
        skipped += sonar._clearance[2] > sonar._mount_radius_m + SONAR_BEAM_RADIUS_M + reach
    assert hits > 50 and skipped > 300       # both branches are exercised


def test_sonar_ranges_keep_their_keys_and_values(lot):
    world = World(lot, [2], Pose(float(lot.slot(2).centre_m[0]), 1.235, math.pi / 2))
    sonar = SonarRing(world, 2.0)
    all_ranges = sonar.ranges()
    assert list(all_ranges) == list(range(16))
    assert sonar.ranges({3, 4}) == {3: all_ranges[3], 4: all_ranges[4]}
    assert min(all_ranges[3], all_ranges[4]) == sonar.nearest_ahead(1, 10)


# --------------------------------------------------------------------------- the study


def test_loop_times_on_one_parking(lot):
    rows = simspeed.loop_times(lot, pairs=[(1, "forward")], repeated=(1, "forward"), repeats=2)
    assert [r["kind"] for r in rows] == ["table1", "repeated", "repeated"]
    # Slot 1 with the lot filling up (nothing before it), driven as the study drives it: to the slot's mouth.
    run = parking.park(lot, 1, "forward", occupied=[], config=simspeed.comparable_config())
    assert all(r["sim_s"] == run.sim_time_s for r in rows)
    assert len({r["digest"] for r in rows}) == 1            # deterministic
    assert all(0 < r["loop_cpu_ms"] and 0 < r["loop_wall_ms"] for r in rows)


def test_breakdown_counts_the_loop_by_its_rates(lot):
    found = simspeed.breakdown(lot, 1, "forward", repeats=1)
    steps = found["steps"]
    sim = parking.park(lot, 1, "forward", config=simspeed.comparable_config()).sim_time_s
    assert steps == round(sim / DT)
    # 20 Hz control on a 60 Hz world: a command at every third step, from the first.
    assert found["commands"] == math.ceil(steps / 3)
    assert 0 < found["sonar_calls"] <= found["commands"]
    assert sum(found[p] for p in simspeed.PARTS) == pytest.approx(found["loop_s"])


def test_speed_table_by_hand():
    def rows(tree, wall, cpu):
        return [dict(tree=tree, round=0, kind=k, slot=n, way="forward", sim_s=10.0, loop_wall_ms=1e3 * w,
                     loop_cpu_ms=1e3 * c, digest="x")
                for k, n, w, c in zip(["table1"] * 3 + ["repeated"] * 2, [1, 2, 3, 14, 14], wall, cpu)]
    loops = pd.DataFrame(rows("before", [0.1, 0.05, 0.02, 0.04, 0.02], [0.01, 0.02, 0.04, 0.01, 0.01])
                         + rows("after", [0.01, 0.02, 0.04, 0.01, 0.01], [0.005, 0.01, 0.02, 0.002, 0.002]))
    table = simspeed.speed_table(loops).set_index("code")
    # Medians of 10 s over (0.1, 0.05, 0.02) and (0.01, 0.02, 0.04) s: 200 and 500.
    assert table.loc["before", "median real-time factor, wall (Table 1)"] == 200
    assert table.loc["before", "median real-time factor, CPU (Table 1)"] == 500
    assert table.loc["after", "median real-time factor, CPU (Table 1)"] == 1000
    assert table.loc["after / before", "median real-time factor, wall (Table 1)"] == 2.5
    assert table.loc["after / before", "real-time factor, CPU (slot 14 forward, 2 runs)"] == 5.0
    # 0.07 s of CPU for 30 s simulated at 60 steps per second: 38.89 µs a step.
    assert table.loc["before", "CPU µs per physics step (Table 1)"] == pytest.approx(38.89)
    assert table.loc["after / before", "CPU µs per physics step (Table 1)"] == 2.0
    assert simspeed.identical(loops)
    loops.loc[3, "digest"] = "y"
    assert not simspeed.identical(loops)


def test_tree_at_unpacks_a_commit(tmp_path):
    root = simspeed.tree_at("HEAD", tmp_path)
    shown = subprocess.run(["git", "-C", str(simspeed.ROOT), "show", "HEAD:parking/__init__.py"],
                           capture_output=True, text=True, check=True).stdout
    assert (root / "parking" / "__init__.py").read_text() == shown
    with pytest.raises(ValueError, match="not in the repository"):
        simspeed.tree_at("no-such-commit", tmp_path)


def test_measure_refuses_what_it_cannot_run(tmp_path):
    with pytest.raises(ValueError, match="no parking package"):
        simspeed.measure({"before": tmp_path})
    with pytest.raises(ValueError, match="no trees"):
        simspeed.measure({})
    with pytest.raises(ValueError, match="rounds"):
        simspeed.measure({"after": simspeed.ROOT}, rounds=0)
    with pytest.raises(ValueError, match="repeats"):
        simspeed.loop_times(parking.load_lot(), repeats=0)


def test_timing_claims_pair_the_runs_by_round():
    rows = []
    for r in range(3):
        for tree, cpu in (("before", 0.025), ("after", 0.005 * (1.2 if r == 1 else 1.0))):
            for n in (1, 2, 3):
                rows.append(dict(tree=tree, round=r, kind="table1", slot=n, way="forward", sim_s=10.0,
                                 loop_wall_ms=1.0, loop_cpu_ms=1e3 * cpu * n, digest="x"))
            for _ in range(2):
                rows.append(dict(tree=tree, round=r, kind="repeated", slot=14, way="backward", sim_s=10.0,
                                 loop_wall_ms=1.0, loop_cpu_ms=1e3 * cpu, digest="x"))
    loops = pd.DataFrame(rows)
    profiles = pd.DataFrame([{"tree": t, "round": r, "loop_s": 1.0, simspeed.PARTS[0]: share[r]}
                             for t, share in (("before", (0.03,) * 3), ("after", (0.085, 0.09, 0.095)))
                             for r in range(3)])
    floor, speedup, share = simspeed.timing_claims(loops, profiles).values()
    # after: 10 s over 5, 10, 15 ms of CPU (6 ms etc. in round 1): 2,000, 1,000, 667 -> the median parking 1,000
    assert floor["Table 1 parkings"].median == pytest.approx(1000) and floor["Table 1 parkings"].n == 9
    assert floor["Table 1 parkings"].verdict == "within the spread"
    assert floor["the repeated parking"].median == pytest.approx(2000) and floor["the repeated parking"].n == 6
    # each run 5x as fast, 4.17x in round 1: paired by round, parking and repeat
    assert speedup["Table 1 parkings"].median == pytest.approx(5.0) and speedup["Table 1 parkings"].verdict == "holds"
    assert speedup["the repeated parking"].n == 6
    assert share["before"].verdict == "holds" and share["after"].median == pytest.approx(9.0)
    # 9 % (IQR 8.75-9.25 %): 1 % under the bound is two spreads, which decides nothing
    assert share["after"].verdict == "within the spread"
    facts = simspeed.timing_facts(simspeed.timing_claims(loops, profiles))
    assert facts["twice_as_fast"].startswith("the loop was at least twice as fast as before on 2 of 2 kinds of run")
