"""Run every benchmark and print the README's table: ``python -m benchmarks``.

``python -m benchmarks soak [STATICS [WBC [TASK ...]]]`` runs only the soak (by default
10 000 decisions per task with ``low_level="statics"`` and 500 with ``"wbc"``, every task).
"""

from __future__ import annotations

import platform
import sys

from benchmarks.agent_benchmarks import heldout_rows, inference_rows, throughput_rows
from benchmarks.contact_benchmarks import polygon_rows, query_rows, wrench_cone_rows
from benchmarks.controller_benchmarks import realtime_rows, tick_rows
from benchmarks.env_benchmarks import decision_rows
from benchmarks.execution_benchmarks import execution_rows
from benchmarks.ik_benchmarks import ik_rows, pure_ik_rows
from benchmarks.ik_requests import replay_rows, side_by_side_rows
from benchmarks.mpc_benchmarks import mpc_rows
from benchmarks.mpc_execution_benchmarks import mpc_execution_rows
from benchmarks.search_benchmarks import search_rows
from benchmarks.sim_benchmarks import step_overhead_rows, steps_per_second_rows
from benchmarks.soak_benchmarks import STATICS_DECISIONS, WBC_DECISIONS, soak_rows
from benchmarks.timing import print_table
from mc_gym.envs import TASK_IDS


def main(argv: list[str]) -> int:
    """Print machine information and the benchmark table (only the soak's with ``soak``)."""
    print(
        f"python {sys.version.split()[0]} on {platform.machine()}, {platform.processor() or platform.platform()}"
    )
    if argv[:1] == ["soak"]:
        counts = [int(n) for n in argv[1:3]]
        print_table(soak_rows(*counts, tasks=tuple(argv[3:]) or TASK_IDS))
        return 0
    rows = [
        *polygon_rows(),
        *query_rows(),
        *wrench_cone_rows(),
        *step_overhead_rows(),
        *ik_rows(),
        *pure_ik_rows(),
        *replay_rows(),
        *side_by_side_rows(),
        *steps_per_second_rows(),
        *search_rows(),
        *tick_rows(),
        *realtime_rows(),
        *mpc_rows(),
        *execution_rows("g1"),
        *execution_rows("talos", seed_count=3),
        *mpc_execution_rows(),
        *decision_rows(),
        *inference_rows(),
        *throughput_rows(),
        *heldout_rows(),
        *soak_rows(STATICS_DECISIONS, WBC_DECISIONS),
    ]
    print_table(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
