"""Beyond the six worlds: every benchmark planner in two scenarios imported from PEDSIM XML
(worlds/pedsim/: a room with an information-desk queue and standing groups, and an airport hall
with check-in queues and shop attractions), to see whether the planners' ranking carries over
to crowds that queue, stand and stop. Global plan, 35 pedestrians, 5 seeds of 7 goals (the
smaller scenario's route has 7 goals); every planner paired against PRIEST on the same seeds.
Run from the repository root:

    python experiments/imported_scenarios.py [--workers 2] [--fresh]

Writes experiments/results/imported_scenarios.{md,csv} and imported_scenarios_success.{md,csv}.
"""

from all_worlds import VARIANTS, planner_tables
from common import GLOBAL, Grid, parse_args, run_variant

NAME = "imported_scenarios"
# Paths relative to the repository root, so the stored runs name the same world anywhere.
GRID = Grid(
    worlds=["worlds/pedsim/social_contexts.xml", "worlds/pedsim/airport_activities.xml"],
    peds=[35],
    modes=[GLOBAL],
    seeds=5,
    goals=7,
)


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    return planner_tables(NAME, "Imported PEDSIM scenarios", GRID, results)


if __name__ == "__main__":
    print(main())
