"""The physics world: a pymunk space built from the same :class:`~parking.lot.model.Lot` as the image.

Section 3 of the paper runs in VREP; this is its 2-D stand-in. Walls (the
outer square with its entrance gap, and the island curb) are static shapes,
every occupied slot holds a static parked car, and the painted slot lines
are sensor shapes: the robot passes over paint, and the world only counts
it. Collision handlers count every contact of the robot with a wall or a car
(pymunk's ``begin`` event: a new touch) and, separately, every time it
starts to overlap a slot line.

The world advances in fixed steps of :attr:`SimConfig.dt_s` (1/60 s by
default): wheel impulses first (:meth:`parking.sim.robot.Robot.apply_wheels`),
then ``Space.step``, which integrates the motion and resolves contacts.
:meth:`World.step` calls Chipmunk's ``cpSpaceStep`` directly, as
``Space.step`` does, and leaves pymunk's bookkeeping around it (objects added
or removed from callbacks, post-step callbacks, new bodies to check) to
``Space.step`` whenever there is any.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pymunk
from pymunk._chipmunk_cffi import lib as _cp

from parking.config import Pioneer3DX, RobotDynamics, SimConfig
from parking.sim.robot import ROBOT_COLLISION_TYPE, Robot
from parking.lot.model import Lot, Pose

WALL_COLLISION_TYPE = 2
CAR_COLLISION_TYPE = 3
LINE_COLLISION_TYPE = 4
# Query categories: paint is on a bit of its own, so range sensors can look through it.
LINE_CATEGORY = 0b10


@dataclass(frozen=True)
class Contact:
    """One new touch of the robot with something solid."""

    time_s: float
    what: str            # "wall" or "car"
    index: int           # wall index in lot.walls, or the slot number of the car
    x_m: float           # where the robot's centre was
    y_m: float


@dataclass
class WorldLog:
    contacts: list[Contact] = field(default_factory=list)
    line_crossings: int = 0
    lines_crossed: set[int] = field(default_factory=set)   # indices into lot.lines


class World:
    """A lot with parked cars in ``occupied`` and a Pioneer 3-DX at ``start_pose``."""

    def __init__(self, lot: Lot, occupied=(), start_pose: Pose | None = None,
                 robot: Pioneer3DX = Pioneer3DX(), dynamics: RobotDynamics = RobotDynamics(),
                 sim: SimConfig = SimConfig()):
        if not (0 < sim.dt_s <= 0.1):
            raise ValueError(f"dt_s must be in (0, 0.1] s; got {sim.dt_s}")
        occupied = lot.slot_numbers(occupied, "occupied")
        self.lot, self.occupied, self.sim = lot, occupied, sim
        self.time_s = 0.0
        self.log = WorldLog()
        space = self.space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = 20
        # pymunk's default slop (0.1) is meant for pixels; in metres it would let shapes sink 10 cm
        # into each other, more than a wall is thick.
        space.collision_slop = 0.001
        self._cp_space = space._space      # the Chipmunk space behind self.space
        self._what: dict[pymunk.Shape, tuple[str, int]] = {}
        for i, poly in enumerate(lot.walls):
            self._static(poly, WALL_COLLISION_TYPE, ("wall", i))
        self.car_shapes: dict[int, pymunk.Shape] = {}
        for n in occupied:
            self.car_shapes[n] = self._static(lot.car_polygon(n), CAR_COLLISION_TYPE, ("car", n))
        for i, poly in enumerate(lot.lines):
            shape = self._static(poly, LINE_COLLISION_TYPE, ("line", i))
            shape.sensor = True
            shape.filter = pymunk.ShapeFilter(categories=LINE_CATEGORY)
        self.robot = Robot(space, start_pose or lot.start_pose, robot, dynamics)
        space.on_collision(ROBOT_COLLISION_TYPE, WALL_COLLISION_TYPE, begin=self._contact)
        space.on_collision(ROBOT_COLLISION_TYPE, CAR_COLLISION_TYPE, begin=self._contact)
        space.on_collision(ROBOT_COLLISION_TYPE, LINE_COLLISION_TYPE, begin=self._line)

    def __getstate__(self) -> dict:
        # The Chipmunk pointer does not pickle; pymunk's space does, and gives it back.
        state = self.__dict__.copy()
        del state["_cp_space"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._cp_space = self.space._space

    def _static(self, poly, collision_type: int, what: tuple[str, int]) -> pymunk.Shape:
        shape = pymunk.Poly(self.space.static_body, [tuple(map(float, p)) for p in poly])
        shape.collision_type = collision_type
        shape.friction = 0.7
        shape.elasticity = 0.0
        self.space.add(shape)
        self._what[shape] = what
        return shape

    def _other(self, arbiter) -> tuple[str, int]:
        a, b = arbiter.shapes
        return self._what[b if a is self.robot.shape else a]

    def _contact(self, arbiter, space, data) -> None:
        what, index = self._other(arbiter)
        x, y, _ = self.robot.pose
        self.log.contacts.append(Contact(self.time_s, what, index, x, y))

    def _line(self, arbiter, space, data) -> None:
        self.log.line_crossings += 1
        self.log.lines_crossed.add(self._other(arbiter)[1])

    def step(self, left_rad_s: float, right_rad_s: float, state=None) -> None:
        """Command the wheels (rad/s) and advance the world by one time step.

        ``state`` is the robot's :meth:`~parking.sim.robot.Robot.state`, when the caller has just read it.
        """
        dt = self.sim.dt_s
        self.robot.apply_wheels(left_rad_s, right_rad_s, dt, state)
        space = self.space
        if space._bodies_to_check or space.threaded:
            space.step(dt)
        else:
            # Space.step without its Python bookkeeping, which has nothing to do here.
            space._locked = True
            try:
                _cp.cpSpaceStep(self._cp_space, dt)
            finally:
                space._locked = False
            if space._add_later or space._remove_later or space._post_step_callbacks or space._removed_shapes:
                self._finish_step()
        self.time_s += dt

    def _finish_step(self) -> None:
        """The end of pymunk's ``Space.step``: what callbacks added, removed or asked for after the step."""
        space = self.space
        space._removed_shapes.clear()
        space.add(*space._add_later)
        space._add_later.clear()
        removed = set()
        while space._remove_later:
            to_remove, _ = space._remove_later.popitem()
            if to_remove not in removed:
                removed.add(to_remove)
                space._remove(to_remove)
        for key in space._post_step_callbacks:
            space._post_step_callbacks[key](space)
        space._post_step_callbacks.clear()
