"""Contact-physics benchmarks (issue: foundation): polygon, queries, wrench cones."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from benchmarks.timing import Row, interleaved, median_time
from mc_gym.contact import (
    ContactPatch,
    StaticEquilibriumRegion,
    contact_wrench_cone,
    in_static_equilibrium,
    static_equilibrium_polygon,
    wrench_span,
)

MU = 0.7


def four_patch_stance() -> list[ContactPatch]:
    """Feet on uneven ground, a hand on a wall and a hand on a table: 4 rectangles."""
    wall = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    return [
        ContactPatch.rectangle([0.0, 0.12, 0.0], np.eye(3), 0.11, 0.05, MU),
        ContactPatch.rectangle(
            [0.18, -0.14, 0.12],
            Rotation.from_euler("zx", [0.35, -0.25]).as_matrix(),
            0.11,
            0.05,
            MU,
        ),
        ContactPatch.rectangle([0.55, 0.35, 1.0], wall, 0.06, 0.04, MU),
        ContactPatch.rectangle(
            [0.35, -0.45, 0.8], Rotation.from_euler("z", 0.4).as_matrix(), 0.06, 0.04, MU
        ),
    ]


def _pypoman_polygon(patches: list[ContactPatch]) -> np.ndarray:
    from pypoman import project_polytope

    G = wrench_span(patches, np.zeros(3))
    count = G.shape[1]
    return np.array(
        project_polytope(
            (np.vstack([-G[4], G[3]]), np.zeros(2)),
            (-np.eye(count), np.zeros(count)),
            (G[[0, 1, 2, 5]], np.array([0.0, 0.0, 1.0, 0.0])),
            method="bretl",
            max_iter=1000,
        )
    )


def polygon_rows() -> list[Row]:
    """Bretl-Lall on 4 patches against pypoman's Bretl projection of the same LP."""
    patches = four_patch_stance()
    ours = static_equilibrium_polygon(patches)
    theirs = _pypoman_polygon(patches)
    area_ours, area_theirs = ConvexHull(ours).volume, ConvexHull(theirs).volume
    note = (
        f"{len(ours)} vs {len(theirs)} vertices, area {area_ours:.4f} vs {area_theirs:.4f} m² "
        f"({100 * abs(area_ours - area_theirs) / area_theirs:.3f} %)"
    )
    ours_time, theirs_time = interleaved(
        lambda: static_equilibrium_polygon(patches),
        lambda: _pypoman_polygon(patches),
        rounds=15,
        number=5,
    )
    return [
        Row(
            "static_equilibrium_polygon, 4 patches",
            ours_time,
            theirs_time,
            "pypoman Bretl",
            "≤ 0.5×",
            note,
        )
    ]


def query_rows() -> list[Row]:
    """A precomputed-region query against hpp-centroidal-dynamics' equilibrium LPs."""
    import hpp_centroidal_dynamics as hcd

    patches = four_patch_stance()
    region = StaticEquilibriumRegion(patches)
    com = np.array([*region.vertices.mean(axis=0), 0.8])
    positions = np.vstack([p.vertices for p in patches])
    normals = np.vstack([np.tile(p.normal, (len(p.vertices), 1)) for p in patches])
    rows = []
    for algorithm, label in (
        (hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_LP, "hpp LP"),
        (hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_DLP, "hpp DLP"),
    ):
        equilibrium = hcd.Equilibrium(
            "bench", 33.3, 4, hcd.SolverLP.SOLVER_LP_CLP, True, 1000, False
        )
        equilibrium.setNewContacts(positions, normals, MU, algorithm)
        assert equilibrium.computeEquilibriumRobustness(com)[1] >= 0 and region.contains(com)
        peer = median_time(
            lambda eq=equilibrium: eq.computeEquilibriumRobustness(com), repeat=30, number=200
        )
        rows.append(
            Row(
                "static-equilibrium query after precomputation",
                median_time(lambda: region.contains(com), repeat=30, number=2000),
                median_time(
                    lambda eq=equilibrium: eq.computeEquilibriumRobustness(com),
                    repeat=30,
                    number=200,
                ),
                label,
                "≤ 1×",
                f"precomputation {median_time(lambda: StaticEquilibriumRegion(patches), 10) * 1e3:.2f} ms",
            )
        )
        if label == "hpp LP":
            rows.append(
                Row(
                    "in_static_equilibrium, one LP, no precomputation",
                    median_time(lambda: in_static_equilibrium(patches, com), repeat=30, number=20),
                    peer,
                    label,
                    "reported",
                )
            )
    return rows


def wrench_cone_rows() -> list[Row]:
    """Facet enumeration of the multi-contact wrench cone for 2, 3 and 4 patches."""
    patches = four_patch_stance()
    rows = []
    for count in (2, 3, 4):
        subset = patches[:count]
        facets = len(contact_wrench_cone(subset, np.zeros(3)))
        rows.append(
            Row(
                f"contact_wrench_cone, {count} patches",
                median_time(lambda s=subset: contact_wrench_cone(s, np.zeros(3)), repeat=10),
                None,
                "",
                "reported",
                f"{facets} facets from {4 * 4 * count} rays",
            )
        )
    return rows
