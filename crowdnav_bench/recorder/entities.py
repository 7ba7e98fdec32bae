"""Entity paths, timelines and colours of a recording, shared by tests, docs and the blueprint.

Everything spatial lives under `WORLD`, in the simulator's world frame (metres). The viewer's 2D
view draws image-style, y down; a static mirror transform on `WORLD` flips it so the map shows
y up while every logged number stays a world coordinate (see `scene.static_world`).
"""

from __future__ import annotations

APPLICATION_ID = "crowdnav_bench"

STEP = "step"  # sequence timeline: control steps since the run's crowd started
SIM_TIME = "sim_time"  # duration timeline: simulated seconds since the crowd started

WORLD = "world"
WALLS = "world/map/walls"
OBSTACLES = "world/map/obstacles"
UNMAPPED = "world/map/unmapped"  # obstacles missing from the prior map (changed-map runs)
ROUTE = "world/route"
PATH = "world/trial/global_path"
GOAL = "world/trial/goal"
PEDESTRIANS = "world/crowd/pedestrians"
PED_VELOCITY = "world/crowd/velocity"
ROBOT = "world/robot/body"
HEADING = "world/robot/heading"
LIDAR = "world/robot/lidar"
PLANNER = "world/planner"  # debug layers: world/planner/<layer>
CONTACTS = "world/contacts"  # the trial's contacts so far: world/contacts/<cause>

EVENTS = "events"
SPEED = "metrics/speed"
MIN_PED_DISTANCE = "metrics/min_pedestrian_distance"
COMPUTE_TIME = "metrics/compute_time_ms"
SUCCESS_RATE = "metrics/success_so_far"

RGB = tuple[int, int, int]
WALL_COLOUR: RGB = (70, 70, 78)
UNMAPPED_COLOUR: RGB = (190, 100, 40)
ROUTE_COLOUR: RGB = (150, 150, 150)
PATH_COLOUR: RGB = (40, 120, 220)
GOAL_COLOUR: RGB = (30, 170, 60)
ROBOT_COLOUR: RGB = (25, 25, 30)  # not the renderer's red: red is the chosen trajectory
HEADING_COLOUR: RGB = (255, 190, 0)
LIDAR_COLOUR: RGB = (255, 140, 0)
PRIOR_COLOUR: RGB = (150, 150, 150)
REFINED_COLOUR: RGB = (40, 170, 70)
CHOSEN_COLOUR: RGB = (230, 30, 30)
# Contact markers by cause: the robot's own collision stands out, the crowd's is muted.
CONTACT_COLOUR: dict[str, RGB] = {"robot": (200, 0, 160), "pedestrian": (0, 160, 200)}
CONTACT_MARKER = 0.12  # m, marker radius
