# crowdnav_bench world: cumberland. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: PEDSIM scenario cumberland_35.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: cumberland
description: Cumberland office floor
extent: {x: [1.8, 34.1], y: [0.5, 25.2]}
wall_thickness: 0.2
walls:
  - {points: [[2.3, 6.5], [19.9, 6.5], [19.9, 2.5], [23.6, 1], [29.3, 1], [33.6, 3.8], [33.6, 13.2], [26.2, 13.2], [26.2, 15.4], [31.4, 15.4], [31.4, 17.7], [28.5, 17.7], [28.5, 24.7], [24.3, 24.7], [24.3, 19.4], [8.6, 19.4], [8.6, 11.9], [5.5, 11.9], [5.5, 15.7], [2.3, 15.7], [2.3, 6.5]]}
  - {points: [[5.5, 11.9], [5.5, 9]]}
  - {points: [[8.6, 11.9], [8.6, 9]]}
  - {points: [[13.4, 16.5], [16.3, 16.5]]}
  - {points: [[13.4, 16.5], [13.4, 9]]}
  - {points: [[19, 16.5], [19.9, 16.5], [19.9, 9]]}
  - {points: [[13.4, 13.6], [19.9, 13.6]]}
  - {points: [[16.4, 13.6], [16.4, 9]]}
  - {points: [[25.3, 9.6], [25.3, 4.7]]}
  - {points: [[33.6, 10], [33, 10], [33, 11], [33.6, 11]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [7.4, 8.04], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [18.65, 8.05], radius: 0.35}}
  - {box: {center: [27.8, 7.2], size: [0.8, 0.6], yaw: 1.4}}
  - {disc: {center: [21.48, 12.82], radius: 0.35}}
waypoints:
  enter_westdoor: {at: [10, 17], radius: 3}
  enter_roomdoor: {at: [11, 8], radius: 3}
  enter_leftshow: {at: [20, 8], radius: 3}
  enter_rightshow: {at: [32, 12], radius: 3}
  enter_trashcan: {at: [31, 3], radius: 3}
  enter_northdoor: {at: [23, 18], radius: 3}
  enter_southdoor: {at: [22, 3], radius: 3}
groups:
  - {spawn: [11, 15], spread: [2.25, 5], weight: 10, route: [enter_westdoor, enter_roomdoor, enter_leftshow, enter_trashcan, enter_northdoor]}
  - {spawn: [22, 17], spread: [3, 3.5], weight: 9, route: [enter_northdoor, enter_leftshow, enter_southdoor, enter_trashcan]}
  - {spawn: [22.25, 4.25], spread: [3.5, 2.75], weight: 8, route: [enter_southdoor, enter_northdoor]}
  - {spawn: [29.5, 4.25], spread: [3.75, 2.5], weight: 8, route: [enter_rightshow, enter_trashcan, enter_southdoor, enter_leftshow]}
robot_start: [4, 8, 0]
route:
  - [14.55, 17.53]
  - [25.91, 12.08]
  - [15.55, 17.53]
  - [23.55, 7.53]
  - [18.51, 18.45]
  - [10.55, 8.03]
  - [22.55, 14.53]
  - [10.55, 8.03]
  - [24.98, 12.48]
  - [26.55, 2.03]
  - [21.55, 17.53]
  - [11, 8]
  - [23.55, 5.03]
  - [32, 12]
  - [26.55, 2.03]
  - [10.55, 8.03]
  - [23.55, 7.53]
  - [20.35, 17.21]
  - [23.55, 5.03]
  - [13.85, 7.9]
free_regions:
  - {x: [2.3, 33.6], y: [1, 24.7]}
