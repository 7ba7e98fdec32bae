# Interaction suite (docs/interaction_suite.md): frontal approach.
# A hall, 24 m x 8 m clear (x -4..20, y 0..8). The robot drives 12 m east along its middle;
# people start 1-5 m past its goal and walk west toward it, head on, to stand at the far
# west end, behind the robot's start. They meet about half-way (after some 6 s).
name: frontal_approach
description: "Interaction suite: people walk head-on toward the robot down a 8 m wide hall"
extent: {x: [-4.5, 20.5], y: [-0.5, 8.5]}
wall_thickness: 0.2
walls:
  - {points: [[-4.1, -0.1], [20.1, -0.1], [20.1, 8.1], [-4.1, 8.1], [-4.1, -0.1]]}
waypoints:
  west_end: {at: [-3.0, 4.0], radius: 1.5, wait: 1000}
groups:
  - {spawn: [17.0, 4.0], spread: [4.0, 3.0], weight: 1, route: [west_end]}
robot_start: [2.0, 4.0, 0.0]
route:
  - [14.0, 4.0]
interaction: {peds: [2, 6, 12], time_limit: 30}
