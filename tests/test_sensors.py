"""Tests for parking.sim.sensors: one IR ray per slot, and the GPS / gyroscope pose sensor.

The slot rays are checked against the occupancy the world was built with
(the set given, not anything the world reports); the pose sensor against
the body's true pose and the noise level it was asked for.
"""

import math

import numpy as np
import pytest

from parking.lot.model import Pose
from parking.sim.sensors import PoseSensor, SlotRays, ray_endpoints
from parking.sim.world import World

ALL = tuple(range(1, 15))
PATTERNS = {
    "empty": (),
    "full": ALL,
    "odd": tuple(n for n in ALL if n % 2),
    "even": tuple(n for n in ALL if n % 2 == 0),
    "parallel only": (5, 6, 7, 8, 9, 10),
    "scenario 1": tuple(n for n in ALL if n not in (1, 5, 10)),
    "scenario 2": tuple(n for n in ALL if n not in (11, 12, 13)),
    "one": (14,),
    "random": tuple(int(n) for n in np.random.default_rng(7).choice(ALL, size=6, replace=False)),
}


@pytest.mark.parametrize("occupied", PATTERNS.values(), ids=PATTERNS.keys())
def test_rays_report_exactly_the_occupied_slots(lot, occupied):
    readings = SlotRays(World(lot, occupied)).read()
    assert sorted(readings) == list(ALL)
    assert {n for n, taken in readings.items() if taken} == set(occupied)


def test_ray_ends_lie_inside_the_slot_and_cross_its_middle(lot):
    for slot in lot.slots:
        (x0, y0), (x1, y1) = slot.polygon_m.min(axis=0), slot.polygon_m.max(axis=0)
        a, b = (np.array(p) for p in ray_endpoints(slot, lot.line_width_m))
        for p in (a, b):
            assert x0 < p[0] < x1 and y0 < p[1] < y1, f"slot {slot.number}: ray end {p} outside the slot"
        # Parallel to the opening, through the slot's centre, clear of the painted lines.
        mid = (a + b) / 2
        assert mid == pytest.approx([(x0 + x1) / 2, (y0 + y1) / 2])
        along_x = slot.opening in ("north", "south")
        assert (a[1] == b[1]) if along_x else (a[0] == b[0])
        width = (x1 - x0) if along_x else (y1 - y0)
        assert np.linalg.norm(b - a) == pytest.approx(width - 2 * lot.line_width_m)
        assert width - np.linalg.norm(b - a) > lot.line_width_m      # both ends past half a line


@pytest.mark.parametrize("number, way", [(2, "forward"), (6, "parallel"), (13, "backward")])
def test_the_robot_standing_in_a_slot_trips_its_ray(lot, number, way):
    pose = lot.slot(number).poses[way]
    readings = SlotRays(World(lot, (), start_pose=pose)).read()
    assert {n for n, taken in readings.items() if taken} == {number}


def test_paint_alone_does_not_trip_a_ray(lot):
    # An empty lot still has every line painted (sensor shapes): no ray may see them.
    world = World(lot, ())
    assert len(world.lot.lines) > 0
    assert not any(SlotRays(world).read().values())


def test_rays_read_the_world_afresh_each_time(lot):
    world = World(lot, (3,))
    rays = SlotRays(world)
    assert rays.read()[3] and not rays.read()[4]
    world.robot.body.position = lot.slot(4).centre_m
    world.space.reindex_shapes_for_body(world.robot.body)
    assert rays.read()[4]


# --------------------------------------------------------------------------- pose sensor


def world_with_robot_at(lot, pose):
    return World(lot, (), start_pose=pose)


def test_noise_free_pose_is_the_body_pose_exactly(lot):
    world = world_with_robot_at(lot, Pose(0.3, -1.2, 2.0))
    sensor = PoseSensor(world.robot)
    assert sensor.read() == (0.3, -1.2, 2.0)
    world.robot.body.position = (-1.234567, 0.987654)
    world.robot.body.angle = -2.5
    assert sensor.read() == (-1.234567, 0.987654, -2.5)
    assert sensor.read() == sensor.read()


def readings(lot, n, gps, gyro, seed):
    world = world_with_robot_at(lot, Pose(0.3, -1.2, 2.0))
    sensor = PoseSensor(world.robot, gps, gyro, seed)
    return np.array([sensor.read() for _ in range(n)])


def test_noisy_pose_is_seeded(lot):
    a = readings(lot, 50, 0.02, 0.05, seed=3)
    b = readings(lot, 50, 0.02, 0.05, seed=3)
    c = readings(lot, 50, 0.02, 0.05, seed=4)
    np.testing.assert_array_equal(a, b)
    assert np.all(a != c)
    assert len(np.unique(a[:, 0])) == 50                    # fresh noise on every read


def test_noisy_pose_has_the_asked_for_mean_and_spread(lot):
    n, gps, gyro = 4000, 0.02, 0.1
    r = readings(lot, n, gps, gyro, seed=11)
    truth = np.array([0.3, -1.2, 2.0])
    sigma = np.array([gps, gps, gyro])
    # The sample mean is within 5 standard errors of the truth; the spread within 10 % of sigma.
    assert np.all(np.abs(r.mean(axis=0) - truth) < 5 * sigma / math.sqrt(n))
    np.testing.assert_allclose(r.std(axis=0, ddof=1), sigma, rtol=0.1)
    # x, y and heading get independent noise.
    corr = np.corrcoef((r - truth).T)
    assert np.all(np.abs(corr[np.triu_indices(3, 1)]) < 0.1)


def test_gps_only_noise_leaves_the_heading_exact(lot):
    r = readings(lot, 100, 0.05, 0.0, seed=0)
    assert np.all(r[:, 2] == 2.0)
    assert r[:, 0].std() > 0.02


@pytest.mark.parametrize("gps, gyro, name", [(-0.01, 0.0, "gps_sigma_m"), (0.0, -1e-9, "gyro_sigma_rad"),
                                             (math.nan, 0.0, "gps_sigma_m"), (0.0, math.inf, "gyro_sigma_rad")])
def test_bad_sigma_raises(lot, gps, gyro, name):
    world = World(lot, ())
    with pytest.raises(ValueError, match=name):
        PoseSensor(world.robot, gps, gyro)
