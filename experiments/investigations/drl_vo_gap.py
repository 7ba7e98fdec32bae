"""What differs between DRL-VO's training env and the evaluator (issue 20, item 3), measured.

Sections (``--sections``, comma-separated; default all but ``throughput``):

* ``settings``: the two envs' simulator configs, limits and episode rules, side by side.
* ``legs``: leg lengths (straight and global-path) of training's fresh draws and of the route.
* ``lockstep``: the training env's full wrapper stack and the evaluator's env reset to the same
  seed, start and goal, driven by the shipped planner; the network inputs (scan map,
  pedestrian map, sub-goal) the policy sees in each and its action (the planner's float64
  numba mean against SB3's torch policy) diffed step by step.
* ``measure``: paired success (same seeds, same chain) of ``drl_vo`` and ``pure_pursuit`` on
  the held-out training chain (``train.py --validate``'s loop) and in the evaluator's 20-goal
  protocol, under the evaluator's crowd reaction (``attentive``) and under the reaction the
  shipped weights were trained with (``pedsim``: the default until 2026-12-18, when pedestrian
  contacts also ended every trial), and pure pursuit at the evaluator's 10 Hz and at 20 Hz.
  Per-trial start conditions (start speed, sub-goal bearing at the first step, path length,
  fresh or running crowd) are collected in both pipelines.
* ``throughput``: env steps per second of the training env (``make_vec_env`` with the
  TrainSettings defaults, 2 envs; one raw env) and a cProfile of one env.

From the repository root, after the README's set-up (``make``, an editable install):

    python experiments/investigations/drl_vo_gap.py --episodes 60 --seeds 3
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import time
from dataclasses import replace

import numpy as np

from crowdnav_bench.baselines.classical.common import path_point
from crowdnav_bench.baselines.drl_vo.settings import TrainSettings
from crowdnav_bench.baselines.drl_vo.training_env import make_env, make_raw_env
from crowdnav_bench.eval import protocol
from crowdnav_bench.eval.spec import RunSpec, canonical_json
from crowdnav_bench.sim.config import config_to_dict
from crowdnav_bench.sim.global_planner import path_length

SECTIONS = ("settings", "legs", "lockstep", "measure", "throughput")


def flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def training_settings(reaction: str | None = None) -> TrainSettings:
    """TrainSettings with the crowd reaction pinned (older checkouts have no such field)."""
    s = TrainSettings()
    if reaction is not None and hasattr(s, "robot_reaction"):
        s = replace(s, robot_reaction=reaction)
    return s


def eval_spec(planner: str, seed: int, reaction: str | None = None, world="lobby", peds=35):
    sim = {"crowd": {"robot_reaction": reaction}} if reaction else {}
    return RunSpec(planner=planner, world=world, peds=peds, seed=seed,
                   sim_overrides=canonical_json(sim))  # fmt: skip


# ----------------------------------------------------------------------------- settings
def section_settings() -> None:
    s = TrainSettings()
    train = make_raw_env(s)
    tr = train.unwrapped
    ev = protocol.make_env(eval_spec("drl_vo", 0), 0.05)
    print("== settings: training env (TrainSettings defaults) vs evaluator (lobby, 35, drl_vo)")
    a, b = flat(config_to_dict(tr.cfg)), flat(config_to_dict(ev.cfg))
    diff = {k: (a.get(k), b.get(k)) for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)}
    print(f"  SimConfig fields differing: {diff or 'none'} (of {len(a)})")
    print(f"  crowd.robot_reaction: training {a['crowd.robot_reaction']!r} "
          f"(TrainSettings pins {getattr(s, 'robot_reaction', None)!r}; None = SimConfig's "
          f"default, whatever it is when training runs), evaluator {b['crowd.robot_reaction']!r}; "
          f"the shipped weights (2026-12-15) trained under react_to_robot=True, today's 'pedsim', "
          f"with every pedestrian contact ending the episode")  # fmt: skip
    print(f"  control period: training {tr.cfg.control_period} s, evaluator {ev.cfg.control_period}"
          f" s for drl_vo (pure_pursuit runs at its own 0.1 s in the evaluator, 0.05 s in "
          f"--validate)")  # fmt: skip
    print(f"  goal tolerance: training {tr.goal_tolerance} m, evaluator {ev.goal_tolerance} m")
    route = ev.world.route
    lengths = [path_length(ev.planner.plan(np.array(route[i - 1]), np.array(route[i])))
               for i in range(1, len(route))]  # fmt: skip
    limits = [60.0 + 3.0 * L / ev.cfg.robot.v_max for L in lengths]
    print(f"  time limit: training {tr.time_limit_setting} s; evaluator 60 + 3 L / v_max = "
          f"{min(limits):.0f}-{max(limits):.0f} s on the Lobby route")  # fmt: skip
    print(f"  global plan: training {tr.global_plan}, evaluator {ev.global_plan} (Table 1 also "
          f"runs 'no plan', a straight-line path training never sees)")  # fmt: skip
    print(f"  pedestrians: training {tr.num_pedestrians}, evaluator 35 / 55")
    print(f"  crowd at trial start: training respawned every {s.fresh_crowd_every}th episode "
          f"(and after a blocked restart spot), evaluator once per run of 20 trials")  # fmt: skip
    st = ev.world.robot_start
    print(f"  first start: training a random free-space point with yaw ~ U(-pi, pi); evaluator "
          f"({st.x}, {st.y}, yaw {st.yaw}) then the route")  # fmt: skip
    print(
        "  after success: both start the next trial where the robot stopped, still moving "
        "(no teleport)"
    )
    print("  after a failure: both teleport the robot, at rest, to the goal it missed with the "
          "heading it had; the evaluator first lets the crowd run up to 5 s (robot parked) "
          "until the spot is clear, training instead respawns everything when someone is "
          "within the same 0.8 m")  # fmt: skip


# ----------------------------------------------------------------------------- legs
def section_legs(n: int = 200) -> None:
    s = TrainSettings()
    tr = make_raw_env(s).unwrapped
    rng = np.random.default_rng(0)
    straight, along = [], []
    for _ in range(n):
        a, b = tr.free_space.sample_pair(rng, s.min_goal_distance, s.max_goal_distance)
        straight.append(float(np.hypot(*(b - a))))
        along.append(path_length(tr.planner.plan(a, b)))
    route = tr.world.route
    r_st = [math.dist(route[i - 1], route[i]) for i in range(1, len(route))]
    r_al = [path_length(tr.planner.plan(np.array(route[i - 1]), np.array(route[i])))
            for i in range(1, len(route))]  # fmt: skip
    st = tr.world.robot_start
    first = path_length(tr.planner.plan(np.array([st.x, st.y]), np.array(route[0])))
    print("== legs (m): median [10th, 90th percentile]")
    q = lambda v: f"{np.median(v):5.1f} [{np.percentile(v, 10):4.1f}, {np.percentile(v, 90):4.1f}]"  # noqa: E731
    print(f"  training fresh draws ({n}): straight {q(straight)}, path {q(along)}; "
          f"path/straight {np.median(np.divide(along, straight)):.2f}")  # fmt: skip
    print(f"  Lobby route (19 legs + first {first:.1f}): straight {q(r_st)}, path {q(r_al)}; "
          f"path/straight {np.median(np.divide(r_al, r_st)):.2f}")  # fmt: skip
    print(f"  training legs with a path of 10 m or more: {np.mean(np.array(along) >= 10):.2f}; "
          f"route legs: {np.mean(np.array(r_al) >= 10):.2f}")  # fmt: skip


# ----------------------------------------------------------------------------- lockstep
def section_lockstep(seed: int = 3, steps: int = 600) -> None:
    from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner

    s = TrainSettings()
    ev = protocol.make_env(eval_spec("drl_vo", seed), 0.05)
    tr = make_env(s)
    st = ev.world.robot_start
    options = {"start": (st.x, st.y, st.yaw), "goal": ev.world.route[0]}
    ev_obs, _ = ev.reset(seed=seed, options=options)
    tr_obs, _ = tr.reset(seed=seed, options=options)
    planner = DrlVoPlanner()
    planner.reset(ev.env_info())
    seen: dict = {}
    prep = planner._prep

    class Capture:  # the planner's own preprocessor, its output kept
        cfg = prep.cfg

        def __call__(self, obs):
            seen["net"] = prep(obs)
            return seen["net"]

    planner._prep = Capture()
    worst = {"image": 0.0, "goal": 0.0, "pose": 0.0, "peds": 0.0, "action": 0.0, "torch": 0.0}
    n = 0
    while n < steps:
        n += 1
        command = planner.act(ev_obs)
        mean = np.clip(planner.debug["policy_mean"], -1, 1)
        net = seen["net"]
        worst["image"] = max(worst["image"], float(np.abs(net["image"] - tr_obs["image"]).max()))
        worst["goal"] = max(worst["goal"], float(np.abs(net["goal"] - tr_obs["goal"]).max()))
        torch_action, _ = planner.policy.predict(tr_obs, deterministic=True)
        worst["torch"] = max(worst["torch"], float(np.abs(torch_action - mean).max()))
        ev_obs, _, ev_done, ev_trunc, ev_info = ev.step(command)
        tr_obs, _, tr_done, tr_trunc, tr_info = tr.step(mean)
        worst["pose"] = max(worst["pose"], float(np.abs(ev_info["pose"] - tr_info["pose"]).max()))
        a, b = ev.sim.ped_pos, tr.unwrapped.sim.ped_pos
        worst["peds"] = max(worst["peds"], float(np.abs(np.asarray(a) - np.asarray(b)).max()))
        sent = tr.env.scaler.to_robot(mean)  # what DrlVoAction hands the training env
        worst["action"] = max(worst["action"], float(np.abs(command - sent).max()))
        if ev_done or ev_trunc or tr_done or tr_trunc:
            break
    print(f"== lockstep: evaluator env vs training env stack, seed {seed}, {n} steps from the "
          f"evaluator's first start (outcomes: evaluator {ev_info['outcome']}, training "
          f"{tr_info['outcome']}; time limits {ev.time_limit:.1f} s vs "
          f"{tr.unwrapped.time_limit:.1f} s)")  # fmt: skip
    print(f"  max |diff|: network image {worst['image']:.3g}, sub-goal {worst['goal']:.3g}, "
          f"robot pose {worst['pose']:.3g}, pedestrian positions {worst['peds']:.3g}, "
          f"command {worst['action']:.3g}; planner's float64 mean vs SB3 torch predict "
          f"{worst['torch']:.3g} ([-1, 1] units)")  # fmt: skip


# ----------------------------------------------------------------------------- measure
class Probe:
    """Planner wrapper: the first observation of each trial (start speed, sub-goal bearing)."""

    def __init__(self, inner, control_period: float | None = None):
        self.inner = inner
        self.name = inner.name
        self.control_period = control_period or inner.control_period
        self.starts: list[dict] = []
        self._first = False

    def reset(self, env_info):
        self.inner.reset(env_info)
        self._first = True

    def act(self, obs):
        if self._first:
            sub = path_point(obs, 2.0)
            self.starts.append({"v0": float(obs["velocity"][0]),
                                "bearing": abs(math.atan2(sub[1], sub[0]))})  # fmt: skip
            self._first = False
        return self.inner.act(obs)

    @property
    def debug(self):
        return getattr(self.inner, "debug", None)


class LegRecorder:
    """The evaluator's recorder hooks, used only to read each trial's path length."""

    def __init__(self):
        self.lengths: list[float] = []

    def begin_run(self, env, meta):
        pass

    def trial_start(self, env, i):
        self.lengths.append(path_length(env.global_path))

    def log_step(self, *args):
        pass

    def trial_end(self, i, record):
        pass

    def end_run(self, run=None):
        pass


def make(name: str):
    from crowdnav_bench.planning import make_planner

    return make_planner(name)


def run_chain(name: str, episodes: int, reaction: str | None, seed: int) -> dict:
    """`train.validate`'s loop (training env, running crowd, first reset seeded), recorded."""
    env = make_raw_env(training_settings(reaction)).env  # ContinuingCrowd: no reward needed
    base = env.unwrapped
    if reaction is not None and base.cfg.crowd.robot_reaction != reaction:
        raise RuntimeError(f"the training env runs {base.cfg.crowd.robot_reaction!r}")
    probe = Probe(make(name), 0.05)
    outcomes, lengths, clean = [], [], []
    t0 = time.perf_counter()
    for i in range(episodes):
        obs, _ = env.reset(seed=seed) if i == 0 else env.reset()
        lengths.append(path_length(base.global_path))
        probe.reset({**base.env_info(), "seed": i})
        while True:
            obs, _, terminated, truncated, info = env.step(probe.act(obs))
            if terminated or truncated:
                outcomes.append(info["outcome"])
                clean.append(info["outcome"] == "success" and not info["trial_pedestrian_contacts"])
                break
    return summary(outcomes, clean, probe.starts, lengths, time.perf_counter() - t0)


