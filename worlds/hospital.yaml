# crowdnav_bench world: hospital. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: the hospital has no PEDSIM scenario; waypoints and groups are this project's own.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: hospital
description: 'Hospital floor: corridor, four rooms, two wards'
extent: {x: [-10.6, 10.4], y: [-11.3, 9.7]}
wall_thickness: 0.15
walls:
  - {points: [[9.9005, -10.7193], [-10.0995, -10.7193]]}
  - {points: [[9.8255, -10.7943], [9.8254, 9.2057]]}
  - {points: [[-6.0781, -2.736], [-6.0781, -10.736]]}
  - {points: [[-2.2281, -2.736], [-2.2281, -10.736]]}
  - {points: [[1.6219, -2.736], [1.6219, -10.736]]}
  - {points: [[9.9101, -2.848], [3.9101, -2.848]]}
  - {points: [[-10.0166, -2.848], [-8.0166, -2.848]]}
  - {points: [[-6.1531, -2.811], [-4.1531, -2.811]]}
  - {points: [[-2.3031, -2.811], [-0.3031, -2.811]]}
  - {points: [[-9.9703, 1.0842], [-1.9703, 1.0842]]}
  - {points: [[2.0327, 1.1674], [2.0326, 9.1674]]}
  - {points: [[5.7823, 0.9848], [9.7823, 0.9848]]}
  - {points: [[9.9005, 9.1307], [-10.0995, 9.1307]]}
  - {points: [[-10.0245, 9.2057], [-10.0246, -10.7943]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [1.23, -1.25], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [-0.01, 2.01], radius: 0.35}}
  - {box: {center: [-2.37, 3.95], size: [0.8, 0.6], yaw: 1.4}}
waypoints:
  corridor_west: {at: [-8.5, -0.9], radius: 1.5}
  corridor_mid: {at: [0, -0.9], radius: 1.5}
  corridor_east: {at: [8.5, -0.9], radius: 1.5}
  room1: {at: [-8, -6.5], radius: 1.5}
  room2: {at: [-4.2, -6.5], radius: 1.5}
  room3: {at: [-0.3, -6.5], radius: 1.5}
  room4: {at: [6, -6.5], radius: 1.5}
  ward_nw: {at: [-6, 5], radius: 1.5}
  ward_ne: {at: [6, 5], radius: 1.5}
  door_r1: {at: [-7.1, -2.8], radius: 1}
  door_r2: {at: [-3.2, -2.8], radius: 1}
  door_r3: {at: [0.65, -2.8], radius: 1}
  door_r4: {at: [2.75, -2.8], radius: 1}
  door_nw: {at: [0, 0.2], radius: 1}
  door_ne: {at: [3.9, 0.2], radius: 1}
groups:
  - {spawn: [-4, -0.9], spread: [4, 2.65], weight: 9, route: [corridor_west, corridor_east]}
  - {spawn: [6, -6.5], spread: [3, 3], weight: 7, route: [room4, door_r4, door_ne, ward_ne, door_ne, door_r4]}
  - {spawn: [-6, 5], spread: [3, 3], weight: 7, route: [ward_nw, door_nw, corridor_mid, door_r1, room1, door_r1, corridor_mid, door_nw]}
  - {spawn: [-4.2, -6.5], spread: [2.5, 3], weight: 5, route: [room2, door_r2, door_r3, room3, door_r3, door_r2]}
  - {spawn: [6, 5], spread: [3, 3], weight: 7, route: [ward_ne, door_ne, door_nw, ward_nw, door_nw, door_ne]}
robot_start: [-8.5, -0.9, 0]
route:
  - [6.01, -8.61]
  - [-7.93, -0.11]
  - [4.35, -4.45]
  - [-7.14, 7.4]
  - [-7.1, -2.8]
  - [7.28, 2.83]
  - [-7.16, 6.35]
  - [6, -6.5]
  - [-8, -6.5]
  - [3.9, 0.2]
  - [-5.71, 4.26]
  - [6.6, 5.52]
  - [-4.85, 4.27]
  - [4.08, 3.02]
  - [-4.5, 6.11]
  - [3.9, 0.2]
  - [-8.51, 6.07]
  - [-7.93, -0.11]
  - [4.35, -4.45]
  - [-7.47, -9.23]
free_regions:
  - {x: [-10.1, 9.9], y: [-10.8, 9.2]}
