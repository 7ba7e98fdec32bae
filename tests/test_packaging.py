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
