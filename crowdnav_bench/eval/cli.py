"""`crowdnav-eval`: run the paper's 20-goal protocol for planners x worlds x crowds x seeds.

Exit status: 0 when every run finished, 1 when some run crashed (the others are kept), 2 on bad
input (a one-line message naming the problem; nothing on disk is changed), 130 when
interrupted (``--resume`` finishes the sweep).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, NoReturn

from crowdnav_bench.envs.versions import STANDARD_VERSION, UNRECORDED_VERSION
from crowdnav_bench.eval.cli_checks import (  # noqa: F401 - UsageError, validate: the CLI's API
    UsageError,
    check_available_planners,
    planner_settings,
    sim_overrides,
    validate,
)
from crowdnav_bench.eval.spec import DEFAULT_STEP_DEADLINE

DEFAULTS: dict[str, Any] = {
    "planner": ["dwa"],
    "peds": [35],
    "world": ["lobby"],
    "global_plan": True,
    "changed_map": False,
    "seeds": 1,
    "first_seed": 0,
    "goals": 20,
    "time_limit": None,
    "step_deadline": DEFAULT_STEP_DEADLINE,
    "planner_option": {},
    "sim_option": {},
    "env_version": STANDARD_VERSION,
    "latency": "none",  # crowdnav_bench.envs.latency; kept out of lock-step run specs
}
RESULT_OPTIONS = tuple(DEFAULTS)  # options that decide results; fixed for a resumed sweep


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own errors: one line, status 2
        raise UsageError(message)


def _split(values: list[str] | None) -> list[str] | None:
    if values is None:
        return None
    return [v.strip() for item in values for v in item.split(",") if v.strip()]


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="crowdnav-eval", description=__doc__.splitlines()[0])
    add = p.add_argument
    add("--planner", action="append", help="planner name(s), comma-separated or repeated "
        "(default dwa); --list-planners shows them. NAME@TAG is a variant of NAME, a run "
        "of its own with its own --planner-option NAME@TAG.KEY=VALUE, e.g. "
        "priest,priest@2it")  # fmt: skip
    add("--peds", action="append", help="crowd size(s), e.g. 35,55 (default 35)")
    add(
        "--world",
        action="append",
        help="built-in world(s), 'all', interaction-suite scenario(s) or 'suite', or world-file "
        "paths: YAML, or PEDSIM scenario .xml (default lobby)",
    )
    add("--no-global-plan", dest="global_plan", action="store_false", default=None,
        help="path is the straight start-goal segment instead of the prior-map plan")  # fmt: skip
    add("--changed-map", dest="changed_map", action="store_true", default=None,
        help="add the world's unmapped obstacles")  # fmt: skip
    add("--seeds", type=int, help="number of seeds per configuration (default 1)")
    add("--first-seed", type=int, help="first seed (default 0); seeds are consecutive")
    add("--goals", type=int, help="goals of the route per run (default 20; in an interaction "
        "scenario: trials per run)")  # fmt: skip
    add(
        "--time-limit", type=float, help="seconds per trial (default: 60 + 3 x path length / v_max)"
    )
    add("--step-deadline", type=float, metavar="SECONDS",
        help=f"wall time one planner call may take before its trial fails as a planner error "
        f"(default {DEFAULT_STEP_DEADLINE:g}; 0: no limit)")  # fmt: skip
    add("--planner-option", action="append", metavar="[PLANNER.]KEY=VALUE",
        help="planner setting (JSON value), repeatable; KEY=VALUE applies to every planner, "
        "PLANNER.KEY=VALUE to that one (a variant NAME@TAG is its own PLANNER), e.g. "
        "priest.iterations=2 or priest@2it.iterations=2")  # fmt: skip
    add("--sim-option", action="append", metavar="KEY=VALUE",
        help="simulator setting (JSON value), dotted path into SimConfig, repeatable, e.g. "
        "crowd.robot_reaction=pedsim or crowd.radius=0.25")  # fmt: skip
    add("--env-version", type=int, metavar="N",
        help=f"env version (default {STANDARD_VERSION}, the standard env; 1: the env of the "
        "results stored before 2026-12-21, the attentive crowd)")  # fmt: skip
    add("--latency", metavar="SETTING",
        help="compute latency: none (default, lock-step), fixed:S (each command takes effect S "
        "s after the observation it was decided from) or measured[:SCALE] (the call's own wall "
        "time x SCALE); docs/evaluator.md, Compute latency")  # fmt: skip
    add("--replay-latency", metavar="RESULTS",
        help="rerun the finished sweep in RESULTS with the latencies its trial records hold "
        "(a measured run, bit for bit); its runs and options are taken from RESULTS")  # fmt: skip
    add("--workers", type=int, default=1, help="parallel runs (default 1)")
    add("--executor", choices=("local", "ray"), default="local")
    add("--ray-address", help="Ray cluster address (default: start Ray on this machine)")
    add("--out", help="output folder (default results/<sweep name>)")
    add("--resume", action="store_true", help="finish the sweep already in --out")
    add("--mix-platforms", action="store_true",
        help="with --resume: finish a sweep begun on another platform")  # fmt: skip
    add("--record", metavar="FILE.rrd",
        help="rerun recording, one file per run (several runs: FILE.<run id>.rrd)")  # fmt: skip
    add("--no-progress", dest="progress", action="store_false", help="no progress bars")
    add("--list-planners", action="store_true",
        help="print the registered planners (and why any cannot run here) and exit")  # fmt: skip
    return p


def parse_options(args: argparse.Namespace) -> dict[str, Any]:
    """Options given on the command line that decide results, checked for syntax."""
    given: dict[str, Any] = {}
    if args.planner is not None:
        given["planner"] = _split(args.planner)
    if args.peds is not None:
        try:
            given["peds"] = [int(v) for v in _split(args.peds)]
        except ValueError as exc:
            raise UsageError(f"--peds takes whole numbers, got {args.peds[-1]!r}") from exc
    if args.world is not None:
        given["world"] = _split(args.world)
    names = ("global_plan", "changed_map", "seeds", "first_seed", "goals", "time_limit",
             "step_deadline", "env_version", "latency")  # fmt: skip
    for name in names:
        if getattr(args, name) is not None:
            given[name] = getattr(args, name)
    if args.planner_option is not None:
        given["planner_option"] = dict(_key_value(kv) for kv in args.planner_option)
    if args.sim_option is not None:
        given["sim_option"] = dict(_key_value(kv, "--sim-option") for kv in args.sim_option)
    return given


def parse_sim_options(texts: list[str]) -> dict[str, Any]:
    """``["crowd.radius=0.25", ...]`` -> checked nested SimConfig overrides (`sim_overrides`)."""
    return sim_overrides(dict(_key_value(kv, "--sim-option") for kv in texts))


def _key_value(text: str, flag: str = "--planner-option") -> tuple[str, Any]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise UsageError(f"{flag} takes KEY=VALUE, got {text!r}")
    try:
        return key.strip(), json.loads(value)
    except json.JSONDecodeError:
        return key.strip(), value


def sweep_name(options: dict[str, Any]) -> str:
    worlds = (
        "all" if len(options["world"]) == 6 else "+".join(Path(w).stem for w in options["world"])
    )
    mode = ("global" if options["global_plan"] else "noglobal") + (
        "-changed" if options["changed_map"] else ""
    )
    peds = "+".join(map(str, options["peds"]))
    seeds = f"s{options['first_seed']}-{options['seeds']}"
    version = "" if options["env_version"] == STANDARD_VERSION else f"_v{options['env_version']}"
    latency = options.get("latency", "none")
    late = "" if latency == "none" else "_lat-" + latency.replace(":", "")
    return f"{'+'.join(options['planner'])}_{worlds}_p{peds}_{mode}_{seeds}{version}{late}"


def resolve(args: argparse.Namespace) -> tuple[dict[str, Any], Path, dict | None]:
    """Options for the sweep (stored ones under --resume), the output folder, stored sweep."""
    from crowdnav_bench.eval.results import ResultsError, ResultsStore

    given = parse_options(args)
    if args.replay_latency:
        return _replay(args, given)
    if args.resume:
        if not args.out:
            raise UsageError("--resume needs --out, the folder of the sweep to finish")
        try:
            stored = ResultsStore(args.out).read_sweep()
        except ResultsError as exc:
            raise UsageError(str(exc)) from exc
        # sweeps stored before options carried an env version all ran the same one
        options = {**DEFAULTS, "env_version": UNRECORDED_VERSION, **stored.get("options", {})}
        for key, value in given.items():
            if key in ("world",) and value in (["all"], ["suite"]):
                continue
            if options.get(key) != value:
                raise UsageError(
                    f"--{key.replace('_', '-')} {value!r} differs from the sweep in {args.out} "
                    f"({options.get(key)!r}); drop it to resume"
                )
        check_available_planners(options["planner"])  # a resumed sweep's planners are not made here
        return options, Path(args.out), stored
    options = validate({**DEFAULTS, **given}, args.workers)
    return options, Path(args.out or Path("results") / sweep_name(options)), None


def _replay(args: argparse.Namespace, given: dict[str, Any]):
    """`resolve` for ``--replay-latency RESULTS``: that sweep's options and runs, a new --out."""
    from crowdnav_bench.eval.latency import replay_specs
    from crowdnav_bench.eval.results import ResultsError

    if args.resume:
        raise UsageError("--replay-latency starts a sweep; drop it to --resume one (the sweep in "
                         "--out already holds the latencies it replays)")  # fmt: skip
    if given:
        flag = "--" + next(iter(given)).replace("_", "-")
        raise UsageError(f"--replay-latency takes its runs from {args.replay_latency}; drop {flag}")
    try:
        _, stored = replay_specs(args.replay_latency)
    except ResultsError as exc:
        raise UsageError(str(exc)) from exc
    options = {**DEFAULTS, **stored, "replay_latency": str(args.replay_latency)}
    check_available_planners(options["planner"])
    name = f"{Path(args.replay_latency).resolve().name}_replay"
    return options, Path(args.out or Path("results") / name), None


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except UsageError as exc:
        print(f"crowdnav-eval: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("crowdnav-eval: interrupted; run again with --resume to finish", file=sys.stderr)
        return 130


def _main(argv: list[str] | None) -> int:
    args = build_parser().parse_args(argv)
    if args.list_planners:
        from crowdnav_bench.planning import available_planners, discover, unavailable

        for name in available_planners():  # one a line, the name first
            why = unavailable(name)
            print(name if why is None else f"{name}  (unavailable: {why})")
        for where, why in sorted(discover().items()):
            print(f"(not loaded: {where}: {why})", file=sys.stderr)
        return 0
    if args.record:
        from crowdnav_bench.deps import missing, needs

        absent = missing(("rerun",))
        if absent is not None:
            raise UsageError(f"--record {needs(absent)}")
        from crowdnav_bench.recorder.paths import check_record_path

        try:
            check_record_path(args.record)
        except ValueError as exc:
            raise UsageError(f"--record: {exc}") from exc
    if args.executor == "ray":
        from crowdnav_bench.eval.executors import ray_available

        if not ray_available():
            raise UsageError("--executor ray needs Ray: pip install 'crowdnav-bench[ray]'")
    options, out, stored = resolve(args)
    return _run(args, options, out, stored)


def _run(args, options: dict[str, Any], out: Path, stored: dict | None) -> int:
    from crowdnav_bench.eval.results import ResultsError, ResultsStore, command_line, versions
    from crowdnav_bench.eval.spec import RunSpec, expand_sweep
    from crowdnav_bench.eval.sweep import check_platform, run_sweep
    from crowdnav_bench.eval.table import format_table

    store = ResultsStore(out)
    try:
        store.check_writable()
    except ResultsError as exc:
        raise UsageError(str(exc)) from exc
    if stored is not None:
        specs = [RunSpec.from_dict(s) for s in stored["runs"]]
        sweep = stored
    elif options.get("replay_latency"):
        from crowdnav_bench.eval.latency import replay_specs

        specs = replay_specs(options["replay_latency"])[0]
        sweep = {"versions": versions(), "command": command_line(), "options": options,
                 "runs": [s.to_dict() for s in specs]}  # fmt: skip
    else:
        seeds = range(options["first_seed"], options["first_seed"] + options["seeds"])
        specs = [
            spec
            for planner in options["planner"]
            for spec in expand_sweep(
                [planner], options["world"], options["peds"], seeds,
                global_plan=options["global_plan"], changed_map=options["changed_map"],
                goals=options["goals"], time_limit=options["time_limit"],
                step_deadline=options["step_deadline"] or None,
                planner_settings=planner_settings(options, planner),
                sim_overrides=sim_overrides(options["sim_option"]),
                env_version=options["env_version"], latency=options["latency"],
            )
        ]  # fmt: skip
        sweep = {"versions": versions(), "command": command_line(), "options": options,
                 "runs": [s.to_dict() for s in specs]}  # fmt: skip
    try:  # check what is on disk before saying anything, so a refusal is one line
        if stored is None and store.has_results():
            store.start(sweep)  # raises: refuses to mix with the results there
        if stored is not None:
            on_disk = store.load(specs)
            check_platform(store, specs, on_disk, args.mix_platforms)
            if on_disk.repaired_tail:
                print(f"crowdnav-eval: note: dropped a trial record cut off mid-write in "
                      f"{store.trials_path}; its run starts again", file=sys.stderr)  # fmt: skip
    except ResultsError as exc:
        raise UsageError(str(exc)) from exc
    print(f"crowdnav-eval: {len(specs)} run(s) -> {out}", file=sys.stderr)
    record = None
    if args.record:
        from crowdnav_bench.recorder.paths import recording_paths

        paths = recording_paths(args.record, [s.run_id for s in specs])
        for path in paths.values():
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise UsageError(f"--record: cannot create {path.parent}: {exc.strerror}") from exc
        record = {rid: str(path.resolve()) for rid, path in paths.items()}
    try:
        result = run_sweep(
            specs, store, sweep, executor=args.executor, workers=args.workers,
            resume=stored is not None, progress=args.progress, ray_address=args.ray_address,
            record=record, mix_platforms=args.mix_platforms,
        )  # fmt: skip
    except ResultsError as exc:
        raise UsageError(str(exc)) from exc
    for note in result.notes:
        print(f"crowdnav-eval: note: {note}", file=sys.stderr)
    print(format_table(result.summary))
    print(f"results: {out / 'summary.json'}, {out / 'summary.csv'}, {out / 'trials.jsonl'}")
    for error in result.errors:
        print(f"crowdnav-eval: {error}", file=sys.stderr)
    return 1 if result.errors else 0


if __name__ == "__main__":
    sys.exit(main())
