"""The layout a recording opens with: the map on the left, plots and the event log on the right."""

from __future__ import annotations

import rerun.blueprint as rrb

from crowdnav_bench.recorder import entities as E
from crowdnav_bench.world.schema import Extent

MARGIN = 0.5  # m of floor shown around the world's extent


def map_bounds(extent: Extent) -> rrb.VisualBounds2D:
    """The world's extent in the view's frame, which `scene.mirror_y` flips (y -> -y)."""
    return rrb.VisualBounds2D(
        x_range=[extent.xmin - MARGIN, extent.xmax + MARGIN],
        y_range=[-extent.ymax - MARGIN, -extent.ymin + MARGIN],
    )


def _plot(path: str, name: str, y_range: tuple[float, float] | None = None) -> rrb.TimeSeriesView:
    axis = rrb.ScalarAxis(range=y_range) if y_range is not None else None
    return rrb.TimeSeriesView(
        origin=path, name=name, plot_legend=rrb.PlotLegend(visible=False), axis_y=axis
    )


def make_blueprint(extent: Extent) -> rrb.Blueprint:
    """Map (y up, framed on the world) beside four plots and the trial log, on `step`."""
    scene = rrb.Spatial2DView(
        origin="/", contents=f"/{E.WORLD}/**", name="map", visual_bounds=map_bounds(extent)
    )
    plots = rrb.Vertical(
        _plot(E.SPEED, "speed (m/s)"),
        _plot(E.MIN_PED_DISTANCE, "min pedestrian gap (m)"),
        _plot(E.COMPUTE_TIME, "planner compute (ms)"),
        _plot(E.SUCCESS_RATE, "success so far", (0.0, 1.05)),
        rrb.TextLogView(origin=f"/{E.EVENTS}", name="trials"),
        row_shares=[1, 1, 1, 1, 1.4],
    )
    return rrb.Blueprint(
        rrb.Horizontal(scene, plots, column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed", timeline=E.STEP, play_state="paused"),
    )
