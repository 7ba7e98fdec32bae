"""Recorded checksums of weight files: written on save, checked on load, shipped files intact."""

import subprocess
import sys
from pathlib import Path

import pytest

from crowdnav_bench.artifacts import checksum_path, checksum_problem, record_checksum, sha256_of

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = [
    ROOT / "planners" / "crowdsurfer" / "weights" / "crowdsurfer.pt",
    ROOT / "baselines" / "drl_vo" / "weights" / "drl_vo.pt",
]


def test_a_recorded_file_passes_and_any_changed_byte_fails(tmp_path):
    path = tmp_path / "w.pt"
    path.write_bytes(bytes(range(256)) * 64)
    assert "no recorded checksum" in checksum_problem(path)
    side = record_checksum(path)
    assert side == checksum_path(path) and side.read_text().split() == [sha256_of(path), "w.pt"]
    assert checksum_problem(path) is None
    data = bytearray(path.read_bytes())
    data[1000] ^= 1
    path.write_bytes(bytes(data))
    assert "does not match its recorded checksum" in checksum_problem(path)
    path.write_bytes(bytes(data[:500]))  # truncated
    assert "does not match" in checksum_problem(path)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_weights_match_their_recorded_checksums(path):
    assert checksum_problem(path) is None


def test_command_line_records_a_sidecar(tmp_path):
    path = tmp_path / "copied.pt"
    path.write_bytes(b"weights")
    subprocess.run([sys.executable, "-m", "crowdnav_bench.artifacts", str(path)], check=True,
                   cwd=tmp_path, capture_output=True)  # fmt: skip
    assert checksum_problem(path) is None
