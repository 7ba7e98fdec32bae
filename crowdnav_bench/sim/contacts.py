"""Robot-pedestrian contacts and who caused them.

A benchmark should count what the robot does, not what the crowd does to it. Every contact is
measured at its first physics substep (pymunk's ``begin`` callback, before the contact impulse):
the robot's speed, each body's closing speed along the line between the two centres, and the
bearing of the pedestrian in the robot frame. It is then attributed by one rule, in the spirit
of nuPlan's at-fault collisions:

    robot-caused  iff  the robot closes faster than ``STOPPED_SPEED`` (0.1 m/s)
                       and (the pedestrian is in the robot's front sector, |bearing| <= 45 deg,
                            or the robot closes at least as fast as the pedestrian)

so a parked, creeping (< 0.1 m/s toward them) or retreating robot is never at fault, nor one run
into from the side or from behind by a pedestrian who closes faster; a robot that drives into
someone ahead of it is at fault, head-on included, whatever that person does (it can see them
and must stop). A contact that began pedestrian-caused becomes robot-caused at the first substep
in which the robot drives into that pedestrian by the same rule (a robot that pushes someone who
leaned on it while it stood). docs/evaluator.md states the rule for users.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from crowdnav_bench import fpmath

STOPPED_SPEED = 0.1  # m/s of closing speed below which the robot counts as having stopped
FRONT_SECTOR = math.radians(45.0)  # half-angle of the sector the robot is answerable for

ROBOT, PEDESTRIAN = "robot", "pedestrian"


def robot_at_fault(robot_closing: float, pedestrian_closing: float, bearing: float) -> bool:
    """The attribution rule of the module docstring."""
    if robot_closing <= STOPPED_SPEED:
        return False
    return abs(bearing) <= FRONT_SECTOR or robot_closing >= pedestrian_closing


@dataclass(frozen=True)
class Contact:
    """One robot-pedestrian contact, measured at its first substep (world frame, SI units)."""

    pedestrian: int  # index into the simulator's pedestrian arrays
    time: float  # s of simulated time at the substep
    position: tuple[float, float]  # the touching point, on the line between the centres
    robot_speed: float  # m/s, the robot's speed
    robot_closing: float  # m/s, the robot's velocity toward the pedestrian's centre
    pedestrian_closing: float  # m/s, the pedestrian's velocity toward the robot's centre
    bearing: float  # rad, direction of the pedestrian in the robot frame (0 ahead, + left)
    cause: str  # "robot" or "pedestrian"

    def to_dict(self) -> dict:
        return asdict(self)


def measure_contact(
    pedestrian: int,
    time: float,
    robot_xy: tuple[float, float],
    robot_yaw: float,
    robot_vel: tuple[float, float],
    ped_xy: tuple[float, float],
    ped_vel: tuple[float, float],
    robot_radius: float,
) -> Contact:
    """The `Contact` between the robot and one pedestrian from the bodies' states."""
    dx, dy = ped_xy[0] - robot_xy[0], ped_xy[1] - robot_xy[1]
    dist = math.hypot(dx, dy)
    if dist > 1e-12:
        nx, ny = dx / dist, dy / dist
    else:
        ny, nx = fpmath.sincos(robot_yaw)
    robot_closing = robot_vel[0] * nx + robot_vel[1] * ny
    pedestrian_closing = -(ped_vel[0] * nx + ped_vel[1] * ny)
    # fpmath, not libm: glibc picks an FMA or a plain atan2 by CPU, and a last-bit difference
    # at 45 degrees would flip the verdict (math.hypot and math.remainder are exact or CPython's).
    bearing = math.remainder(fpmath.atan2(ny, nx) - robot_yaw, 2.0 * math.pi)
    at_fault = robot_at_fault(robot_closing, pedestrian_closing, bearing)
    return Contact(
        pedestrian=int(pedestrian),
        time=round(float(time), 9),
        position=(robot_xy[0] + nx * robot_radius, robot_xy[1] + ny * robot_radius),
        robot_speed=math.hypot(robot_vel[0], robot_vel[1]),
        robot_closing=robot_closing,
        pedestrian_closing=pedestrian_closing,
        bearing=bearing,
        cause=ROBOT if at_fault else PEDESTRIAN,
    )
