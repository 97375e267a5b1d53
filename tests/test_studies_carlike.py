"""The car-like study (parking.studies.carlike) against independent expectations.

Hand computations on the lot's geometry (the clearance of a parked footprint),
the turning radius as the bound the driven path must keep (measured from the
trajectory, not from the planner), the sign of the driven speed on a reversing
segment, and the records of parkings that fail.
"""

import math

import numpy as np
import pytest

from parking.config import Pioneer3DX
from parking.carlike.hybrid_astar import HybridConfig, min_clearance_m
from parking.vehicle import footprint_world as footprint_corners
from parking.vehicle import footprint_m
from parking.sim.route import Drive
from parking.lot.model import load_lot
from parking.studies import carlike
from parking.studies.table1 import occupied_for


@pytest.fixture(scope="module")
def lot():
    return load_lot("paper")


def test_the_car_is_the_pioneer_body_turning_about_its_centre():
    robot = Pioneer3DX()
    vehicle = carlike.pioneer_vehicle(0.5)
    assert vehicle.min_turn_radius_m == pytest.approx(0.5)
    corners = footprint_corners((0.0, 0.0, 0.0), vehicle)
    # The 455 x 381 mm datasheet rectangle centred on the axle centre...
    assert corners.min(axis=0) == pytest.approx((-0.2275, -0.1905))
    assert corners.max(axis=0) == pytest.approx((0.2275, 0.1905))
    # ... which holds the physics body's chamfered outline.
    body = footprint_m(robot)
    assert np.all(np.abs(body[:, 0]) <= 0.2275 + 1e-12) and np.all(np.abs(body[:, 1]) <= 0.1905 + 1e-12)


@pytest.mark.parametrize("bad", [0, -0.5, math.inf, math.nan, True, "0.5"])
def test_a_bad_radius_is_refused(bad):
    with pytest.raises(ValueError, match="turning radius"):
        carlike.pioneer_vehicle(bad)


def test_a_parked_footprint_clears_the_lines_by_the_slot_s_spare_width(lot):
    # Slot 1: 0.65 m wide with 0.03 m lines centred on its sides, so 0.65 / 2 - 0.015 - 0.381 / 2 = 0.1195 m
    # either side of a robot at its centre; its back line and the wall behind it are 0.1325 m away.
    obstacles = carlike.lot_obstacles(lot, [])
    target = lot.slot(1).poses["forward"].as_tuple()
    assert min_clearance_m(obstacles, np.array([target]), carlike.pioneer_vehicle(0.5)) == pytest.approx(0.1195)
    # 13 cm towards slot 2 the body overlaps the line between them: the lines are obstacles.
    moved = (target[0] + 0.13, target[1], target[2])
    assert min_clearance_m(obstacles, np.array([moved]), carlike.pioneer_vehicle(0.5)) == 0.0


def test_poses_split_into_one_drive_per_direction():
    poses = np.array([[0, 0, 0, 1], [0.1, 0, 0, 1], [0.2, 0, 0, -1], [0.1, 0, 0, -1], [0.0, 0, 0, 1],
                      [0.0, 0.1, 0, 1]], dtype=float)
    drives = carlike.segments(poses)
    assert [d.direction for d in drives] == [1, -1, 1]
    # Each drive starts where the last one stopped (the cusp).
    assert drives[0].points[-1].tolist() == [0.2, 0.0] and drives[1].points[0].tolist() == [0.2, 0.0]
    assert drives[1].points[-1].tolist() == [0.0, 0.0] and drives[2].points[-1].tolist() == [0.0, 0.1]
    assert all(isinstance(d, Drive) and d.speed_m_s is None for d in drives)
    with pytest.raises(ValueError):
        carlike.segments(np.zeros((1, 4)))