def run_eval(name: str, seeds: range, reaction: str | None, period: float | None = None) -> dict:
    probe = Probe(make(name), period)
    rec = LegRecorder()
    outcomes, clean = [], []
    t0 = time.perf_counter()
    for seed in seeds:
        for record in protocol.iter_run(eval_spec(name, seed, reaction), probe, rec):
            if record["type"] == "trial":
                outcomes.append(record["outcome"])
                clean.append(bool(record["paper_success"]))
    return summary(outcomes, clean, probe.starts, rec.lengths, time.perf_counter() - t0)


def summary(outcomes, clean, starts, lengths, wall) -> dict:
    """``outcomes``: the robot's own rule (pedestrian-caused contacts do not fail a trial);
    ``clean``: the paper's rule (no contact at all), which is how every trial was scored before
    2026-12-18 (any contact ended it)."""
    n = len(outcomes)
    v0 = np.array([s["v0"] for s in starts])
    bearing = np.degrees([s["bearing"] for s in starts])
    return {
        "n": n,
        "success": outcomes.count("success") / max(n, 1),
        "outcomes": {o: outcomes.count(o) for o in sorted(set(outcomes), key=str)},
        "moving_start": float(np.mean(v0 > 0.05)) if len(v0) else float("nan"),
        "bearing_med": float(np.median(bearing)) if len(bearing) else float("nan"),
        "behind": float(np.mean(bearing > 90)) if len(bearing) else float("nan"),
        "path_med": float(np.median(lengths)) if lengths else float("nan"),
        "wall": wall,
        "success_per": [o == "success" for o in outcomes],
        "paper": float(np.mean(clean)) if clean else float("nan"),
        "paper_per": list(clean),
    }


