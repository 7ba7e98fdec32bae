"""The README's Results figures are copied from the experiment tables, not typed in.

Every interval figure ("0.97 [0.92, 1.00]", "+0.57 [+0.50, +0.60]*") and every mean ± interval
("25.7 ± 2.1") in the README's Results section must occur in one of the committed tables under
experiments/results/, which `tests/test_experiments.py` rebuilds from the stored runs.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURE = re.compile(r"[+-]?\d+\.\d+ (?:\[[+-]?\d+\.\d+, [+-]?\d+\.\d+\]\*?|± \d+\.\d+)")


def results_section() -> str:
    text = (ROOT / "README.md").read_text()
    start = text.index("\n## Results")
    end = text.index("\n## ", start + 1)
    return text[start:end]


def test_readme_results_figures_come_from_the_experiment_tables():
    tables = "\n".join(p.read_text() for p in (ROOT / "experiments" / "results").glob("*.md"))
    figures = FIGURE.findall(results_section())
    assert len(figures) > 50, "the Results section lost its tables"
    stray = sorted({f for f in figures if f not in tables})
    assert not stray, f"README figures found in no experiments/results/*.md table: {stray}"
