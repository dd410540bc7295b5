"""The IK-and-statics problem's evaluation in C++ (``src/ik_core``)."""

from collections.abc import Callable

import numpy as np

pinocchio_version: str

class ContactRows:
    def __init__(
        self,
        joint: int,
        in_joint: np.ndarray,
        joint_to_surface: np.ndarray,
        placed: bool,
        target_inverse: np.ndarray,
        center: np.ndarray,
        axes: np.ndarray,
        outward: np.ndarray,
        offsets: np.ndarray,
        points: np.ndarray,
        force_start: int,
        wrench_map: np.ndarray,
        face: np.ndarray,
        rolling: bool = False,
        tilt_cosine: float = 0.0,
        least_force: float = 0.0,
    ) -> None: ...

class StaticsProblem:
    def __init__(
        self,
        model: object,
        data: object,
        terms: list[ContactRows],
        nf: int,
        statics: bool,
        weight: float,
        tau_max: np.ndarray,
        joint_lower: np.ndarray,
        joint_upper: np.ndarray,
        area_floor: float,
        q_guide: np.ndarray,
        weights: np.ndarray,
        gamma: float,
        beta: float,
        target_term: int,
        target: np.ndarray,
        base_hessian: np.ndarray,
    ) -> None: ...
    def evaluate(
        self, q: np.ndarray, phi: np.ndarray, with_jacobians: bool
    ) -> tuple[
        np.ndarray,
        np.ndarray,
        np.ndarray,
        np.ndarray,
        float,
        np.ndarray,
        np.ndarray,
        dict[str, float],
        float,
        np.ndarray,
        np.ndarray,
    ]: ...
    def use_collisions(self, pairs: CollisionPairs) -> None: ...
    def use_foot_separation(
        self,
        left_joint: int,
        left_centre: np.ndarray,
        right_joint: int,
        right_centre: np.ndarray,
        base: int,
        separation: float,
    ) -> None: ...
    def pose_on_surface(
        self, term: int, with_jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray | None]: ...

class CollisionWorld:
    def __init__(
        self,
        robot_geometries: list[object],
        joints: np.ndarray,
        rotations: np.ndarray,
        origins: np.ndarray,
        box_centers: np.ndarray,
        box_halves: np.ndarray,
        supports: list[list[int]],
        scene_geometries: list[object],
        scene_rotations: np.ndarray,
        scene_translations: np.ndarray,
        scene_middles: np.ndarray,
        scene_halves: np.ndarray,
    ) -> None: ...

class CollisionPairs:
    margin: np.ndarray
    def __init__(
        self,
        world: CollisionWorld,
        first: np.ndarray,
        second: np.ndarray,
        margin: np.ndarray,
        activation: np.ndarray,
        gap_guard: float,
    ) -> None: ...
    def witnesses(self, data: object) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
    def pairs(
        self, data: object, rows: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
    def boxed(self, data: object) -> np.ndarray: ...
    def jacobian(
        self, data: object, rows: np.ndarray, points: np.ndarray, normal: np.ndarray
    ) -> np.ndarray: ...
    def rows(self, data: object, with_jacobians: bool) -> tuple[np.ndarray, np.ndarray]: ...

class DaqpSteps:
    def __init__(self) -> None: ...
    def solve(
        self,
        eq: np.ndarray,
        eq_jac: np.ndarray,
        ineq: np.ndarray,
        ineq_jac: np.ndarray,
        gradient: np.ndarray,
        hessian: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        mirrored: np.ndarray,
    ) -> tuple[np.ndarray | None, np.ndarray | None]: ...
    @property
    def dual(self) -> np.ndarray: ...

class Sqp:
    def __init__(
        self,
        problem: StaticsProblem,
        max_iterations: int,
        trust_radius: float,
        step_tol: float,
        cost_tol: float,
        stall_iterations: int,
        stall_ratio: float,
        tolerances: list[tuple[str, float]],
        compiled_qp: bool,
        fallback: Callable[..., tuple[np.ndarray | None, np.ndarray | None]] | None,
    ) -> None: ...
    def solve(
        self, q: np.ndarray, phi: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, int, bool, str, float, dict[str, float]]: ...
    def step_bounds(self, q: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]: ...