def show(label: str, r: dict) -> None:
    print(f"  {label:42s} success {r['success']:.3f}, paper rule {r['paper']:.3f} "
          f"({r['n']} trials) {r['outcomes']}; "
          f"starts moving {r['moving_start']:.2f}, sub-goal bearing median "
          f"{r['bearing_med']:.0f} deg, behind {r['behind']:.2f}; path median "
          f"{r['path_med']:.1f} m; {r['wall']:.0f} s")  # fmt: skip


def paired(label: str, a: dict, b: dict) -> None:
    """Paired difference by (seed, trial index), own rule and paper rule. On the chain only
    the first trial is the same leg for both (the chain follows where each robot ends)."""
    text = []
    for key in ("success_per", "paper_per"):
        d = np.array(a[key], float) - np.array(b[key], float)
        se = d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else float("nan")
        text.append(f"{d.mean():+.3f} ± {1.96 * se:.3f} ({int((d > 0).sum())} won, "
                    f"{int((d < 0).sum())} lost)")  # fmt: skip
    print(f"  paired {label}: own {text[0]}; paper rule {text[1]} (95 %)")


def section_measure(episodes: int, seeds: int, chain_seed: int, reactions) -> None:
    print(f"== measure: held-out chain (seed {chain_seed}, {episodes} episodes, training env) "
          f"and evaluator (lobby, 35 peds, global plan, seeds 0-{seeds - 1})")  # fmt: skip
    res = {}
    for reaction in reactions:
        for name in ("drl_vo", "pure_pursuit"):
            res["chain", reaction, name] = r = run_chain(name, episodes, reaction, chain_seed)
            show(f"chain {reaction:9s} {name} (20 Hz)", r)
        chain = {name: res["chain", reaction, name] for name in ("drl_vo", "pure_pursuit")}
        paired(f"chain {reaction} drl_vo - pure_pursuit", chain["drl_vo"], chain["pure_pursuit"])
        for name in ("drl_vo", "pure_pursuit"):
            res["eval", reaction, name] = r = run_eval(name, range(seeds), reaction)
            hz = "20 Hz" if name == "drl_vo" else "10 Hz"
            show(f"evaluator {reaction:9s} {name} ({hz})", r)
        r = run_eval("pure_pursuit", range(seeds), reaction, 0.05)
        res["eval", reaction, "pp20"] = r
        show(f"evaluator {reaction:9s} pure_pursuit (20 Hz)", r)
        paired(f"evaluator {reaction} drl_vo - pure_pursuit(10 Hz)",
               res["eval", reaction, "drl_vo"], res["eval", reaction, "pure_pursuit"])  # fmt: skip
        paired(f"evaluator {reaction} drl_vo - pure_pursuit(20 Hz)",
               res["eval", reaction, "drl_vo"], r)  # fmt: skip
    for name in ("drl_vo", "pure_pursuit") if len(reactions) == 2 else ():
        for where in ("chain", "eval"):
            paired(f"{where} {name}: {reactions[0]} - {reactions[1]}",
                   res[where, reactions[0], name], res[where, reactions[1], name])  # fmt: skip


