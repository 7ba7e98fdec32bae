"""Per-step rows, buffered and sent to rerun as columns.

Logging each entity each step with ``rr.log`` costs 50-200 us of Python per call, a dozen calls
per step: more than a simple planner and the simulator together. Buffering the raw arrays and
sending every ~100 steps with ``send_columns`` converts a whole column at once, about a hundred
times cheaper per row. The price: a process killed mid-run loses the rows since the last flush
(at most `flush_every` steps); a normal end or an exception that reaches ``end_run`` loses none.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import rerun as rr

from crowdnav_bench.recorder import entities as E


@dataclass
class Series:
    """The buffered rows of one entity: each row is one step's batch of each field.

    Every field of a row has the same length n (n points, n arrows, n strips, 1 scalar). The
    fields and their trailing shapes (e.g. T points per strip) are the series' signature; a
    row with another signature flushes the buffered ones first and starts a new column.
    """

    entity: str
    archetype: type[rr.AsComponents]
    names: tuple[str, ...] = ()
    signature: tuple = ()
    steps: list[int] = field(default_factory=list)
    times: list[float] = field(default_factory=list)
    rows: list[tuple[np.ndarray, ...]] = field(default_factory=list)

    def add(self, stream: rr.RecordingStream, step: int, time: float, fields: dict) -> None:
        names = tuple(fields)
        values = tuple(fields.values())
        signature = (names, *(v.shape[1:] for v in values))
        if signature != self.signature:
            self.flush(stream)
            self.names, self.signature = names, signature
        self.steps.append(step)
        self.times.append(time)
        self.rows.append(values)

    def flush(self, stream: rr.RecordingStream) -> None:
        if not self.steps:
            return
        lengths = [len(row[0]) for row in self.rows]
        data = {n: np.concatenate([row[i] for row in self.rows]) for i, n in enumerate(self.names)}
        columns = self.archetype.columns(**data).partition(lengths)
        stream.send_columns(self.entity, indexes=_indexes(self.steps, self.times), columns=columns)
        self.steps, self.times, self.rows = [], [], []


@dataclass
class ScalarSeries:
    """One plotted number per row: kept as Python floats, converted once per flush."""

    entity: str
    steps: list[int] = field(default_factory=list)
    times: list[float] = field(default_factory=list)
    values: list[float] = field(default_factory=list)

    def flush(self, stream: rr.RecordingStream) -> None:
        if not self.steps:
            return
        columns = rr.Scalars.columns(scalars=np.asarray(self.values, dtype=np.float64))
        stream.send_columns(self.entity, indexes=_indexes(self.steps, self.times), columns=columns)
        self.steps, self.times, self.values = [], [], []


def _indexes(steps: list[int], times: list[float]) -> list[rr.TimeColumn]:
    return [
        rr.TimeColumn(E.STEP, sequence=np.asarray(steps, dtype=np.int64)),
        rr.TimeColumn(E.SIM_TIME, duration=np.asarray(times, dtype=np.float64)),
    ]


class ColumnBuffer:
    """All per-step series of a recording; flushes them together every `flush_every` steps."""

    def __init__(self, stream: rr.RecordingStream, flush_every: int):
        self.stream = stream
        self.flush_every = flush_every
        self.series: dict[str, Series | ScalarSeries] = {}
        self._since_flush = 0

    def add(
        self, entity: str, archetype: type[rr.AsComponents], step: int, time: float, **fields
    ) -> None:
        """One row of ``entity``: fields are numpy arrays of equal length (the batch)."""
        series = self.series.get(entity)
        if series is None:
            series = self.series[entity] = Series(entity, archetype)
        series.add(self.stream, step, time, fields)

    def scalar(self, entity: str, step: int, time: float, value: float) -> None:
        series = self.series.get(entity)
        if series is None:
            series = self.series[entity] = ScalarSeries(entity)
        series.steps.append(step)
        series.times.append(time)
        series.values.append(value)

    def step_done(self) -> None:
        self._since_flush += 1
        if self._since_flush >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        for series in self.series.values():
            series.flush(self.stream)
        self._since_flush = 0
