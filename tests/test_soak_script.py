"""scripts/soak.py and its per-step monitor (sim/invariants.py): a few simulated seconds end
to end, the detectors, the argument errors."""

import importlib.util
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import crowdnav_bench  # noqa: F401 - registers the env ids
from crowdnav_bench.sim.invariants import Monitor, outside_extent, solid_crossings
from crowdnav_bench.world.geometry import obstacle_geometry, signed_distance, wall_quads
from crowdnav_bench.world.schema import DiscObstacle, Extent, Wall

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "soak.py"


@pytest.fixture(scope="module")
def soak():
    spec = importlib.util.spec_from_file_location("soak_script", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["soak_script"] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop("soak_script", None)


def test_short_soak_writes_every_check_and_figure(soak, tmp_path, capsys):
    out = tmp_path / "soak.json"
    seconds = 4.0
    status = soak.main(
        ["--worlds", "hospital", "--peds", "12", "--sim-hours", str(seconds / 3600)]
        + ["--seed", "3", "--out", str(out)]
    )
    report = json.loads(out.read_text())
    assert status == (0 if report["passed"] else 1)
    assert set(report["checks"]) == set(soak.CHECKS)
    assert all(isinstance(v, bool) for v in report["checks"].values())
    (world,) = report["worlds"]
    assert world["world"] == "hospital" and world["peds"] == 12
    assert set(world["checks"]) == set(soak.CHECKS)
    assert all(isinstance(v, bool) for v in world["checks"].values())
    assert world["checks"]["completed"] and world["error"] is None
    assert world["sim_time_s"] == pytest.approx(seconds, abs=0.11)
    assert world["steps"] >= round(seconds / 0.1)  # parking after a failure adds steps
    assert world["wall_s"] > 0 and world["steps_per_s"] > 0
    assert world["trials"] >= 1 and sum(world["outcomes"].values()) == world["trials"]
    mem = world["memory"]
    assert mem["rss_start_mb"] > 0 and mem["rss_end_mb"] > 0 and len(mem["samples"]) >= 2
    assert 0 <= world["penetration"]["max_m"] < 0.3
    assert 0 <= world["freeze"]["max_s"] <= seconds + 0.1
    assert 0 < world["stall"]["max_s"] <= seconds + 0.1  # nobody walks 0.5 m in the first step
    idle = world["stall"]["idle_by_design"]  # hospital has no one-waypoint (idle) group
    assert idle["peds"] == 0 and world["stall"]["peds"] == 12
    assert world["max_ped_speed_m_s"] > 0.1
    printed = capsys.readouterr().out
    assert "hospital" in printed and "no_tunnelling" in printed


def test_solid_crossings_flags_segments_through_walls_and_discs():
    wall = Wall(((2.0, 0.0), (2.0, 10.0)), 0.2)  # solid for 1.9 <= x <= 2.1
    geometry = obstacle_geometry([DiscObstacle((5.0, 5.0), 0.5)], wall_quads(wall))
    p0 = np.array([[1.5, 5], [1.5, 5], [2.5, 3], [4.0, 5], [4.0, 6], [1.0, 1], [5.0, 5.2]])
    p1 = np.array([[2.5, 5], [1.8, 5], [2.6, 3], [6.0, 5], [6.0, 6], [3.0, 2], [5.0, 5.3]])
    crossed = solid_crossings(p0, p1, geometry)
    # through the wall; short of it; beside it; through the disc; past the disc; over the wall
    # at a slant; inside the disc throughout
    assert crossed.tolist() == [True, False, False, True, False, True, True]
    extent = Extent(0.0, 10.0, 0.0, 10.0)
    pos = np.array([[5, 5], [10.01, 5], [5, -0.01], [0, 10], [np.nan, 1]])
    assert outside_extent(pos, extent).tolist() == [False, True, True, False, True]


def free_wall_piece(world, geometry):
    """Points 0.45 m either side of a wall piece's middle, both in free space; the piece's
    middle, unit normal and thickness."""
    for wall in world.walls:
        for quad in wall_quads(wall):
            mid, along = quad.mean(axis=0), quad[1] - quad[0]
            normal = np.array([-along[1], along[0]]) / np.hypot(*along)
            sides = np.array([mid + 0.45 * normal, mid - 0.45 * normal])
            if (signed_distance(geometry, sides) > 0.34).all():
                return sides, mid, normal, wall.thickness
    pytest.fail(f"no free wall piece in {world.name}")


def test_monitor_flags_a_pedestrian_moved_through_a_wall(soak):
    """The per-step monitor (with its distance bounds) on a real env, positions set by hand."""
    env = gym.make("CrowdNav-Hospital-v1", num_pedestrians=4)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped.sim
    sides, mid, normal, thickness = free_wall_piece(env.unwrapped.world, sim.geometry)
    extent = env.unwrapped.world.extent
    before = sim.ped_pos.copy()
    before[:3] = sides[0], (extent.xmax + 1.0, extent.ymin - 1.0), mid + 0.25 * normal
    monitor = Monitor(soak.SoakSettings(), env, before)
    after = before.copy()
    after[0] = sides[1]  # through the wall in one step
    after[1] += (0.05, 0.0)  # still off the map
    after[2] = mid + 0.2 * normal  # a disc of radius 0.3 reaching 0.1 m past the wall's middle
    sim.ped_pos = after
    monitor.after_step(obs, 0.0)
    assert monitor.tunnel["events"] == 1 and monitor.tunnel["peds"] == {0}
    assert monitor.outside["peds"] == {1}
    depth = 0.3 - (0.2 - thickness / 2)
    assert monitor.pen["max_m"] == pytest.approx(depth, abs=1e-6)
    assert monitor.pen["worst"]["ped"] == 2
    assert monitor.nonfinite["steps"] == 0
    env.close()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--worlds", "lobby,atlantis"], "unknown world(s) ['atlantis']"),
        (["--sim-hours", "0"], "--sim-hours must be a positive number"),
        (["--sim-hours", "-1"], "--sim-hours must be a positive number"),
        (["--sim-hours", "nan"], "--sim-hours must be a positive number"),
        (["--peds", "0"], "--peds must be at least 1"),
        (["--peds", "many"], "invalid int value"),
    ],
)
def test_bad_arguments_fail_in_one_line(soak, capsys, args, message):
    with pytest.raises(SystemExit) as stop:
        soak.main(args)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
