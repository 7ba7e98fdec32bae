# Interaction suite (docs/interaction_suite.md): a standing group to pass.
# A hall, 16 m x 8 m clear (x 0..16, y 0..8). A group stands on the robot's straight path,
# half-way (spawned in x 7..9, y 3..5; the spawner grows the square for a large group). The
# prior map does not know them: the global plan runs through them. The robot drives 13 m
# east and must go round, with some 2.5 m free on either side.
name: standing_group
description: "Interaction suite: a group stands in the middle of the robot's way"
extent: {x: [-0.5, 16.5], y: [-0.5, 8.5]}
wall_thickness: 0.2
walls:
  - {points: [[-0.1, -0.1], [16.1, -0.1], [16.1, 8.1], [-0.1, 8.1], [-0.1, -0.1]]}
groups:
  - {spawn: [8.0, 4.0], spread: [2.0, 2.0], weight: 1, route: []}
robot_start: [1.5, 4.0, 0.0]
route:
  - [14.5, 4.0]
interaction: {peds: [3, 6, 10], time_limit: 30}
