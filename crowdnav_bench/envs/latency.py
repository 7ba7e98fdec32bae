"""Compute latency: a command decided from the observation at time t takes effect at t + S
(docs/evaluator.md, "Compute latency").

Settings (the env's ``latency=``, ``crowdnav-eval --latency``):

* ``none``: lock-step, the simulator waits for the planner (the default; results as before).
* ``fixed:S``: every decision takes S seconds.
* ``measured[:SCALE]``: a decision takes the planner call's own wall-clock time x SCALE
  (default 1). Not repeatable: the evaluator records each call's latency so that
  ``--replay-latency`` reruns the run with exactly those latencies.

Quantisation: a latency of L microseconds delays the command by ceil(L / physics_dt) physics
substeps (0.025 s by default): the command takes effect at the first substep boundary at or after
t + S, and the command in force before holds until then. The planner is busy until then and is
next called at the first control tick at or after it. All of it is integer arithmetic on
microseconds and substeps, so a latency sequence gives the same run bit for bit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

LATENCY_KINDS = ("none", "fixed", "measured")
MAX_LATENCY = 60.0  # s; a fixed latency above a minute is a typo (ms for s)
MAX_SCALE = 1000.0


@dataclass(frozen=True)
class Latency:
    """A parsed latency setting: kind, seconds (``fixed``) or scale (``measured``)."""

    kind: str = "none"
    seconds: float = 0.0
    scale: float = 1.0

    @property
    def text(self) -> str:
        """The canonical setting, as run specs record it."""
        if self.kind == "fixed":
            return f"fixed:{_number(self.seconds)}"
        if self.kind == "measured":
            return "measured" if self.scale == 1.0 else f"measured:{_number(self.scale)}"
        return "none"

    @property
    def repeatable(self) -> bool:
        """Whether the same seed gives the same run (not with wall-clock latencies)."""
        return self.kind != "measured"

    def latency_us(self, wall_seconds: float) -> int:
        """A decision's latency in whole microseconds, given the call's wall time."""
        if self.kind == "fixed":
            return round(self.seconds * 1e6)
        if self.kind == "measured":
            return round(wall_seconds * self.scale * 1e6)
        return 0


def _number(x: float) -> str:
    """3.0 -> "3", 0.3 -> "0.3": the shortest text that reads back as the same float."""
    return str(int(x)) if x.is_integer() else repr(x)


def parse_latency(value) -> Latency:
    """``"none"``, ``"fixed:0.3"``, ``"measured"``, ``"measured:3"`` (or a `Latency`) -> a
    `Latency`; a ValueError naming the setting and the value otherwise."""
    if isinstance(value, Latency):
        return value
    if value is None:
        return Latency()
    if not isinstance(value, str):
        raise ValueError(f"latency must be none, fixed:S or measured[:SCALE], got {value!r}")
    kind, sep, number = value.strip().partition(":")
    if kind not in LATENCY_KINDS or (kind == "none" and sep) or (kind == "fixed" and not sep):
        raise ValueError(f"latency must be none, fixed:S or measured[:SCALE], got {value!r}")
    if kind == "none":
        return Latency()
    try:
        x = float(number) if sep else 1.0
    except ValueError:
        x = math.nan
    if kind == "fixed":
        if not 0.0 <= x <= MAX_LATENCY:
            raise ValueError(
                f"latency fixed:S takes S in seconds 0..{MAX_LATENCY:g}, got {value!r}"
            )
        return Latency("fixed", seconds=x)
    if not 0.0 < x <= MAX_SCALE:
        raise ValueError(
            f"latency measured:SCALE takes a SCALE in (0, {MAX_SCALE:g}], got {value!r}"
        )
    return Latency("measured", scale=x)


class Actuation:
    """The command in force and the one in flight, counted in physics substeps of a trial.

    `decide` hands over a new command and its latency (only while `free`); `plan_tick` says what
    the next control period commands: ``(cmd, held, switch)`` for `Simulator.step`.
    """

    def __init__(self, substeps: int, physics_dt: float):
        self.substeps = int(substeps)
        self.substep_us = round(physics_dt * 1e6)
        if self.substep_us <= 0:
            raise ValueError(f"physics_dt {physics_dt!r} is below a microsecond")
        self.reset()

    def reset(self) -> None:
        """A new trial: nothing in flight, and the robot held at (0, 0) until its first command
        takes effect."""
        self.held = np.zeros(2)
        self.pending: np.ndarray | None = None
        self.effect = 0  # substep the pending command takes effect at
        self.now = 0  # substeps of the trial so far (always at a control tick between calls)

    @property
    def free(self) -> bool:
        """Whether the planner is free at this control tick: its last command took effect."""
        self._promote()
        return self.pending is None

    def delay_substeps(self, latency_us: int) -> int:
        """Substeps from the decision to its effect: the first boundary at or after t + S."""
        if latency_us < 0:
            raise ValueError(f"latency must be >= 0 microseconds, got {latency_us!r}")
        return -(-int(latency_us) // self.substep_us)

    def decide(self, cmd: np.ndarray, latency_us: int) -> None:
        if not self.free:
            raise RuntimeError("the planner is still busy: decide only when Actuation.free")
        self.pending = np.asarray(cmd, dtype=np.float64).reshape(2).copy()
        self.effect = self.now + self.delay_substeps(latency_us)
        self._promote()

    def plan_tick(self) -> tuple[np.ndarray, np.ndarray | None, int]:
        """``(cmd, held, switch)`` of the next control period, then the clock moves on."""
        self._promote()
        start, self.now = self.now, self.now + self.substeps
        if self.pending is not None and self.effect < self.now:
            cmd, held, switch = self.pending, self.held, self.effect - start
            self.held, self.pending = self.pending, None
            return cmd, held, switch
        return self.held, None, 0

    def _promote(self) -> None:
        if self.pending is not None and self.effect <= self.now:
            self.held, self.pending = self.pending, None


def step_with_latency(env, action):
    """`CrowdNavEnv.step` under a latency: the action is decided now and takes effect after its
    latency (``fixed``: the setting's; ``measured``: the wall time since the env last returned
    an observation x SCALE); control periods then run until the agent is free again or the
    episode ends. Returns that tick's observation, the reward summed over the periods, and the
    last period's info with ``contacts`` of all of them."""
    wall = time.perf_counter() - env.returned_at
    env.decide(action, env.latency.latency_us(wall))
    total, contacts = 0.0, []
    while True:
        obs, reward, terminated, truncated, info = env.tick()
        total += reward
        contacts += info.get("contacts", [])
        if terminated or truncated or env.actuation.free:
            break
    if "contacts" in info:
        info["contacts"] = contacts
    env.returned_at = time.perf_counter()
    return obs, total, terminated, truncated, info
