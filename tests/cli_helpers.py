"""What the `crowdnav-eval` tests share: quick sweep flags, the one-line refusal check, and a
fresh interpreter in which chosen packages are missing."""

import os
import subprocess
import sys

from crowdnav_bench.eval.cli import main

FAST = ["--goals", "2", "--peds", "2", "--time-limit", "20", "--no-progress"]


def fails_with(capsys, argv, *words):
    """``crowdnav-eval argv`` exits 2 with one line on stderr holding every word."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("crowdnav-eval: error: ")
    for word in words:
        assert word in err, err
    return err


# A sitecustomize that makes the packages named in CROWDNAV_TEST_UNIMPORTABLE (top-level names,
# comma-separated) unimportable, submodules included, the way a missing package is: import
# raises ModuleNotFoundError naming it. It runs in every interpreter the CLI starts (spawned
# workers too), since they inherit PYTHONPATH.
UNIMPORTABLE = """
import os
import sys

_BLOCKED = set(filter(None, os.environ.get("CROWDNAV_TEST_UNIMPORTABLE", "").split(",")))


class _Unimportable:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in _BLOCKED:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, _Unimportable())
"""


def run_without(tmp_path, packages, module, *argv):
    """``python -m module argv`` in a fresh interpreter (started in ``tmp_path``, where its
    relative paths land) in which the top-level ``packages`` cannot be imported."""
    site = tmp_path / "unimportable"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(UNIMPORTABLE)
    path = os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path, "CROWDNAV_TEST_UNIMPORTABLE": ",".join(packages)}
    return subprocess.run([sys.executable, "-m", module, *argv], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
