# Interaction suite (docs/interaction_suite.md): blind corner.
# An L of two 2.5 m wide corridors: one east-west (x -4..10, y 0..2.5), one north-south
# (x 7.5..10, y 0..14). The robot drives east, turns left at the corner and drives north;
# people start 1-5 m past its goal in the north corridor and walk south round the corner
# and west. Walls hide each from the other until both are near the corner (some 6-9 s).
name: blind_corner
description: "Interaction suite: people come round a blind corner of 2.5 m wide corridors"
extent: {x: [-4.5, 10.5], y: [-0.5, 14.5]}
wall_thickness: 0.2
walls:
  - {points: [[-4.1, -0.1], [10.1, -0.1], [10.1, 14.1], [7.4, 14.1], [7.4, 2.6], [-4.1, 2.6],
              [-4.1, -0.1]]}
waypoints:
  west_end: {at: [-3.0, 1.25], radius: 1.0, wait: 1000}
groups:
  - {spawn: [8.75, 11.0], spread: [1.8, 4.0], weight: 1, route: [west_end]}
robot_start: [1.0, 1.25, 0.0]
route:
  - [8.75, 8.0]
interaction: {peds: [1, 2, 4], time_limit: 35}