@pytest.mark.parametrize("radius, slot, way", [(0.5, 1, "backward"), (0.8, 5, "parallel")])
def test_a_hybrid_parking_keeps_the_radius_and_reverses_backwards(lot, radius, slot, way):
    run = carlike.park_hybrid(lot, slot, way, occupied_for(lot, slot, "others"), radius)
    assert run.success, run.failure
    target = lot.slot(slot).poses[way]
    last = run.trajectory.iloc[-1]
    assert math.hypot(last.x_m - target.x_m, last.y_m - target.y_m) <= 0.05
    assert abs(math.remainder(last.theta_rad - target.heading_rad, 2 * math.pi)) <= math.radians(5)
    # Never tighter than R (1 % for sampling the driven positions every 2 cm).
    curvature = carlike.driven_curvature(run.trajectory)
    assert len(curvature) > 10 and curvature.max() <= 1.02 / radius
    # Every reversing segment is driven backwards, every forward one forwards.
    tr = run.trajectory
    drives = run.manoeuvre.segments
    assert any(d.direction < 0 for d in drives)
    for i, d in enumerate(drives):
        v = tr.v_m_s[tr.segment == i].to_numpy()
        moving = v[np.abs(v) > 0.005]
        assert len(moving) and np.all(np.sign(moving) == d.direction), (i, d.direction)
    # A backward perpendicular parking needs one switch (in forwards, back into the slot); the driven speed
    # changes sign exactly as often as the route's direction does.
    record = carlike.hybrid_record(lot, slot, way, occupied_for(lot, slot, "others"), radius)
    assert record.extra["gear_switches"] == record.extra["driven_gear_switches"] == len(drives) - 1
    if way == "backward":
        assert record.extra["gear_switches"] == 1


def test_a_parking_that_fails_is_recorded_not_raised(lot):
    starved = HybridConfig(**{**carlike.LOT_HYBRID.__dict__, "max_expansions": 1})
    record = carlike.hybrid_record(lot, 5, "parallel", [], 0.8, hybrid=starved)
    assert not record.success and record.failure.startswith("Hybrid A*: expansion limit")
    assert record.labels == {"planner": "hybrid", "radius_m": 0.8}
    occupied_target = carlike.hybrid_record(lot, 3, "forward", [3], 0.5)
    assert not occupied_target.success and "occupied" in occupied_target.error
    wrong_way = carlike.hybrid_record(lot, 1, "parallel", [], 0.5)
    assert "ValueError" in wrong_way.error
    table = carlike.frame([record, occupied_target, wrong_way])
    assert list(table.planner) == ["hybrid"] * 3 and not table.success.any()
    assert len(carlike.failures(table)) == 3


def test_compare_labels_every_run_and_the_grid_run_is_the_mission_s(lot):
    from parking.mission.scenario import park
    from parking.studies.robot import with_radius

    records = carlike.compare(lot, radii_m=[0.5], pairs=[(14, "forward")])
    assert [(r.labels["planner"], r.labels["radius_m"]) for r in records] == [("grid", 0.5), ("hybrid", 0.5)]
    grid = records[0]
    again = park(lot, 14, "forward", occupied_for(lot, 14, "others"), config=with_radius(carlike.MissionConfig(), 0.5))
    assert grid.success == again.success and grid.metrics.driven_cm == again.metrics.driven_cm
    # The robot chapter's table: the grid plan with R = 0.5 does not park slot 14 forwards; Hybrid A* does.
    assert not grid.success and records[1].success
    with pytest.raises(ValueError):
        carlike.compare(lot, radii_m=[0])
    with pytest.raises(ValueError):
        carlike.compare(lot, planners=["rrt"])


