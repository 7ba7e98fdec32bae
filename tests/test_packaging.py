"""The installed distribution: mapped subpackages, package data, no generic top-level names."""

import json
import subprocess
import sys

CODE = """
import importlib.resources, importlib.util, json
import crowdnav_bench, crowdnav_bench.planners, crowdnav_bench.baselines, crowdnav_bench.worlds
files = sorted(p.name for p in importlib.resources.files("crowdnav_bench.worlds").iterdir()
               if p.name.endswith(".yaml"))
weights = importlib.resources.files("crowdnav_bench.baselines.drl_vo") / "weights" / "drl_vo.pt"
surfer = importlib.resources.files("crowdnav_bench.planners.crowdsurfer") / "weights"
print(json.dumps({
    "generic": [n for n in ("planners", "baselines", "worlds") if importlib.util.find_spec(n)],
    "worlds": files,
    "drl_vo_weights": weights.is_file(),
    "crowdsurfer_weights": (surfer / "crowdsurfer.pt").is_file(),
    "checksums": [(surfer / "crowdsurfer.pt.sha256").is_file(),
                  (weights.parent / "drl_vo.pt.sha256").is_file()],
}))
"""


def test_imports_from_any_directory(tmp_path):
    out = subprocess.run(
        [sys.executable, "-c", CODE], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    found = json.loads(out.stdout)
    assert found["generic"] == []
    assert found["drl_vo_weights"]  # trained weights ship inside the wheel
    assert found["crowdsurfer_weights"]
    assert found["checksums"] == [True, True]  # and the checksums the loaders check them by
    assert found["worlds"] == sorted(
        f"{w}.yaml" for w in ("lobby", "cumberland", "freiburg", "autolab", "square", "hospital")
    )


LIGHT = """
import sys

import gymnasium as gym

import crowdnav_bench  # noqa: F401

env = gym.make("CrowdNav-Lobby-v1", num_pedestrians=5)
env.reset(seed=0)
for _ in range(3):
    env.step(env.action_space.sample())
env.close()
print(sorted({m.partition(".")[0] for m in sys.modules} & {"torch", "stable_baselines3", "rerun"}))
"""


def test_import_and_an_env_step_load_no_torch_stable_baselines3_or_rerun(tmp_path):
    """They are dependencies of the plain install, but only the planners and the recorder that
    need them import them."""
    out = subprocess.run(
        [sys.executable, "-c", LIGHT], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_the_plain_install_brings_the_learned_planners_and_the_recorder():
    """torch, stable-baselines3 and rerun-sdk are unconditional requirements of the installed
    distribution (no extra), and present here, so their tests never skip."""
    import importlib.metadata
    import importlib.util
    import re

    requires = importlib.metadata.requires("crowdnav-bench") or []
    plain = {re.match(r"[A-Za-z0-9._-]+", r)[0].lower() for r in requires if ";" not in r}
    assert {"torch", "stable-baselines3", "rerun-sdk"} <= plain, plain
    for module in ("torch", "stable_baselines3", "rerun", "rerun_cli"):
        assert importlib.util.find_spec(module) is not None, module