# ----------------------------------------------------------------------------- throughput
def section_throughput(steps: int) -> None:
    s = TrainSettings()
    rng = np.random.default_rng(0)
    from crowdnav_bench.baselines.drl_vo.training_env import make_vec_env

    venv = make_vec_env(s, seed=0)
    venv.reset()
    venv.step(rng.uniform(-1, 1, (s.num_envs, 2)).astype(np.float32))  # workers warm
    t0 = time.perf_counter()
    for _ in range(steps // s.num_envs):
        venv.step(rng.uniform(-1, 1, (s.num_envs, 2)).astype(np.float32))
    vec_rate = steps // s.num_envs * s.num_envs / (time.perf_counter() - t0)
    venv.close()
    env = make_env(s)
    env.reset(seed=0)

    def drive(n):
        for _ in range(n):
            _, _, done, trunc, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            if done or trunc:
                env.reset()

    drive(50)
    t0 = time.perf_counter()
    drive(steps)
    one_rate = steps / (time.perf_counter() - t0)
    print(f"== throughput (random actions in [-1, 1]; machine shared, nice 15): make_vec_env "
          f"({s.num_envs} envs, SubprocVecEnv) {vec_rate:.0f} env steps/s; one env (full "
          f"wrapper stack) {one_rate:.0f} steps/s")  # fmt: skip
    prof = cProfile.Profile()
    prof.enable()
    drive(steps)
    prof.disable()
    text = io.StringIO()
    stats = pstats.Stats(prof, stream=text)
    total = sum(v[3] for k, v in stats.stats.items() if k[2] == "drive")
    parts = {  # (file tail, function) -> label; cumulative seconds, nested parts overlap
        ("sim/simulator.py", "step"): "simulator step (physics, crowd, contacts)",
        ("envs/crowd_nav_env.py", "_observation"): "env observation (lidar, tracks, path)",
        ("sim/lidar.py", "scan"): "  of which lidar",
        ("drl_vo/preprocess.py", "__call__"): "DRL-VO preprocessing",
        ("drl_vo/reward.py", "terms"): "DRL-VO reward terms",
        ("drl_vo/reward.py", "vo_heading"): "  of which vo_heading",
        ("classical/common.py", "path_point"): "path_point (sub-goal; reward and obs)",
        ("drl_vo/training_env.py", "reset"): "resets (ContinuingCrowd, incl. planning)",
    }
    print(f"  cProfile of one env ({steps} steps, {total / steps * 1e3:.2f} ms/step profiled):")
    for (tail, func), label in parts.items():
        cum = sum(v[3] for k, v in stats.stats.items() if k[0].endswith(tail) and k[2] == func)
        print(f"    {label:44s} {cum / steps * 1e3:6.3f} ms/step {cum / total:5.1%}")
    stats.sort_stats("tottime").print_stats(12)
    print("  top 12 by own time:")
    print("\n".join("    " + line for line in text.getvalue().splitlines()[6:20]))


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sections", default="settings,legs,lockstep,measure")
    p.add_argument("--episodes", type=int, default=60, help="held-out chain episodes")
    p.add_argument("--seeds", type=int, default=3, help="evaluator seeds (20 trials each)")
    p.add_argument("--chain-seed", type=int, default=6000)
    p.add_argument("--reactions", default="attentive,pedsim", help="crowd reactions to measure")
    p.add_argument("--steps", type=int, default=2000, help="throughput steps")
    args = p.parse_args(argv)
    chosen = [x.strip() for x in args.sections.split(",") if x.strip()]
    for name in chosen:
        if name not in SECTIONS:
            raise SystemExit(f"unknown section {name!r}; known: {', '.join(SECTIONS)}")
    if "settings" in chosen:
        section_settings()
    if "legs" in chosen:
        section_legs()
    if "lockstep" in chosen:
        section_lockstep()
    if "measure" in chosen:
        reactions = [x.strip() for x in args.reactions.split(",") if x.strip()]
        section_measure(args.episodes, args.seeds, args.chain_seed, reactions)
    if "throughput" in chosen:
        section_throughput(args.steps)


if __name__ == "__main__":
    main()
