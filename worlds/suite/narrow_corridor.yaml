# Interaction suite (docs/interaction_suite.md): narrow corridor with oncoming people.
# A corridor 2 m wide (x -4..20, y 0..2): a person (0.6 m) and the robot (0.4 m) pass with
# 1 m to share between them and the walls. The robot drives 13 m east; people start 1.5-5.5 m
# past its goal and walk west toward it, to the corridor's far west end. They meet after
# some 6 s.
name: narrow_corridor
description: "Interaction suite: people walk toward the robot in a 2 m wide corridor"
extent: {x: [-4.5, 20.5], y: [-0.5, 2.5]}
wall_thickness: 0.2
walls:
  - {points: [[-4.1, -0.1], [20.1, -0.1], [20.1, 2.1], [-4.1, 2.1], [-4.1, -0.1]]}
waypoints:
  west_end: {at: [-3.0, 1.0], radius: 1.0, wait: 1000}
groups:
  - {spawn: [17.5, 1.0], spread: [4.0, 1.2], weight: 1, route: [west_end]}
robot_start: [1.0, 1.0, 0.0]
route:
  - [14.0, 1.0]
interaction: {peds: [1, 2, 4], time_limit: 35}
