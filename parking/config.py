"""Frozen configuration records with units in their names.

Every result records ``dataclasses.asdict`` of the configuration that made it,
so a table can always be traced back to the numbers behind it.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Pioneer3DX:
    """Dimensions of the Pioneer 3-DX used in the paper.

    Body length, width and wheel diameter and the swing radius are from the
    Adept MobileRobots "Pioneer 3-DX" datasheet (455 x 381 x 237 mm body,
    195 mm drive wheels, 26.7 cm swing radius). The axle track of 0.33 m is
    the wheel separation used by the public Gazebo and Webots models of the
    robot (2 x 0.165 m); Webots' documentation lists the body as 485 mm long
    including its bumpers, which still fits inside the swing circle.
    """

    length_m: float = 0.455
    width_m: float = 0.381
    wheel_radius_m: float = 0.0975
    axle_track_m: float = 0.33
    # Radius of the circle, centred on the point the robot turns about, that
    # contains the whole body in every heading: a disc of this radius is the
    # robot's footprint for planning when it may turn on the spot.
    swing_radius_m: float = 0.267


@dataclass(frozen=True)
class PlannerConfig:
    """How the occupancy grid is turned into configuration space."""

    # Margin added to the swing radius so that a path exactly on the edge of
    # configuration space still leaves a little air between robot and paint.
    clearance_m: float = 0.03

    def inflation_radius_m(self, robot: Pioneer3DX = Pioneer3DX()) -> float:
        return robot.swing_radius_m + self.clearance_m
