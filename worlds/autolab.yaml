# crowdnav_bench world: autolab. Schema: docs/worlds.md.
# Wall geometry: the original Gazebo/PEDSIM world's wall segments, chained into polylines;
# segments lying inside another collinear segment were dropped (no change to the shape).
# Pedestrians: PEDSIM scenario autolab_35_v1.
# Spawn rectangles were enlarged (and moved where needed) to hold a 55-person crowd;
# waypoints in or against a wall were moved to the nearest free spot.
# Route: 20 goals, every leg 10-20 m of global path (python scripts/make_routes.py --measure).
# unmapped_obstacles sit on route legs for the changing-map experiment.
name: autolab
description: Autolab office floor
extent: {x: [-1, 24.1], y: [0.5, 21.5]}
wall_thickness: 0.2
walls:
  - {points: [[11.6, 5.7], [11.6, 1], [15.2, 1], [15.2, 5.7]]}
  - {points: [[14.5, 5.7], [23.6, 5.7], [23.6, 9.4], [17.6, 9.4], [17.6, 21], [-0.5, 21], [-0.5, 6.5], [10.4, 6.5], [10.4, 5.7], [11.9, 5.7]]}
  - {points: [[14.5, 11.8], [17.6, 11.8]]}
  - {points: [[11.6, 15.4], [11.6, 11.8], [12, 11.8]]}
  - {points: [[11.6, 15.4], [17.6, 15.4]]}
  - {points: [[11.6, 21], [11.6, 17.2]]}
  - {points: [[11.6, 17.8], [8.5, 17.8]]}
  - {points: [[5.3, 17.8], [5.9, 17.8]]}
  - {points: [[5.6, 21], [5.6, 17.8]]}
  - {points: [[-0.5, 17.8], [2.8, 17.8]]}
  - {points: [[4.4, 13.5], [6.8, 13.5]]}
  - {points: [[4.4, 11], [6.8, 11]]}
  - {points: [[5.6, 13.5], [5.6, 11]]}
obstacles: []
unmapped_obstacles:
  - {box: {center: [7.4, 8.03], size: [0.8, 0.6], yaw: 0}}
  - {disc: {center: [7.17, 16.35], radius: 0.35}}
  - {box: {center: [10.04, 12.16], size: [0.8, 0.6], yaw: 1.4}}
  - {disc: {center: [12.29, 9.91], radius: 0.35}}
waypoints:
  enter_westdoor: {at: [3, 16], radius: 3}
  enter_southwall: {at: [2, 8], radius: 3}
  enter_eastdoor: {at: [20, 8], radius: 3}
  enter_eastroom: {at: [9, 9], radius: 3}
  enter_northroom: {at: [9.5, 17], radius: 3}
  northeast_uproom: {at: [12.12, 20.48], radius: 3}
  northeast_downroom: {at: [17, 16], radius: 3}
  east_middleroom: {at: [13, 12.2], radius: 3}
  south_middleroom: {at: [13.48, 1.53], radius: 3}
  northwest_room: {at: [0.5, 19], radius: 1}
  northmiddle_room: {at: [10, 19.5], radius: 1}
  northeast_room: {at: [12.12, 19.98], radius: 1}
  east_room: {at: [15, 13], radius: 1}
  south_room: {at: [14, 2], radius: 1}
groups:
  - {spawn: [2, 16.25], spread: [4, 2], weight: 7, route: [enter_westdoor, enter_southwall, enter_eastdoor, enter_eastroom, enter_northroom]}
  - {spawn: [21.25, 7.75], spread: [3.5, 2.25], weight: 7, route: [enter_eastdoor, enter_eastroom, enter_southwall, enter_westdoor, enter_northroom]}
  - {spawn: [3, 9], spread: [1.5, 3.75], weight: 5, route: [enter_southwall, enter_eastdoor]}
  - {spawn: [21, 8.25], spread: [3, 1.25], weight: 3, route: [enter_eastdoor, enter_southwall]}
  - {spawn: [13, 19.5], spread: [1.75, 1.75], weight: 2, route: [northeast_uproom, northeast_downroom]}
  - {spawn: [13.75, 13.75], spread: [3.25, 2.25], weight: 6, route: [east_middleroom, south_middleroom]}
  - {spawn: [0.5, 19.25], spread: [1, 1.5], weight: 1, route: [northwest_room]}
  - {spawn: [10, 19.5], spread: [1, 1.5], weight: 1, route: [northmiddle_room]}
  - {spawn: [12.75, 19.75], spread: [1.25, 1.25], weight: 1, route: [northeast_room]}
  - {spawn: [15, 13], spread: [1.5, 1], weight: 1, route: [east_room]}
  - {spawn: [14, 2.25], spread: [1, 1.5], weight: 1, route: [south_room]}
robot_start: [1, 8, 0]
route:
  - [14.05, 7.04]
  - [13.76, 19.3]
  - [1.25, 16.73]
  - [15.75, 10.13]
  - [1.92, 12.76]
  - [16.44, 18.15]
  - [4.25, 19.93]
  - [9.45, 7.73]
  - [20, 8]
  - [5.95, 14.63]
  - [15.45, 9.93]
  - [2, 8]
  - [9.25, 16.13]
  - [20, 8]
  - [10.25, 9.83]
  - [16.15, 17.13]
  - [9.45, 7.73]
  - [0.5, 19]
  - [1.95, 7.63]
  - [10, 19.5]
free_regions:
  - {x: [-0.5, 23.6], y: [1, 21]}
