"""`Recorder`: an observer that logs one evaluation run to one ``.rrd`` file, headless.

One recording per run (planner x world x crowd x mode x seed), the unit the protocol runs and
the unit one wants to watch: a run's 20 trials share one running crowd, so they belong on one
timeline, while different runs would only overlap on it. Sweeps get one file per run
(`recording_path`). Calls, in the order the protocol makes them::

    rec = Recorder("runs/x.rrd")
    rec.begin_run(env, {"run_id": ..., "planner": ...})     # after the first env.reset
    for each trial:
        rec.trial_start(env, i)                           # after that trial's env.reset
        for each step:
            rec.log_step(env, obs, info, planner.debug, compute_s)   # after env.step
        rec.trial_end(i, record)                          # the protocol's trial record
    rec.end_run()                                         # always (try/finally): writes the footer

Timelines: ``step`` (control steps since the crowd started, ``sim.time / control_period``) and
``sim_time`` (simulated seconds). A planner acts on the state of step k and the env then moves
to step k+1, so its debug layers and compute time are stamped at step k, beside the state the
planner saw: scrubbing to a step shows the situation and the plan made from it. An interaction
scenario's trials each restart the simulator's clock with a fresh crowd; the protocol sets
`Recorder.time_offset` before each, so its trials follow one another on the timelines.
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import rerun as rr

from crowdnav_bench.recorder import debug as dbg
from crowdnav_bench.recorder import entities as E
from crowdnav_bench.recorder import scene
from crowdnav_bench.recorder.blueprint import make_blueprint
from crowdnav_bench.recorder.columns import ColumnBuffer

OUTCOME_LEVEL = {"success": rr.TextLogLevel.INFO, "timeout": rr.TextLogLevel.WARN}


@dataclass(frozen=True)
class RecorderConfig:
    """What goes into a recording, and how thinly: the knobs that set the file size."""

    lidar_stride: int = 3  # log every n-th beam's hit (1080 beams -> 360)
    planner_debug: bool = True
    debug: dbg.DebugConfig = field(default_factory=dbg.DebugConfig)
    flush_every: int = 100  # steps buffered before they are written (see `columns`)

    def __post_init__(self) -> None:
        if self.lidar_stride < 1 or self.flush_every < 1:
            raise ValueError("lidar_stride and flush_every must be >= 1")


class RecorderError(RuntimeError):
    """A recorder call out of order (e.g. `log_step` before `begin_run`)."""


class Recorder:
    """Logs one run; see the module docstring for the call order."""

    def __init__(self, path: str | Path, config: RecorderConfig | None = None):
        self.path = Path(path)
        self.config = config or RecorderConfig()
        self._stream: rr.RecordingStream | None = None
        self._rows: ColumnBuffer | None = None
        self._lidar: scene.LidarHits | None = None
        self._pose: np.ndarray | None = None  # robot pose at the last logged state
        self._step = 0
        self._time = 0.0
        self.time_offset = 0.0  # s added to the simulator's clock on the timelines
        self._debug_last: dict[str, np.ndarray] = {}  # last row of each debug layer seen
        self._finished = 0
        self._contacts: dict[str, list] = {}  # cause -> contact points of the current trial
        self._successes = 0

    # ------------------------------------------------------------------ run
    def begin_run(self, env: Any, run_meta: Mapping[str, Any] | None = None) -> None:
        """Open the file and log the static world, the crowd and the robot at the start."""
        if self._stream is not None:
            raise RecorderError("begin_run called twice; one Recorder records one run")
        meta = dict(run_meta or {})
        self.path.parent.mkdir(parents=True, exist_ok=True)
        stream = rr.RecordingStream(E.APPLICATION_ID, recording_id=uuid.uuid4())
        stream.save(self.path, default_blueprint=make_blueprint(env.world.extent))
        # Wall-clock timelines would only clutter the time panel: the run has its own clocks.
        stream.set_log_time_enabled(False)
        stream.set_log_tick_enabled(False)
        self._stream = stream
        self._rows = ColumnBuffer(stream, self.config.flush_every)
        lidar = env.cfg.lidar
        self._lidar = scene.LidarHits(
            env.sim.lidar.angles, lidar.range_max, self.config.lidar_stride
        )
        name = str(meta.get("run_id") or f"{env.world.name} p{env.num_pedestrians}")
        stream.send_recording_name(name)
        if meta:
            stream.send_property("run", rr.AnyValues(**{k: str(v) for k, v in meta.items()}))
        peds, cfg = len(env.sim.ped_pos), env.cfg
        static = scene.static_world(env.world, env.changed_map, peds, cfg.crowd.radius)
        static += scene.robot_constants(cfg.robot.radius)
        for path, item in static:
            stream.log(path, item, static=True)
        self._set_time(env)
        self._stamp()
        stream.log(E.EVENTS, rr.TextLog(f"run {name} begins", level=rr.TextLogLevel.INFO))
        self._log_state(env, None)

    def end_run(self, run_record: Mapping[str, Any] | None = None) -> None:
        """Log the run's summary line, flush and close the file (idempotent)."""
        stream = self._stream
        if stream is None:
            return
        # The evaluator's run record keeps its figures under "metrics"; `drive` passes them bare.
        summary = (run_record or {}).get("metrics", run_record) or {}
        if summary.get("success_rate") is not None:
            self._stamp()
            text = f"run ends: success rate {float(summary['success_rate']):.0%}"
            stream.log(E.EVENTS, rr.TextLog(text, level=rr.TextLogLevel.INFO))
        if self._rows is not None:
            self._rows.flush()
        stream.flush()
        stream.disconnect()  # finalises the file sink: the footer goes out here
        self._stream = self._rows = None

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.end_run()

    # ------------------------------------------------------------------ trials
    def trial_start(self, env: Any, trial: int) -> None:
        """A trial's global path, goal and start event; call after its ``env.reset``."""
        self._set_time(env)
        stream = self._stamp()
        for path, item in scene.trial_layers(env.global_path, env.goal, env.goal_tolerance):
            stream.log(path, item)
        x, y, _ = env.sim.robot.pose
        gx, gy = env.goal
        text = (
            f"trial {trial}: start ({x:.1f}, {y:.1f}) -> goal ({gx:.1f}, {gy:.1f}), "
            f"limit {env.time_limit:.0f} s"
        )
        stream.log(E.EVENTS, rr.TextLog(text, level=rr.TextLogLevel.INFO))
        self._log_state(env, None)  # a restart after a failure teleports the robot
        for cause in self._contacts:  # markers show the current trial's contacts only
            self._contacts[cause] = []
            stream.log(f"{E.CONTACTS}/{cause}", rr.Points2D(np.zeros((0, 2), np.float32)))

    def trial_end(self, trial: int, record: Mapping[str, Any]) -> None:
        """Outcome event and the success rate so far, from the protocol's trial record."""
        stream = self._stamp()
        outcome = str(record.get("outcome"))
        self._finished += 1
        self._successes += bool(record.get("success", outcome == "success"))
        text = f"trial {trial}: {outcome}"
        if record.get("time") is not None:
            text += f" after {float(record['time']):.1f} s"
        if record.get("reason"):
            text += f" ({record['reason']})"
        level = OUTCOME_LEVEL.get(outcome, rr.TextLogLevel.ERROR)
        stream.log(E.EVENTS, rr.TextLog(text, level=level))
        stream.log(E.SUCCESS_RATE, rr.Scalars(self._successes / self._finished))
        self._buffer().flush()  # a trial's rows are on disk once the trial is over

    # ------------------------------------------------------------------ steps
    def log_step(
        self,
        env: Any,
        obs: Mapping[str, np.ndarray] | None,
        info: Mapping[str, Any] | None = None,
        planner_debug: Mapping[str, Any] | None = None,
        compute_time: float | None = None,
    ) -> None:
        """The state after one ``env.step``; ``planner_debug``/``compute_time`` (seconds) are
        those of the `act` that produced the step's command and go on the step before."""
        rows = self._buffer()
        if self._pose is not None:  # stamped at the state the planner acted on
            if compute_time is not None:
                rows.scalar(E.COMPUTE_TIME, self._step, self._time, 1e3 * float(compute_time))
            if self.config.planner_debug:
                self._log_debug(planner_debug)
        self._set_time(env)
        self._log_state(env, obs, info)
        if info and info.get("contacts"):
            self._log_contacts(info["contacts"])
        rows.step_done()

    def _log_contacts(self, contacts: list[Mapping[str, Any]]) -> None:
        """A marker at each contact that began in the step, coloured by who caused it, and an
        event line with its measurements."""
        stream = self._stamp()
        for c in contacts:
            cause = str(c["cause"])
            self._contacts.setdefault(cause, []).append(c["position"])
            text = (
                f"contact, {cause}-caused: pedestrian {c['pedestrian']} at "
                f"{math.degrees(c['bearing']):.0f} deg, closing {c['pedestrian_closing']:.2f} m/s, "
                f"robot {c['robot_speed']:.2f} m/s (closing {c['robot_closing']:.2f})"
            )
            level = rr.TextLogLevel.ERROR if cause == "robot" else rr.TextLogLevel.WARN
            stream.log(E.EVENTS, rr.TextLog(text, level=level))
        for cause, points in self._contacts.items():
            stream.log(
                f"{E.CONTACTS}/{cause}",
                rr.Points2D(np.asarray(points, np.float32).reshape(-1, 2), radii=E.CONTACT_MARKER,
                            colors=E.CONTACT_COLOUR.get(cause, (255, 0, 0))),
            )  # fmt: skip

    # ------------------------------------------------------------------ internals
    def _require(self) -> rr.RecordingStream:
        if self._stream is None:
            raise RecorderError("call begin_run(env, ...) first (or the run has ended)")
        return self._stream

    def _buffer(self) -> ColumnBuffer:
        self._require()
        assert self._rows is not None  # set together with the stream
        return self._rows

    def _set_time(self, env: Any) -> None:
        """The current step; per-step rows carry it themselves (`columns`), so the stream's
        clock is only set, in `_stamp`, before the few rows logged one by one."""
        self._time = self.time_offset + float(env.sim.time)
        self._step = round(self._time / env.cfg.control_period)

    def _stamp(self) -> rr.RecordingStream:
        stream = self._require()
        stream.set_time(E.STEP, sequence=self._step)
        stream.set_time(E.SIM_TIME, duration=self._time)
        return stream

    def _log_state(
        self, env: Any, obs: Mapping[str, np.ndarray] | None, info: Mapping[str, Any] | None = None
    ) -> None:
        rows, k, t = self._buffer(), self._step, self._time
        sim, cfg = env.sim, env.cfg
        pose = sim.robot.pose
        pos = np.asarray(sim.ped_pos, dtype=np.float32).reshape(-1, 2)
        vel = np.asarray(sim.ped_vel, dtype=np.float32).reshape(-1, 2)
        rows.add(E.PEDESTRIANS, rr.Points2D, k, t, positions=pos)
        rows.add(E.PED_VELOCITY, rr.Arrows2D, k, t, origins=pos, vectors=vel)
        here = np.array([pose[:2]], dtype=np.float32)
        rows.add(E.ROBOT, rr.Points2D, k, t, positions=here)
        heading = scene.heading_vector(pose[2], cfg.robot.radius)
        rows.add(E.HEADING, rr.Arrows2D, k, t, origins=here, vectors=heading)
        if obs is not None and "scan" in obs:  # what the robot's lidar reported this step
            assert self._lidar is not None  # set by begin_run
            rows.add(E.LIDAR, rr.Points2D, k, t, positions=self._lidar(pose, obs["scan"]))
        rows.scalar(E.SPEED, k, t, float(sim.robot.v))
        gap = info.get("min_pedestrian_distance") if info else sim.min_pedestrian_distance()
        if gap is not None and math.isfinite(gap):  # no crowd: nothing to plot
            rows.scalar(E.MIN_PED_DISTANCE, k, t, float(gap))
        self._pose = pose

    def _log_debug(self, debug: Mapping[str, Any] | None) -> None:
        """Layers of the last `act`, at the step it acted on. A layer the planner stopped
        producing gets an empty row, or the viewer would keep showing a stale plan."""
        rows, stream = self._buffer(), self._require()
        layers = dbg.debug_layers(debug, self._pose, self.config.debug)
        for name in self._debug_last.keys() - layers.keys():
            layers[name] = dbg.empty_layer(name, self._debug_last[name])
        for name, value in layers.items():
            entity = f"{E.PLANNER}/{name}"
            if name not in self._debug_last:
                stream.log(entity, dbg.layer_style(name), static=True)
            fields = dbg.layer_fields(name, value)
            rows.add(entity, dbg.layer_archetype(name), self._step, self._time, **fields)
            self._debug_last[name] = value
