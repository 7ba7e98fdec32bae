# Interaction suite (docs/interaction_suite.md): crossing flow.
# A hall, 16 m x 24 m clear (x 0..16, y -4..20). The robot drives 13 m east along y = 8
# through a two-way flow of people walking a 3 m wide lane (x 6.5..9.5) north and south.
# Each half starts spread along the lane on its side of the robot's path (at least 2.5 m
# from it) and, reaching the lane's far end, re-enters where it started: the flow keeps up.
name: crossing_flow
description: "Interaction suite: the robot crosses a two-way flow of people at right angles"
extent: {x: [-0.5, 16.5], y: [-4.5, 20.5]}
wall_thickness: 0.2
walls:
  - {points: [[-0.1, -4.1], [16.1, -4.1], [16.1, 20.1], [-0.1, 20.1], [-0.1, -4.1]]}
waypoints:
  north_end: {at: [8.0, 19.0], radius: 1.0, sink: true}
  south_end: {at: [8.0, -3.0], radius: 1.0, sink: true}
groups:
  - {spawn: [8.0, 1.0], spread: [3.0, 9.0], weight: 1, route: [north_end]}
  - {spawn: [8.0, 15.0], spread: [3.0, 9.0], weight: 1, route: [south_end]}
robot_start: [1.5, 8.0, 0.0]
route:
  - [14.5, 8.0]
interaction: {peds: [8, 16, 32], time_limit: 30}
