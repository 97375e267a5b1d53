"""The sonar emergency stop, backing out and re-planning when a slot ray lies, and physics stability."""

import math
import pytest

import parking
from parking.config import MissionConfig, SafetyConfig, SimConfig
from parking.lot.model import Pose
from parking.sim.sensors import SONAR_BEAM_RADIUS_M, SonarRing
from parking.sim.world import World


def test_sonar_ranges_match_the_geometry(lot):
    # Facing north from the north aisle's centre line towards a car parked in slot 2.
    x = float(lot.slot(2).centre_m[0])
    world = World(lot, [2], Pose(x, 1.235, math.pi / 2))
    sonar = SonarRing(world, max_range_m=2.0)
    car_south_face = float(lot.car_polygon(2)[:, 1].min())
    robot_front = 1.235 + parking.Pioneer3DX().length_m / 2
    # The +-10 degree sonars sit on the front face and look 10 degrees off the heading.
    slant = math.cos(math.radians(10))
    expected = (car_south_face - robot_front - SONAR_BEAM_RADIUS_M) / slant
    assert sonar.nearest_ahead(+1, 10) == pytest.approx(expected, abs=1e-3)
    # Behind: the island curb's north face at y = 0.05.
    behind = (1.235 - parking.Pioneer3DX().length_m / 2 - 0.05 - SONAR_BEAM_RADIUS_M) / slant
    assert sonar.nearest_ahead(-1, 10) == pytest.approx(behind, abs=1e-3)
    # Paint does not echo: with no car, nothing within range ahead but the outer wall.
    empty = SonarRing(World(lot, [], Pose(x, 1.235, math.pi / 2)), max_range_m=2.0)
    wall = (lot.interior_m[3] - robot_front - SONAR_BEAM_RADIUS_M) / slant
    assert empty.nearest_ahead(+1, 10) == pytest.approx(wall, abs=1e-3)


@pytest.mark.parametrize("free, faults, expected_slot", [
    ([5, 10], {1: False}, 5),           # perpendicular, forward in: the front sonars see the car
    ([12, 13], {11: False}, 12),
    ([10], {5: False, 6: False}, 10),   # parallel, reversing in: the rear sonars see it; twice in a row
    ([14], {8: False}, 14),
])
def test_a_lying_ray_stops_the_robot_before_contact_and_it_parks_elsewhere(lot, free, faults, expected_slot):
    result = parking.run_scenario(lot, free, ray_faults=faults)
    assert result.found_occupied == sorted(faults)
    assert result.slot == expected_slot and result.run.success
    assert len(result.attempts) == len(faults) + 1
    for attempt in result.attempts[:-1]:
        assert attempt.emergency_stop.startswith("sonar: obstacle")
        assert attempt.stopped_in_segment >= 1          # inside the manoeuvre, not on the way there
    assert sum(a.metrics.contacts for a in result.attempts) == 0
    assert result.run.metrics.contacts == 0


def test_without_the_sonar_the_same_lie_ends_in_a_collision(lot):
    """The fault is real: with the emergency stop switched off, the robot drives into the parked car."""
    config = MissionConfig(safety=SafetyConfig(sonar=False))
    result = parking.run_scenario(lot, [5, 10], ray_faults={1: False}, config=config)
    assert result.slot == 1
    assert any(c.what == "car" and c.index == 1 for c in result.run.contacts)


def test_lot_reported_full_after_the_only_free_slot_turns_out_taken(lot):
    result = parking.run_scenario(lot, [], ray_faults={3: False})
    assert result.slot is None and result.found_occupied == [3]
    assert result.attempts[0].metrics.contacts == 0


@pytest.mark.parametrize("number, way", [(2, "forward"), (9, "parallel"), (14, "backward")])
def test_same_parking_from_1_30_to_1_240_s(lot, number, way):
    occupied = [s.number for s in lot.slots if s.number != number]
    finals = []
    for dt in (1 / 30, 1 / 60, 1 / 120, 1 / 240):
        run = parking.park(lot, number, way, occupied=occupied, config=MissionConfig(sim=SimConfig(dt_s=dt)))
        assert run.success, (dt, run.failure)
        last = run.trajectory.iloc[-1]
        finals.append((last.x_m, last.y_m, run.metrics.final_heading_error_deg))
    for x, y, _ in finals[1:]:
        assert math.hypot(x - finals[0][0], y - finals[0][1]) <= 0.01
