# crowdnav_bench world: lobby. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: PEDSIM scenario eng_hall_35_new (walls, waypoints, groups); furniture kept as walls.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: lobby
description: Engineering-building lobby (DRL-VO/CrowdSurfer training world)
extent: {x: [-0.5, 32], y: [-0.5, 24.5]}
wall_thickness: 0.2
walls:
  - {points: [[0, 0], [0, 24], [3, 24], [3, 20], [4, 20], [4, 19], [5, 19], [5, 18], [6, 18], [6, 19], [13, 19], [13, 24], [15, 24], [15, 21], [16.5, 21], [16.5, 21.5], [17.5, 21.5], [17.5, 21], [19, 21], [19, 21.5], [20, 21.5], [20, 21], [21.5, 21], [21.5, 21.5], [22.5, 21.5], [22.5, 21], [26.5, 21], [26.5, 19], [26, 19], [26, 16], [23.5, 16], [23.5, 14], [23, 14], [23, 13], [23.5, 13], [23.5, 12], [31.5, 12], [31.5, 8], [17.5, 8], [17.5, 5], [11, 5], [11, 8], [8.5, 8], [8.5, 0], [0, 0]]}
  - {points: [[2.75, 11.75], [3.25, 11.75], [3.25, 12.25], [2.75, 12.25], [2.75, 11.75]]}
  - {points: [[7, 11], [8, 11]]}
  - {points: [[7, 11], [7, 12.7], [8, 12.7]]}
  - {points: [[8.75, 11.75], [9.25, 11.75], [9.25, 12.25], [8.75, 12.25], [8.75, 11.75]]}
  - {points: [[11, 12], [12.7, 12]]}
  - {points: [[11, 13], [11.5, 13]]}
  - {points: [[11, 13], [11, 13.5], [11.5, 13.5]]}
  - {points: [[12.5, 14.5], [12.5, 15], [13, 15], [13, 14.5]]}
  - {points: [[13.5, 13], [14, 13], [14, 13.5], [13.5, 13.5]]}
  - {points: [[17, 12], [18.7, 12]]}
  - {points: [[16.5, 13], [17, 13]]}
  - {points: [[16.5, 13], [16.5, 13.5], [17, 13.5]]}
  - {points: [[18, 14.5], [18, 15], [18.5, 15], [18.5, 14.5]]}
  - {points: [[19, 13], [19.5, 13], [19.5, 13.5], [19, 13.5]]}
  - {points: [[20, 11.5], [20.5, 11.5], [20.5, 12], [20, 12], [20, 11.5]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [5.25, 6.16], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [16.47, 15.85], radius: 0.35}}
  - {box: {center: [26.01, 10.49], size: [0.8, 0.6], yaw: 1.4}}
  - {disc: {center: [15.65, 11.26], radius: 0.35}}
waypoints:
  enter_westdoor: {at: [3, 16], radius: 3}
  enter_lift: {at: [25.98, 19.98], radius: 3}
  left_hall: {at: [30, 9], radius: 3}
  enter_restroom: {at: [14, 22], radius: 3}
  enter_classroom: {at: [16, 6], radius: 3}
  bookshop_entry: {at: [25, 9], radius: 3}
  bookshop_exit: {at: [24.98, 20.48], radius: 3}
  coffee_entry: {at: [3, 17], radius: 3}
  coffee_exit: {at: [3, 10], radius: 3}
groups:
  - {spawn: [2, 9.25], spread: [3, 3.5], weight: 9, route: [bookshop_entry, bookshop_exit, coffee_entry, coffee_exit]}
  - {spawn: [22, 19.5], spread: [5.25, 1.75], weight: 8, route: [coffee_entry, coffee_exit, bookshop_entry, bookshop_exit]}
  - {spawn: [18, 19], spread: [2.25, 2.5], weight: 5, route: [coffee_entry, bookshop_exit]}
  - {spawn: [29.75, 10], spread: [2.25, 2.5], weight: 5, route: [left_hall, coffee_exit]}
  - {spawn: [2, 15], spread: [2, 2.5], weight: 4, route: [enter_lift, enter_westdoor]}
  - {spawn: [14.5, 15.25], spread: [2, 2.5], weight: 4, route: [enter_restroom, enter_classroom]}
robot_start: [1, 1, 0]
route:
  - [9.46, 10.38]
  - [20.82, 13.06]
  - [10.3, 16.32]
  - [21.19, 14.79]
  - [9.25, 17.38]
  - [21.05, 13.8]
  - [7.19, 15.75]
  - [23.46, 9.42]
  - [11.45, 17.81]
  - [4.37, 10.09]
  - [14.54, 17.74]
  - [3, 16]
  - [20.62, 17.9]
  - [30, 9]
  - [12.57, 10.95]
  - [5.2, 4.09]
  - [14.68, 18.74]
  - [3, 17]
  - [20.62, 17.9]
  - [16, 6]
free_regions:
  - {x: [0, 31.5], y: [0, 24]}
