"""DRL-VO's training settings: one frozen dataclass read by the training script, its
environment, the imitation warm start and the checkpoint loader (kept apart from ``train.py`` so
those modules do not import the script that imports them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from crowdnav_bench.sim.config import REACTIONS
from crowdnav_bench.sim.global_planner import SEARCHES

HERE = Path(__file__).resolve().parent
WARM_STARTS = ("dagger", "weights", "pure_pursuit", "none")


@dataclass(frozen=True)
class TrainSettings:
    # environment
    world: str = "lobby"
    num_pedestrians: int = 35
    control_period: float = 0.05  # DRL-VO's 20 Hz
    min_goal_distance: float = 4.0
    max_goal_distance: float = 15.0
    # s per training episode; None: the evaluator's rule, 60 s + 3 x global-path length / v_max
    time_limit: float | None = 45.0
    # Share of episodes driven without the global plan (the straight line, as in the
    # evaluator's no-plan cells), drawn per episode (training_env.PlanMix).
    no_plan_fraction: float = 0.0
    # The env's global_search: "astar" plans resets several times faster (same path costs,
    # possibly other equally cheap paths); "dijkstra" is how the shipped weights trained.
    global_search: str = "dijkstra"
    goal_tolerance: float = 0.5  # the evaluator's
    fresh_crowd_every: int = 10  # episodes; the others keep the running crowd (1 = never)
    # The crowd's reaction to the robot (SimConfig crowd.robot_reaction), pinned here rather
    # than inherited from SimConfig so a change of the evaluator's default never moves training
    # silently. "pedsim": the evaluator's default since 2026-12-21, and the reaction the shipped
    # weights (2026-12-15) trained under (then every pedestrian contact ended the episode).
    robot_reaction: str = "pedsim"
    num_envs: int = 2  # one worker process per core
    # 0: SB3's SubprocVecEnv, one env per process (the shipped weights); K > 0: the benchmark's
    # batched vector env (vec_env.BatchedVecEnv), K envs per worker process, the first
    # `parent_envs` of them stepped in the training process meanwhile
    envs_per_worker: int = 0
    parent_envs: int = 0
    seed: int = 0
    # network
    network: str = "light"  # or "paper" (ResNet-style; about 30x slower per forward pass)
    # tanh-bounded Gaussian mean (network.DrlVoPolicy): without it PPO drove the speed mean
    # past full speed, where sampled actions all clip to 1 and braking is never tried again.
    bounded_mean: bool = True
    # PPO (DRL-VO's heads). A low learning rate, so the first updates do not undo the warm
    # start (the runs of 2026-12-14/15 used 1e-4, once 3e-4, without a clear gain), and 4096
    # samples per update for a steadier gradient (the shipped run of 2026-12-15 used both).
    learning_rate: float = 5e-5
    n_steps: int = 2048  # per env; 4096 samples per update
    batch_size: int = 512
    n_epochs: int = 5
    # The public code's 0.99 looks about 5 s ahead at 20 Hz; with it the dense progress terms
    # of a fast approach outweighed the collision penalty. 0.995 looks about 10 s ahead.
    gamma: float = 0.995
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = 0.03
    # Exploration std after the warm start: 0.22 of the [-1, 1] range (e^-1.5), narrower than
    # the earlier run's 0.37 so sampled rollouts stay nearer the evaluated deterministic policy
    # (a choice, not compared).
    log_std_init: float = -1.5
    # Warm start of a fresh run (a resume keeps its own policy): "dagger" loads
    # `warm_start_weights` (default <out_dir>/checkpoints/drl_vo_dagger.pt, written by
    # imitation.py), "weights" loads the policy file `warm_start_weights` names (e.g. the
    # shipped weights, to fine-tune them), "pure_pursuit" clones pure pursuit here with the bc_*
    # settings, "none" starts PPO from a random policy.
    warm_start: str = "pure_pursuit"
    warm_start_weights: str | None = None
    bc_steps: int = 80_000
    bc_noise: float = 0.15  # std of the noise added to executed expert commands ([-1, 1] units)
    bc_epochs: int = 8
    bc_batch: int = 256
    bc_lr: float = 1e-3
    # run control
    total_timesteps: int = 10_000_000
    max_hours: float = 2.5  # per run; rerun to continue
    checkpoint_minutes: float = 8.0
    # Every `validate_every` env steps (0: never) the deterministic policy drives the
    # --validate chain's first `validate_episodes` trials; the best is kept as
    # checkpoints/drl_vo_best_validated.pt, the history in state.json's "validations".
    validate_every: int = 60_000
    validate_episodes: int = 50
    validation_seed: int = 5000  # first reset of the validation chain (--validate too)
    # The validation chain's crowd (None: the training crowd). Where pure pursuit is at the
    # ceiling (attentive, 35 people) validation cannot tell candidates apart; "pedsim" or 55
    # people can (experiments/investigations/drl_vo_gap.py).
    validation_reaction: str | None = None
    validation_peds: int | None = None
    curve_window: int = 100  # episodes in the rolling success rate
    # One thread: on a shared 2-core machine a second OpenMP thread mostly spin-waits for a busy
    # core (measured: an update batch took 4x the CPU time and 7x the wall time with two).
    torch_threads: int = 1
    # Threads for the PPO update alone (None: torch_threads). The env workers wait while the
    # update runs, so its cores are free then; rollouts go back to torch_threads. Two gave
    # 1.3x the env steps/s of one (docs/drl_vo.md, Throughput).
    update_threads: int | None = 2
    out_dir: str = str(HERE)
    # When set, every checkpoint also writes the policy as <snapshot_dir>/drl_vo_<steps>.pt, so
    # candidates for the shipped weights can be compared with --validate after the run.
    snapshot_dir: str | None = None
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.num_envs < 1 or self.n_steps * self.num_envs % self.batch_size:
            raise ValueError("n_steps * num_envs must be a positive multiple of batch_size")
        if self.network not in ("light", "paper"):
            raise ValueError(f"network must be 'light' or 'paper', got {self.network!r}")
        if not 0.0 <= self.no_plan_fraction <= 1.0:
            raise ValueError(f"no_plan_fraction must be in [0, 1], got {self.no_plan_fraction!r}")
        for name, allowed in (("robot_reaction", REACTIONS),
                              ("validation_reaction", (None, *REACTIONS))):  # fmt: skip
            if getattr(self, name) not in allowed:
                raise ValueError(
                    f"{name} must be one of {', '.join(REACTIONS)}, got {getattr(self, name)!r}"
                )
        if self.envs_per_worker < 0 or not 0 <= self.parent_envs <= self.num_envs:
            raise ValueError(
                f"envs_per_worker must be >= 0 and parent_envs in [0, num_envs], got "
                f"{self.envs_per_worker} and {self.parent_envs}"
            )
        if self.parent_envs and not self.envs_per_worker:
            raise ValueError("parent_envs needs envs_per_worker > 0 (the batched vector env)")
        if self.global_search not in SEARCHES:
            raise ValueError(f"global_search must be one of {SEARCHES}, got {self.global_search!r}")
        if self.warm_start not in WARM_STARTS:
            raise ValueError(f"warm_start must be one of {WARM_STARTS}, got {self.warm_start!r}")
        if self.warm_start == "weights" and not self.warm_start_weights:
            raise ValueError("warm_start='weights' needs warm_start_weights (a policy .pt file)")
