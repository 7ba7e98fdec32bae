"""Planner registry: discovery, duplicates refused, entry points of other packages."""

import json
import subprocess
import sys
import textwrap

import pytest

from crowdnav_bench.planning import (
    Planner,
    PlannerRegistryError,
    available_planners,
    make_planner,
    register_planner,
    unregister_planner,
)

BASELINES = ("dwa", "pure_pursuit", "social_force")


def test_discovery_finds_the_classical_baselines():
    assert set(BASELINES) <= set(available_planners())
    for name in BASELINES:
        planner = make_planner(name)
        assert isinstance(planner, Planner) and planner.name == name
        assert planner.control_period == 0.1


def test_duplicates_are_refused_and_the_same_factory_is_not_a_duplicate():
    from crowdnav_bench.baselines.classical import make_dwa

    with pytest.raises(PlannerRegistryError, match="already registered"):
        register_planner("dwa", lambda **kw: None)
    register_planner("dwa", make_dwa)  # re-registration of the same factory: a no-op
    assert make_planner("dwa").name == "dwa"


def test_decorator_registration_and_unknown_names():
    @register_planner("test_still")
    def make_still(**settings):
        from crowdnav_bench.baselines.classical import PurePursuitPlanner

        return PurePursuitPlanner(cruise_speed=0.0, **settings)

    try:
        assert make_planner("test_still").config.cruise_speed == 0.0
    finally:
        unregister_planner("test_still")
    with pytest.raises(PlannerRegistryError, match="unknown planner 'test_still'; available: "):
        make_planner("test_still")


def test_a_third_party_package_registers_through_the_entry_point_group(tmp_path):
    (tmp_path / "thirdparty_nav.py").write_text(
        textwrap.dedent("""
        class Still:
            name = "still"
            control_period = 0.1
            debug = {}
            def reset(self, env_info): pass
            def act(self, obs): return (0.0, 0.0)
        def make(**settings): return Still()
    """)
    )
    dist = tmp_path / "thirdparty_nav-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: thirdparty-nav\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(
        "[crowdnav_bench.planners]\nstill = thirdparty_nav:make\n"
    )
    code = ("import json; from crowdnav_bench.planning import available_planners, make_planner;"
            "print(json.dumps([available_planners(), make_planner('still').act({})]))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True, env={"PYTHONPATH": str(tmp_path)})  # fmt: skip
    names, action = json.loads(out.stdout)
    assert "still" in names and set(BASELINES) <= set(names) and action == [0.0, 0.0]
