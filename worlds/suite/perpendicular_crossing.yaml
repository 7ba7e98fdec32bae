# Interaction suite (docs/interaction_suite.md): perpendicular crossing.
# A hall, 16 m x 20 m clear (x 0..16, y -4..16). The robot drives 13 m east along y = 8;
# people start 7-11 m to its right (south) of its path, around x = 8, and walk north across
# it, reaching it after some 5.5-8.5 s, when the robot is near x = 8 too.
name: perpendicular_crossing
description: "Interaction suite: people cross the robot's path at right angles, from its right"
extent: {x: [-0.5, 16.5], y: [-4.5, 16.5]}
wall_thickness: 0.2
walls:
  - {points: [[-0.1, -4.1], [16.1, -4.1], [16.1, 16.1], [-0.1, 16.1], [-0.1, -4.1]]}
waypoints:
  north_end: {at: [8.0, 15.0], radius: 1.0, wait: 1000}
groups:
  - {spawn: [8.0, -1.0], spread: [2.0, 4.0], weight: 1, route: [north_end]}
robot_start: [1.5, 8.0, 0.0]
route:
  - [14.5, 8.0]
interaction: {peds: [1, 3, 6], time_limit: 30}
