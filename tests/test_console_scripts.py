"""The console scripts of pyproject.toml: each is installed, answers ``--help``, and every
``python -m crowdnav_bench...`` tool the docs name has one."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
BIN = Path(sys.executable).parent  # the environment's scripts folder, beside its python


def test_the_user_facing_tools_have_scripts():
    expected = {
        "crowdnav-eval", "crowdnav-demo", "crowdnav-play", "crowdnav-compare",
        "crowdnav-artifacts", "crowdnav-drive", "crowdnav-drl-vo-train",
        "crowdnav-drl-vo-imitation", "crowdnav-crowdsurfer-collect",
        "crowdnav-crowdsurfer-train-vqvae", "crowdnav-crowdsurfer-train-pixelcnn",
    }  # fmt: skip
    assert set(SCRIPTS) == expected


def test_every_python_m_tool_the_docs_name_has_a_script():
    texts = [p.read_text(encoding="utf-8") for p in [ROOT / "README.md", *ROOT.glob("docs/*.md")]]
    named = {m for text in texts for m in re.findall(r"python -m (crowdnav_bench[\w.]*\w)", text)}
    assert named, "the docs name no python -m tool: the pattern is out of date"
    targets = {target.partition(":")[0] for target in SCRIPTS.values()}
    assert named <= targets, f"no console script for {sorted(named - targets)}"


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_script_is_installed_and_answers_help(name, tmp_path):
    script = BIN / name
    assert script.is_file(), (
        f"{script} is missing: refresh the editable install (pip install --no-deps -e .)"
    )
    done = subprocess.run([str(script), "--help"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: {name} "), done.stdout[:200]
    assert list(tmp_path.iterdir()) == []  # --help writes nothing
