"""The installed distribution: mapped subpackages, package data, no generic top-level names;
the checkout as a working tree (the README's set-up installs it editable), and the one-line
diagnosis when Python imports the checkout's source folder without that install."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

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


def test_imports_from_outside_the_checkout(tmp_path):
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

import pytest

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


CHECKOUT = """
import json
import crowdnav_bench, crowdnav_bench.baselines, crowdnav_bench.planners, crowdnav_bench.worlds
from crowdnav_bench.planning import make_planner
from crowdnav_bench.repository import checkout_root
make_planner("priest")
print(json.dumps([crowdnav_bench.__file__, *(list(m.__path__) for m in (
    crowdnav_bench.planners, crowdnav_bench.baselines, crowdnav_bench.worlds)),
    str(checkout_root())]))
"""


def test_the_checkout_is_a_working_tree_from_its_root():
    """From the repository root (where ``python -c`` finds the checkout's crowdnav_bench/ first)
    the mapped folders are the checkout's own: the set-up's editable install (make install)."""
    out = subprocess.run([sys.executable, "-c", CHECKOUT], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    package, planners, baselines, worlds, root = json.loads(out.stdout.strip().splitlines()[-1])
    assert Path(package) == ROOT / "crowdnav_bench" / "__init__.py"
    assert [planners, baselines, worlds] == [
        [str(ROOT / f)] for f in ("planners", "baselines", "worlds")
    ]
    assert Path(root) == ROOT


# The checkout's source folder without the editable install's finder: what a non-editable
# install gives when Python starts in the repository root.
SHADOWED = """
import sys

import pytest
sys.meta_path[:] = [f for f in sys.meta_path
                    if not getattr(f, "__module__", "").startswith("__editable__")]
from crowdnav_bench.planning import make_planner
try:
    make_planner("priest")
except Exception as exc:
    print(exc)
"""


def test_a_shadowed_checkout_is_diagnosed_truthfully():
    out = subprocess.run([sys.executable, "-c", SHADOWED], cwd=ROOT, capture_output=True,
                         text=True, check=True)  # fmt: skip
    message = out.stdout.strip()
    assert "unknown planner 'priest'" in message
    assert "which is not installed" not in message  # crowdnav_bench itself was imported
    assert (
        f"came from the source folder {ROOT / 'crowdnav_bench'}, which has no baselines/" in message
    )
    assert f"pip install -e {ROOT}" in message


def test_a_missing_module_is_named_for_what_it_is():
    from crowdnav_bench.deps import needs

    assert (
        needs("stable_baselines3.ppo") == "needs stable-baselines3: pip install stable-baselines3"
    )
    assert needs("no_such_package.sub") == (
        "needs the Python module 'no_such_package', which is not installed"
    )
    assert needs("numpy.no_such_module") == (
        "needs the Python module 'numpy.no_such_module', which the installed numpy lacks"
    )
    assert needs("crowdnav_bench.no_such_module").startswith(
        "no module 'crowdnav_bench.no_such_module' in crowdnav_bench at "
    )


def test_repository_paths_do_not_depend_on_the_working_directory(tmp_path, monkeypatch):
    from crowdnav_bench.planners.crowdsurfer.train_vqvae import VqvaeSettings
    from crowdnav_bench.repository import checkout_root, repo_path

    monkeypatch.chdir(tmp_path)
    root = checkout_root()
    if root is None:  # an installed copy: relative, under wherever the command runs
        assert repo_path("data") == Path("data")
    else:
        assert root == ROOT and repo_path("data", "x") == ROOT / "data" / "x"
        assert Path(VqvaeSettings().data) == ROOT / "data" / "crowdsurfer_oracle"


@pytest.mark.parametrize("script", ["scripts/render_worlds.py", "experiments/table3_ablation.py"])
def test_a_tool_and_an_experiment_answer_help_from_the_repository_root(script):
    """What a newcomer runs first, from the root of a checkout: both start and print usage."""
    out = subprocess.run([sys.executable, script, "--help"], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage:"), out.stdout