def test_driven_curvature_of_a_circle_and_a_cusp():
    import pandas as pd

    # Forward along a circle of radius 0.5 m, then straight back in reverse: 2 /m, and no turn at the cusp.
    a = np.linspace(0.0, math.pi / 2, 200)
    arc = np.column_stack([0.5 * np.sin(a), 0.5 * (1 - np.cos(a))])
    back = arc[-1] + np.outer(np.linspace(0.0, 0.5, 100)[1:], [-1.0, 0.0])
    xy = np.vstack([arc, back])
    v = np.r_[np.full(len(arc), 0.2), np.full(len(back), -0.2)]
    tr = pd.DataFrame({"x_m": xy[:, 0], "y_m": xy[:, 1], "v_m_s": v})
    k = carlike.driven_curvature(tr)
    assert k.max() == pytest.approx(2.0, rel=0.01)
    assert np.sum(k < 0.01) >= 20          # the straight reverse stretch
    assert carlike.driven_gear_switches(tr) == 1


def test_timing_claims_pair_the_planners_by_parking():
    import pandas as pd

    rows = [dict(planner=p, radius_m=r, slot=s, way="forward", pgt_ms=ms * (10 if p == "hybrid" else 1))
            for p in ("grid", "hybrid") for r in (0.3, 0.8) for s, ms in ((1, 1.0), (4, 2.0), (11, 4.0))]
    rows[-1]["pgt_ms"], rows[-2]["pgt_ms"] = 4.0, 2.0   # hybrid at R = 0.8, slots 11 and 4: as fast as the grid
    times = pd.DataFrame([dict(round=r, case=c, pgt_ms=ms + r) for r in range(3)
                          for c, ms in (("Case1", 100.0), ("Case7", 998.0))])
    pgt, tpcap = carlike.timing_claims(pd.DataFrame(rows), times).values()
    assert pgt["R = 0.3 m"].median == 10.0 and pgt["R = 0.3 m"].verdict == "holds"
    assert pgt["R = 0.8 m"].median == 1.0 and pgt["R = 0.8 m"].verdict == "within the spread"    # on the bound
    assert tpcap["Case1"].verdict == "holds" and tpcap["Case7"].verdict == "within the spread"
    facts = carlike.timing_facts({"pgt": pgt, "tpcap": tpcap})
    assert facts["tpcap_under_second"].startswith("planning took under a second on 1 of 2 cases beyond three spreads")
    assert facts["tpcap_under_second"].endswith("the slowest, Case7, median 999 ms, IQR 998-1000 ms, n = 3")


def _eq10_by_walking(xy, step_m):
    """Eq. 10 the slow, obvious way: walk the polyline, and every step_m of arc length add the straight-line
    distance from the first point."""
    xy = [tuple(map(float, p)) for p in xy]
    total, walked, next_at = 0.0, 0.0, step_m
    for (x0, y0), (x1, y1) in zip(xy[:-1], xy[1:]):
        seg = math.hypot(x1 - x0, y1 - y0)
        while seg > 0 and next_at <= walked + seg + 1e-12:
            f = (next_at - walked) / seg
            x, y = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
            total += math.hypot(x - xy[0][0], y - xy[0][1])
            next_at += step_m
        walked += seg
    return total


def test_a_hybrid_parking_measures_eq10_on_its_planned_path_like_a_grid_parking(lot):
    # Both planners go through the one drive loop, so F_D on the planned path exists for Hybrid A* too: Eq. 10
    # on the Hybrid A* path, one lot pixel a step, as for the grid planner's smoothed path.
    hybrid = carlike.park_hybrid(lot, 1, "backward", occupied_for(lot, 1, "others"), 0.5)
    planned = hybrid.plan.result.poses[:, :2]
    assert math.isfinite(hybrid.metrics.f_d_path_m)
    assert hybrid.metrics.f_d_path_m == pytest.approx(_eq10_by_walking(planned, lot.camera.m_per_px), rel=1e-6)
    grid = carlike.grid_record(lot, 1, "backward", occupied_for(lot, 1, "others"), 0.5).run
    given = np.vstack([np.array(lot.start_pose)[:2], grid.plan.smoothed_m[1:]])  # the path segment 0 drove
    assert grid.metrics.f_d_path_m == pytest.approx(_eq10_by_walking(given, lot.camera.m_per_px), rel=1e-6)
