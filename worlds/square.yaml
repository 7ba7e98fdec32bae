# crowdnav_bench world: square. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: PEDSIM scenario new_35_v1.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: square
description: Open square with shops and kiosks
extent: {x: [0, 27.5], y: [0, 30]}
wall_thickness: 0.2
walls:
  - {points: [[0.5, 0.5], [27, 0.5], [27, 29.5], [0.5, 29.5], [0.5, 0.5]]}
  - {points: [[10, 22], [15, 22], [15, 25], [10, 25], [10, 22]]}
  - {points: [[18, 10], [20, 10], [20, 12], [18, 12], [18, 10]]}
  - {points: [[8, 10], [10, 10], [10, 12], [8, 12], [8, 10]]}
  - {points: [[15, 16], [17, 19]]}
  - {points: [[15, 3.5], [15, 5], [20, 5], [20, 3.5]]}
  - {points: [[25, 24.5], [27, 24.5]]}
  - {points: [[25, 24.5], [25, 26.5], [27, 26.5]]}
  - {points: [[25, 14.5], [27, 14.5]]}
  - {points: [[25, 14.5], [25, 17.5], [27, 17.5]]}
  - {points: [[0.5, 10], [1.5, 10], [1.5, 17], [0.5, 17]]}
  - {points: [[7, 3.5], [27, 3.5]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [2.34, 8.44], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [11.6, 13.4], radius: 0.35}}
  - {box: {center: [14.6, 13.5], size: [0.8, 0.6], yaw: 1.4}}
  - {disc: {center: [16.25, 21.05], radius: 0.35}}
  - {box: {center: [11.95, 7.55], size: [0.8, 0.6], yaw: 2.8}}
  - {disc: {center: [13.79, 16.99], radius: 0.35}}
  - {box: {center: [4.79, 10.89], size: [0.8, 0.6], yaw: 1.06}}
  - {disc: {center: [9.05, 15.05], radius: 0.35}}
waypoints:
  bookshop_entry: {at: [23, 5], radius: 3}
  bookshop_exit: {at: [23, 22], radius: 3}
  coffee_entry: {at: [7, 22], radius: 3}
  coffee_exit: {at: [6, 5], radius: 3}
  enter_northwest: {at: [3, 26.5], radius: 3}
  enter_southwest: {at: [3, 5], radius: 3}
  enter_northeast: {at: [20, 26.5], radius: 3}
  enter_southeast: {at: [20, 5.5], radius: 3}
  enter_middlewall: {at: [18, 17], radius: 3}
  enter_lowerwall: {at: [8.97, 9.48], radius: 3}
  info_desk: {at: [20, 15], radius: 1}
groups:
  - {spawn: [22, 23], spread: [1.75, 4], weight: 6, route: [bookshop_exit, bookshop_entry, coffee_entry, coffee_exit]}
  - {spawn: [4, 27], spread: [3, 3.5], weight: 9, route: [enter_northwest, enter_northeast, enter_southeast, enter_southwest]}
  - {spawn: [23, 6], spread: [3, 3.5], weight: 9, route: [enter_southeast, enter_northeast, enter_northwest, enter_southwest]}
  - {spawn: [8, 8.5], spread: [3, 1.75], weight: 4, route: [enter_lowerwall, enter_middlewall]}
  - {spawn: [20, 18], spread: [2, 2.5], weight: 4, route: [info_desk, enter_middlewall, enter_lowerwall]}
  - {spawn: [23, 24], spread: [1.75, 2], weight: 3, route: [coffee_entry, coffee_exit, bookshop_entry, bookshop_exit]}
robot_start: [1, 1, 0]
route:
  - [5.65, 15.05]
  - [20.65, 23.83]
  - [4.65, 20.05]
  - [18.15, 7.65]
  - [5.57, 12.81]
  - [21.15, 16.05]
  - [5.65, 15.05]
  - [20.15, 21.05]
  - [7, 22]
  - [19.15, 21.75]
  - [19.15, 7.55]
  - [6, 5]
  - [18.15, 7.65]
  - [23, 22]
  - [12.15, 15.35]
  - [4.55, 4.29]
  - [9.15, 17.05]
  - [20, 15]
  - [3.15, 13.05]
  - [18, 17]
free_regions:
  - {x: [0.5, 27], y: [0.5, 29.5]}
