# Interaction suite (docs/interaction_suite.md): overtaking a slower group.
# A hall, 24 m x 4 m clear (x 0..24, y 0..4). A group strolls east at 0.4-0.6 m/s, starting
# 3-6 m ahead of the robot, which drives 16.5 m east at up to 1 m/s: it catches up after
# 5-10 s and must pass them in the 4 m width, or follow (about 28 s to the goal).
name: overtaking
description: "Interaction suite: the robot overtakes a slow group in a 4 m wide hall"
extent: {x: [-0.5, 24.5], y: [-0.5, 4.5]}
wall_thickness: 0.2
walls:
  - {points: [[-0.1, -0.1], [24.1, -0.1], [24.1, 4.1], [-0.1, 4.1], [-0.1, -0.1]]}
waypoints:
  east_end: {at: [23.0, 2.0], radius: 1.5, wait: 1000}
groups:
  - {spawn: [6.0, 2.0], spread: [3.0, 3.0], weight: 1, route: [east_end], speed: [0.4, 0.6]}
robot_start: [1.5, 2.0, 0.0]
route:
  - [18.0, 2.0]
interaction: {peds: [2, 4, 6], time_limit: 45}
