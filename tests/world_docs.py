"""World documents the loader's bad-input tests start from (importable by name: pytest's
pythonpath holds tests/)."""

from __future__ import annotations

from pathlib import Path

import yaml

from crowdnav_bench.world.loader import builtin_world_path

FIXTURES = Path(__file__).parent / "fixtures"
FIXTURE = FIXTURES / "small_world.yaml"
FIXTURE_TEXT = FIXTURE.read_text()
BASE = yaml.safe_load(FIXTURE_TEXT)
LOBBY = yaml.safe_load(builtin_world_path("lobby").read_text())
SCENARIO = FIXTURES / "small_scenario.xml"
SCENARIO_TEXT = SCENARIO.read_text()


def write_doc(tmp_path: Path, content: dict | str, name: str = "bad.yaml") -> Path:
    """`content` (a document or raw text) written to tmp_path/name."""
    path = tmp_path / name
    text = content if isinstance(content, str) else yaml.safe_dump(content, sort_keys=False)
    path.write_text(text)
    return path


def ring(cx: float, cy: float, half: float) -> dict:
    """A closed square of wall round (cx, cy), half-side `half`."""
    corners = [
        [cx - half, cy - half],
        [cx + half, cy - half],
        [cx + half, cy + half],
        [cx - half, cy + half],
        [cx - half, cy - half],
    ]
    return {"points": corners}
