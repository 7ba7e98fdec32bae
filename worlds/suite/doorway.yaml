# Interaction suite (docs/interaction_suite.md): doorway.
# A hall, 22 m x 8 m clear (x 0..22, y 0..8), split at x = 10 by a wall (0.2 m thick) with
# one door 1.2 m wide (y 3.4..4.6): too narrow for the robot and a person side by side. The
# robot drives 13 m east through it; people start 7-10 m east of the door and walk west
# through it to the west room's far corner, reaching the door when the robot does (6-8 s).
name: doorway
description: "Interaction suite: the robot and oncoming people share a 1.2 m door"
extent: {x: [-0.5, 22.5], y: [-0.5, 8.5]}
wall_thickness: 0.2
walls:
  - {points: [[-0.1, -0.1], [22.1, -0.1], [22.1, 8.1], [-0.1, 8.1], [-0.1, -0.1]]}
  - {points: [[10.0, -0.1], [10.0, 3.3]]}
  - {points: [[10.0, 4.7], [10.0, 8.1]]}
waypoints:
  west_corner: {at: [1.0, 7.0], radius: 1.0, wait: 1000}
groups:
  - {spawn: [18.5, 4.0], spread: [3.0, 5.0], weight: 1, route: [west_corner]}
robot_start: [2.0, 4.0, 0.0]
route:
  - [15.0, 4.0]
interaction: {peds: [1, 3, 6], time_limit: 35}
