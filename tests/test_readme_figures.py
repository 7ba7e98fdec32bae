"""The README and the docs that took over its long sections keep the project's rule: every figure
comes from a committed table or a command given beside it, and what they tell a user works.

* Results figures: every interval figure ("0.97 [0.92, 1.00]", "+0.58 [+0.49, +0.60]*") and every
  mean ± interval ("25.7 ± 2.1") in the README's Results section and in docs/results.md occurs
  in a committed table under experiments/results/ that its section links to, and a table row
  copied without such figures (compute time) occurs in a linked table verbatim.
  `tests/test_experiments.py` rebuilds those tables from the stored runs, so a rerun that moves
  a figure fails here, naming it, until the docs quote the new one.
* Transcripts: every benchmark output block in docs/ follows the command that printed it, and
  every script or module a command names exists.
* The README's Python snippets run, its `crowdnav-eval` lines parse and validate, its links (and
  those of docs/results.md, performance.md, reproducibility.md, testing.md and the CHANGELOG)
  resolve, its Layout names every top-level folder, and it stays at most 260 lines.
* The package version is one: pyproject.toml, `crowdnav_bench.__version__` and the CHANGELOG's
  latest release.
"""

import importlib.util
import re
import shlex
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
RESULTS_DOC = ROOT / "docs" / "results.md"
# The README's long sections moved to these; with the README and the CHANGELOG they are checked.
MOVED_DOCS = [ROOT / "docs" / n for n in ("results.md", "performance.md",
                                          "reproducibility.md", "testing.md")]  # fmt: skip
CHECKED_DOCS = [README, *MOVED_DOCS, ROOT / "CHANGELOG.md"]
TABLES = ROOT / "experiments" / "results"

FIGURE = re.compile(r"[+-]?\d+\.\d+ (?:\[[+-]?\d+\.\d+, [+-]?\d+\.\d+\]\*?|± \d+\.\d+)")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.M | re.S)
HEADING = re.compile(r"^(#{1,6}) (.+)$", re.M)
LINK = re.compile(r"\]\(([^)\s]+)\)")
MAX_README_LINES = 260


