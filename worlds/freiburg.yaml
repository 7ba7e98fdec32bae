# crowdnav_bench world: freiburg. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: PEDSIM scenario freiburg_35.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: freiburg
description: Freiburg building floor with diagonal walls
extent: {x: [-0.5, 27], y: [2.7, 27.2]}
wall_thickness: 0.2
walls:
  - {points: [[15.6, 3.2], [24, 8.6], [24.5, 8], [26.5, 9.2], [15.3, 26.7], [12.6, 25.2], [12, 26.1], [8.2, 26], [8.2, 18.5], [0, 18.5], [15.6, 3.2]]}
  - {points: [[13, 8.3], [14.1, 9.9], [12.8, 11.2], [13.7, 12.6], [12.7, 13.4], [11.7, 11.8], [10.8, 12.6], [9.8, 11], [13, 8.3]]}
  - {points: [[15.2, 8.4], [16.4, 8.4], [16.4, 14.8], [15, 14.8], [15, 13.8], [15.8, 13.8], [15.8, 9.5], [15.2, 9.5], [15.2, 8.4]]}
  - {points: [[21.4, 10.8], [21.4, 12.2], [20, 12.2], [20, 10.8], [21.4, 10.8]]}
  - {points: [[8.5, 15.8], [8.5, 17.2], [5, 17.2], [5, 15.8], [8.5, 15.8]]}
  - {points: [[15.3, 18.2], [16.4, 18.2], [16.4, 21.3], [10.3, 21.3], [10.3, 18.2], [13.1, 18.2], [13.1, 20], [15.3, 20], [15.3, 18.2]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [16.21, 16.12], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [9.45, 13.5], radius: 0.35}}
  - {box: {center: [18.54, 11.7], size: [0.8, 0.6], yaw: 1.4}}
  - {disc: {center: [19.83, 16.19], radius: 0.35}}
waypoints:
  enter_westdoor: {at: [15.93, 4.03], radius: 3}
  enter_eastdoor: {at: [25.38, 9.12], radius: 3}
  enter_eastroom: {at: [18.5, 20], radius: 3}
  enter_westroom: {at: [8.22, 11.18], radius: 3}
  enter_southdoor: {at: [18, 6.5], radius: 3}
  enter_northroom: {at: [12, 15], radius: 3}
  enter_northwestdoor: {at: [9, 25], radius: 3}
  enter_northeastdoor: {at: [16.18, 24.38], radius: 3}
  northwest_room: {at: [2.18, 17.12], radius: 1}
  south_middleroom1: {at: [13.62, 11.12], radius: 1}
  south_middleroom2: {at: [14.5, 11], radius: 1}
groups:
  - {spawn: [20.25, 9.25], spread: [4.5, 1.75], weight: 7, route: [enter_eastdoor, enter_eastroom, enter_westroom, enter_westdoor]}
  - {spawn: [14.5, 22.75], spread: [4, 1.75], weight: 6, route: [enter_eastroom, enter_southdoor, enter_eastdoor]}
  - {spawn: [12, 16], spread: [3.5, 2], weight: 6, route: [enter_northroom, enter_northwestdoor, enter_northeastdoor, enter_eastroom]}
  - {spawn: [20, 14], spread: [3.5, 2.25], weight: 7, route: [enter_eastdoor, enter_southdoor, enter_eastroom, enter_westroom, enter_northroom, enter_eastroom]}
  - {spawn: [18, 18], spread: [1.75, 4], weight: 6, route: [enter_eastroom, enter_northroom, enter_westroom, enter_westdoor, enter_eastdoor]}
  - {spawn: [3.25, 17.25], spread: [1.5, 1], weight: 1, route: [northwest_room]}
  - {spawn: [14.75, 11.25], spread: [1, 1.5], weight: 1, route: [south_middleroom1]}
  - {spawn: [14.75, 11.25], spread: [1, 1.5], weight: 1, route: [south_middleroom2]}
robot_start: [3, 17, 0]
route:
  - [10.43, 22.6]
  - [14.32, 11.41]
  - [24.63, 10.1]
  - [14.53, 17.4]
  - [16.18, 5.52]
  - [16.43, 23]
  - [12.26, 14.5]
  - [22.43, 13.6]
  - [14.5, 11]
  - [10.43, 22.6]
  - [13.63, 6.2]
  - [15.95, 22.21]
  - [7.33, 14.7]
  - [18.5, 20]
  - [15.63, 4.8]
  - [16.43, 23]
  - [22.43, 13.6]
  - [11.93, 14.77]
  - [18.93, 6.6]
  - [18.45, 19.77]
free_regions:
  - {x: [0, 26.5], y: [3.2, 26.7]}
