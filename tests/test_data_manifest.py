"""The committed data sets match their MANIFEST.json (scripts/data_manifest.py), and the script
finds what does not."""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "data_manifest.py"
# Committed data sets (data/ is git-ignored; these were added with `git add -f`).
COMMITTED = ["crowdsurfer_oracle", "crowdsurfer_oracle_v0_35", "crowdsurfer_oracle_v0_55"]


@pytest.fixture(scope="module")
def manifest():
    spec = importlib.util.spec_from_file_location("data_manifest", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", COMMITTED)
def test_committed_data_matches_its_manifest(manifest, name):
    folder = ROOT / "data" / name
    assert manifest.problems(folder) == []
    fields = json.loads((folder / manifest.NAME).read_text())
    for key in ("what", "command", "code_commit", "regenerate", "regeneration_time"):
        assert fields.get(key), f"{folder / manifest.NAME} has no {key!r}"


def test_check_reports_changed_missing_and_unlisted_files(manifest, tmp_path, capsys):
    (tmp_path / "a.npz").write_bytes(b"abc")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.json").write_text("{}")
    (tmp_path / manifest.NAME).write_text(json.dumps({"command": "made by hand"}))
    assert manifest.main(["write", str(tmp_path)]) == 0
    written = json.loads((tmp_path / manifest.NAME).read_text())
    assert written["command"] == "made by hand"  # fields other than "files" are kept
    assert [e["path"] for e in written["files"]] == ["a.npz", "sub/b.json"]
    assert manifest.main(["check", str(tmp_path)]) == 0

    (tmp_path / "a.npz").write_bytes(b"abd")  # same size, other bytes
    (tmp_path / "sub" / "b.json").unlink()
    (tmp_path / "c.npz").write_bytes(b"")
    capsys.readouterr()
    assert manifest.main(["check", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "a.npz: SHA-256 differs" in out
    assert "b.json: listed in MANIFEST.json, missing" in out
    assert "c.npz: not listed in MANIFEST.json" in out