def read(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def prose(text: str) -> str:
    """The text with fenced code blocks blanked (their lines kept, so offsets still match)."""
    return FENCE.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def sections(text: str) -> list[tuple[str, str]]:
    """(heading, body) for every heading outside code blocks; the body runs to the next one."""
    starts = [(m.start(), m.group(2)) for m in HEADING.finditer(prose(text))]
    return [
        (title, text[at : starts[i + 1][0] if i + 1 < len(starts) else len(text)])
        for i, (at, title) in enumerate(starts)
    ]


def readme_results() -> str:
    text = read(README)
    start = text.index("\n## Results\n")
    return text[start : text.index("\n## ", start + 1)]


def linked_tables(body: str, doc: Path) -> list[Path]:
    found = []
    for target in LINK.findall(body):
        path = (doc.parent / target.split("#")[0]).resolve()
        if path.suffix == ".md" and path.parent == TABLES.resolve() and path.is_file():
            found.append(path)
    return found


def results_sections() -> list[tuple[str, str, Path]]:
    """(where, text, doc) for the README's Results and every section of docs/results.md."""
    found = [("README.md, Results", readme_results(), README)]
    found += [(f"docs/results.md, {t}", b, RESULTS_DOC) for t, b in sections(read(RESULTS_DOC))]
    return found


def test_results_figures_come_from_the_tables_their_sections_link():
    counts = {}
    for where, body, doc in results_sections():
        figures = FIGURE.findall(re.sub(r"`[^`\n]*`", "", body))  # `0.97 [0.92, 1.00]`: a format
        rows = [
            line
            for line in body.splitlines()
            if line.startswith("|") and re.search(r"\d", line) and not FIGURE.search(line)
        ]
        if not figures and not rows:
            continue
        tables = linked_tables(body, doc)
        assert tables, f"{where}: figures but no link to an experiments/results/*.md table"
        text = "\n".join(read(t) for t in tables)
        stray = sorted({f for f in figures if f not in text})
        names = ", ".join(t.name for t in tables)
        assert not stray, f"{where}: figures found in none of its tables ({names}): {stray}"
        missing = [r for r in rows if r not in text]
        assert not missing, f"{where}: rows not copied verbatim from {names}: {missing}"
        counts[where] = len(figures)
    assert counts.pop("README.md, Results", 0) >= 8, "the README lost its headline figures"
    assert sum(counts.values()) > 200, f"docs/results.md lost its tables: {counts}"


def test_transcripts_follow_the_command_that_printed_them():
    command = re.compile(r"`(?:python|make|bash|crowdnav-eval)\b[^`]*`")
    for doc in MOVED_DOCS:
        text = read(doc)
        for m in FENCE.finditer(text):
            where = f"{doc.name}:{text.count(chr(10), 0, m.start()) + 1}"
            assert m.group(2).strip(), f"{where}: an empty code block (a doubled fence?)"
            if m.group(1):  # a language tag: code to run, not a transcript
                continue
            before = prose(text[: m.start()])
            heading = max((h.start() for h in HEADING.finditer(before)), default=0)
            assert command.search(before[heading:]), f"{where}: transcript without its command"


def test_named_scripts_and_modules_exist():
    tops = ("benchmarks", "scripts", "experiments", "tests", "planners", "baselines",
            "crowdnav_bench", "worlds", "docs", "data", r"\.ci")  # fmt: skip
    path = re.compile(rf"(?<![\w/.-])((?:{'|'.join(tops)})/[\w/.-]*[\w/])")
    module = re.compile(r"python -m ([\w.]+)")
    for doc in CHECKED_DOCS:
        text = read(doc)
        for name in path.findall(prose(text)) + path.findall(text):
            assert (ROOT / name).exists(), f"{doc.name} names {name}, which does not exist"
        for name in module.findall(text):
            assert importlib.util.find_spec(name), f"{doc.name}: no module {name}"


def slug(title: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def anchors(doc: Path) -> set[str]:
    seen: dict[str, int] = {}
    found = set()
    for _, title in (m.groups() for m in HEADING.finditer(prose(read(doc)))):
        base = slug(title)
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")
    return found


def test_links_resolve():
    for doc in CHECKED_DOCS:
        for target in LINK.findall(prose(read(doc))):
            if re.match(r"[a-z]+:", target):
                continue
            file, _, anchor = target.partition("#")
            path = (doc.parent / file).resolve() if file else doc
            assert path.exists(), f"{doc.name}: broken link {target}"
            if anchor and path.suffix == ".md":
                assert anchor in anchors(path), f"{doc.name}: no heading #{anchor} in {path.name}"


def snippets(language: str) -> list[str]:
    return [m.group(2) for m in FENCE.finditer(read(README)) if m.group(1) == language]


def test_readme_python_snippets_run(capsys):
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.planning import available_planners, unregister_planner

    code = snippets("python")
    assert len(code) >= 2, "the README lost its quick start or its planner example"
    before = set(available_planners())
    try:
        for snippet in code:
            namespace: dict = {"__name__": "readme_snippet"}
            exec(compile(snippet, "README.md", "exec"), namespace)  # noqa: S102 - our own README
            planner = namespace.get("planner")
            if planner is None or planner.name in before:
                continue
            # a planner the snippet defined: it must drive the env too
            env = CrowdNavEnv(num_pedestrians=5, control_period=planner.control_period)
            obs, _ = env.reset(seed=1)
            planner.reset({**env.env_info(), "seed": 1})
            for _ in range(5):
                v, w = planner.act(obs)
                assert 0.0 <= v <= 1.0 and -2.0 <= w <= 2.0 and np.isfinite([v, w]).all()
                obs, *_ = env.step((v, w))
    finally:
        for name in set(available_planners()) - before:
            unregister_planner(name)
    assert "steps:" in capsys.readouterr().out, "the quick start printed nothing"


def test_readme_crowdnav_eval_lines_parse_and_validate():
    from crowdnav_bench.eval.cli import DEFAULTS, UsageError, build_parser, parse_options, validate

    lines = [
        line
        for block in snippets("bash")
        for line in block.splitlines()
        if line.startswith("crowdnav-eval ")
    ]
    assert len(lines) >= 3, "the quick start lost its crowdnav-eval lines"
    for line in lines:
        try:
            args = build_parser().parse_args(shlex.split(line)[1:])
            if not (args.list_planners or args.resume):
                validate({**DEFAULTS, **parse_options(args)}, args.workers)
        except UsageError as exc:
            pytest.fail(f"README: {line}: {exc}")


def test_readme_layout_names_every_top_level_folder():
    try:
        listed = subprocess.run(
            ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    tracked = {p.split("/")[0] + "/" for p in listed if "/" in p}
    blocks = [m.group(2) for m in FENCE.finditer(read(README))]
    layout = next(b for b in blocks if b.startswith("crowdnav_bench/ "))
    named = {line.split()[0] for line in layout.splitlines() if re.match(r"[\w.]+/ ", line)}
    assert named == tracked, f"README Layout: missing {tracked - named}, extra {named - tracked}"


def test_readme_is_short():
    lines = len(read(README).splitlines())
    assert lines <= MAX_README_LINES, f"README has {lines} lines; move detail to docs/"


def test_one_package_version():
    import crowdnav_bench

    project = tomllib.loads(read(ROOT / "pyproject.toml"))["project"]["version"]
    released = re.search(r"^## \[(\d+\.\d+\.\d+)\]", read(ROOT / "CHANGELOG.md"), re.M)
    assert released, "CHANGELOG.md has no release heading"
    versions = (project, crowdnav_bench.__version__, released.group(1))
    assert len(set(versions)) == 1, f"pyproject, __version__, CHANGELOG: {versions}"
