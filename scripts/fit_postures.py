"""Fit contact surfaces and static postures for G1 and Talos; write ``configs/robots/*.yaml``.

Surfaces are measured on the URDF visual meshes: each is the face of the link's mesh
(optionally restricted to a box) whose outward normal is a given frame axis, namely the
extreme vertex plane along that axis and the extents of the vertices lying within ``BAND``
of it, pushed out to the collision meshes of its rigid body where they reach past it.
Postures solve ``scipy.optimize.least_squares`` over the free-flyer pose and joint angles
(joint-limit bounds) with residuals: contact vertices at z = 0, contact normals at -z, no
mesh point below the floor, COM at least ``COM_GOAL`` inside the support hull and near its
centroid, posture-specific tasks and a small pull towards a neutral posture.

Each posture is then verified from its joint angles alone: the contacts are placed on a
common best-fit plane, and the script asserts vertex heights within 2 mm, normals within
2 degrees of -z, COM margin >= 2 cm, no mesh point >5 mm below the floor and no convex-hull
self-penetration deeper than 1.5 cm between non-adjacent links.

Run: ``.venv/bin/python scripts/fit_postures.py`` (deterministic; rewrites both YAML files).
"""

from __future__ import annotations

import itertools
import sysconfig
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares
from scipy.spatial import ConvexHull

from mc_gym.robots.capabilities import CAPABILITIES

SHARE = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"
ROBOTS_DIR = SHARE / "example-robot-data" / "robots"
OUT_DIR = Path(__file__).resolve().parents[1] / "configs" / "robots"
BAND, COM_GOAL = 0.005, 0.04  # face band [m]; COM margin aimed at by the fit [m]
# [m] how far a collision mesh of a surface's body may reach past its face (within the
# IK-and-statics contact sink, IKStaticsConfig.contact_sink); farther, the face moves out
HULL_SLACK = 0.001
AX = {"x": 0, "y": 1, "z": 2}
ARCH_LENGTH = 0.03  # [m] of the sole strip under the ankle that stands on a ladder rung
Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None

# surface -> (frame, mesh links, outward normal axis, box in frame limiting the face, bilateral)
G1_SURF: dict[str, tuple[str, list[str], str, Box, bool]] = {}
TALOS_SURF: dict[str, tuple[str, list[str], str, Box, bool]] = {}
for s, sg in (("left", 1), ("right", -1)):
    G1_SURF |= {
        f"{s}_foot": (f"{s}_ankle_roll_link", [f"{s}_ankle_roll_link"], "-z", None, False),
        f"{s}_hand": (
            f"{s}_rubber_hand",
            [f"{s}_rubber_hand"],
            "-y" if sg > 0 else "+y",
            ((0.0, 0.06), (-1, 1), (-1, 1)),
            True,
        ),
        # knee cap, normal tilted 10 deg from +x towards +z (towards the thigh): with the plain +x
        # face flat on the floor the shin is level and the feet (ankle pitch <= 0.524) dig ~4 cm
        # into it; the tilt raises the shin 10 deg towards the feet so they clear the floor.
        f"{s}_knee": (
            f"{s}_knee_link",
            [f"{s}_knee_link"],
            "+x tilted 10deg to +z",
            ((-1, 1), (-1, 1), (-0.09, 0.04)),
            False,
        ),
        f"{s}_forearm": (
            f"{s}_elbow_link",
            [f"{s}_elbow_link"],
            "-z",
            ((0.0, 0.1), (-1, 1), (-1, 1)),
            False,
        ),
    }
    TALOS_SURF |= {
        f"{s}_foot": (f"{s}_sole_link", [f"leg_{s}_6_link"], "-z", None, False),
        f"{s}_hand": (f"gripper_{s}_base_link", [f"gripper_{s}_base_link"], "+x", None, True),
        f"{s}_knee": (
            f"leg_{s}_4_link",
            [f"leg_{s}_4_link"],
            "+x",
            ((-1, 1), (-0.04, 0.04), (-0.15, 0.0)),
            False,
        ),
        f"{s}_forearm": (
            f"arm_{s}_5_link",
            [f"arm_{s}_5_link"],
            "-x",
            ((-1, 1), (-1, 1), (0.02, 0.17)),
            False,
        ),
    }
G1_SURF["seat"] = ("pelvis", ["pelvis_contour_link"], "-z", None, False)
TALOS_SURF["seat"] = (
    "base_link",
    [f"leg_{s}_{i}_link" for s in ("left", "right") for i in (1, 2)],
    "-z",
    None,
    False,
)


def sym(
    d: dict[str, float], lr: tuple[str, str] = ("left", "right"), flip: tuple[str, ...] = ()
) -> dict[str, float]:
    """Mirror ``left`` joint values onto the right side, negating joints whose name contains ``flip``."""
    out = dict(d)
    for k, v in d.items():
        if lr[0] in k:
            out[k.replace(lr[0], lr[1])] = -v if any(f in k for f in flip) else v
    return out


G1_FLIP = ("roll", "yaw")
TALOS_FLIP = (
    "leg_left_1",
    "leg_left_2",
    "leg_left_6",
    "arm_left_1",
    "arm_left_2",
    "arm_left_3",
    "arm_left_5",
    "arm_left_7",
)
# posture -> (contacts, base xyz guess, base rpy guess, neutral joints, feet spacing [m] or 0)
Spec = tuple[list[str], list[float], list[float], dict[str, float], float]
G1_POST: dict[str, Spec] = {
    "stand": (
        ["left_foot", "right_foot"],
        [0, 0, 0.75],
        [0, 0, 0],
        sym(
            {
                "left_hip_pitch_joint": -0.2,
                "left_knee_joint": 0.4,
                "left_ankle_pitch_joint": -0.2,
                "left_shoulder_roll_joint": 0.15,
                "left_elbow_joint": 1.2,
            },
            flip=G1_FLIP,
        ),
        0.2,
    ),
    "sit": (
        ["seat", "left_foot", "right_foot"],
        [0, 0, 0.15],
        [0, 0, 0],
        sym(
            {
                "left_hip_pitch_joint": -2.1,
                "left_knee_joint": 2.0,
                "left_ankle_pitch_joint": -0.5,
                "left_hip_roll_joint": 0.15,
                "left_shoulder_pitch_joint": 0.3,
                "left_shoulder_roll_joint": 0.35,
                "left_elbow_joint": 1.0,
                "waist_pitch_joint": 0.0,
            },
            flip=G1_FLIP,
        ),
        0.0,
    ),
    "all_fours": (  # on knee caps and forearm undersides (the rubber hands cannot lie flat)
        ["left_knee", "right_knee", "left_forearm", "right_forearm"],
        [0, 0, 0.373],
        [0, 1.81, 0],
        sym(
            {
                "left_hip_pitch_joint": -1.6475,
                "left_knee_joint": 1.5816,
                "left_ankle_pitch_joint": 0.5,
                "left_shoulder_pitch_joint": -1.6815,
                "left_shoulder_roll_joint": 0.281,
                "left_shoulder_yaw_joint": 0.3418,
                "left_elbow_joint": -0.4243,  # 0 is a right angle on G1
                "left_wrist_pitch_joint": -0.5,  # lifts the hand off the floor
                "waist_pitch_joint": 0.2898,
            },
            flip=G1_FLIP,
        ),
        0.0,
    ),
    "kneel": (
        ["left_knee", "right_knee", "left_forearm", "right_forearm"],
        [0, 0, 0.3],
        [0, 0.9, 0],
        sym(
            {
                "left_hip_pitch_joint": -2.2,
                "left_knee_joint": 2.3,
                "left_ankle_pitch_joint": 0.5,
                "left_shoulder_pitch_joint": -2.2,
                "left_shoulder_roll_joint": 0.2,
                "left_elbow_joint": 1.0,
                "left_wrist_pitch_joint": -0.5,
                "waist_pitch_joint": 0.5,
            },
            flip=G1_FLIP,
        ),
        0.0,
    ),
    "crouch": (  # a guide posture under low ceilings (cargo_bay): pelvis 0.32 m lower
        ["left_foot", "right_foot"],
        [0, 0, 0.45],
        [0, 0, 0],
        sym(
            {
                "left_hip_pitch_joint": -1.2758,
                "left_knee_joint": 2.1034,
                "left_ankle_pitch_joint": -0.8,
                "left_shoulder_roll_joint": 0.15,
                "left_elbow_joint": 1.2,
                "waist_pitch_joint": 0.45,
            },
            flip=G1_FLIP,
        ),
        0.2,
    ),
}
TALOS_POST: dict[str, Spec] = {
    "stand": (
        ["left_foot", "right_foot"],
        [0, 0, 1.05],
        [0, 0, 0],
        sym(
            {
                "leg_left_3_joint": -0.3,
                "leg_left_4_joint": 0.6,
                "leg_left_5_joint": -0.3,
                "arm_left_2_joint": 0.15,
                "arm_left_4_joint": -0.3,
            },
            flip=TALOS_FLIP,
        ),
        0.2,
    ),
    "sit": (
        ["seat", "left_foot", "right_foot"],
        [0, 0, 0.32],
        [0, 0, 0],
        sym(
            {
                "leg_left_3_joint": -1.9,
                "leg_left_4_joint": 2.3,
                "leg_left_5_joint": -0.6,
                "arm_left_1_joint": -0.2,
                "arm_left_2_joint": 0.2,
                "arm_left_4_joint": -1.0,
                "torso_2_joint": 0.3,
            },
            flip=TALOS_FLIP,
        ),
        0.0,
    ),
    "all_fours": (
        ["left_knee", "right_knee", "left_hand", "right_hand"],
        [0, 0, 0.5],
        [0, 1.2, 0],
        sym(
            {
                "leg_left_3_joint": -1.3,
                "leg_left_4_joint": 1.6,
                "leg_left_5_joint": 0.6,
                "arm_left_2_joint": 0.15,
                "arm_left_4_joint": -0.3,
                "arm_left_6_joint": -1.2,
                "torso_2_joint": 0.3,
            },
            flip=TALOS_FLIP,
        ),
        0.0,
    ),
    "kneel": (
        ["left_knee", "right_knee", "left_hand", "right_hand"],
        [0, 0, 0.6],
        [0, 0.7, 0],
        sym(
            {
                "leg_left_3_joint": -0.6,
                "leg_left_4_joint": 1.6,
                "leg_left_5_joint": 0.6,
                "arm_left_2_joint": 0.15,
                "arm_left_4_joint": -0.2,
                "arm_left_6_joint": -1.2,
                "torso_2_joint": 0.6,
            },
            flip=TALOS_FLIP,
        ),
        0.0,
    ),
    "crouch": (  # a guide posture under low ceilings: the pelvis 0.6 m above the soles
        ["left_foot", "right_foot"],
        [0, 0, 0.6],
        [0, 0, 0],
        sym(
            {
                "leg_left_3_joint": -1.3695,
                "leg_left_4_joint": 2.4757,
                "leg_left_5_joint": -1.1061,
                "arm_left_2_joint": 0.15,
                "arm_left_4_joint": -0.3,
                "torso_2_joint": 0.6283,
            },
            flip=TALOS_FLIP,
        ),
        0.2,
    ),
}


class Robot:
    """Pinocchio model, collision geometry, floor sample points and contact surfaces."""

    def __init__(self, urdf: str, surf: dict[str, tuple[str, list[str], str, Box, bool]]) -> None:
        self.model = pin.buildModelFromUrdf(str(ROBOTS_DIR / urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.geom = pin.buildGeomFromUrdf(
            self.model, str(ROBOTS_DIR / urdf), pin.GeometryType.VISUAL, package_dirs=[str(SHARE)]
        )
        self.gdata = self.geom.createData()
        self.collision = pin.buildGeomFromUrdf(
            self.model,
            str(ROBOTS_DIR / urdf),
            pin.GeometryType.COLLISION,
            package_dirs=[str(SHARE)],
        )
        self.pts: list[tuple[int, np.ndarray]] = []  # (frame id, hull points in frame) per geometry
        self.raw: list[tuple[int, np.ndarray]] = []  # (frame id, all mesh vertices in frame)
        for go in self.geom.geometryObjects:
            fr = self.model.frames[go.parentFrame]
            M = fr.placement.inverse() * go.placement
            g = go.geometry
            if isinstance(g, coal.BVHModelBase):
                V = np.asarray(g.vertices())
                self.raw.append((go.parentFrame, (M.rotation @ V.T).T + M.translation))
                V = V[ConvexHull(V).vertices][:: max(1, len(V) // 3000)]
                V = V[np.linspace(0, len(V) - 1, min(len(V), 80)).astype(int)]  # floor sample
            else:  # primitives: a few points of their lowest extent suffice (spheres, cylinders)
                r = getattr(g, "radius", 0.0)
                V = np.array(
                    [
                        [sx * r, sy * r, sz * getattr(g, "halfLength", r)]
                        for sx, sy, sz in itertools.product((-1, 1), repeat=3)
                    ]
                )
            self.pts.append((go.parentFrame, (M.rotation @ V.T).T + M.translation))
        self.surf_spec = surf
        self.surfaces = {
            n: self.clear_of_hull(spec[0], self.face(*spec)) for n, spec in surf.items()
        }

    def clear_of_hull(self, frame: str, V: np.ndarray) -> np.ndarray:
        """The face pushed out along its normal to the collision meshes of its rigid body
        where they reach more than ``HULL_SLACK`` past it (G1's wrist, 11 mm thicker than
        the rubber hand whose face the palm is): a contact made with the face then leaves
        no piece of that body inside the surface (coal's and MuJoCo's). The link before
        it moves; IK-and-statics keeps it out (``IKStaticsConfig.contact_sink``)."""
        n = np.cross(V[1] - V[0], V[2] - V[1])
        n /= np.linalg.norm(n)
        q = pin.neutral(self.model)
        pin.framesForwardKinematics(self.model, self.data, q)
        fid = self.model.getFrameId(frame)
        joint = self.model.frames[fid].parentJoint
        reach = -np.inf
        for go in self.collision.geometryObjects:
            if go.parentJoint != joint or not isinstance(go.geometry, coal.BVHModelBase):
                continue
            M = self.data.oMf[fid].inverse() * self.data.oMi[joint] * go.placement
            P = np.asarray(go.geometry.vertices()) @ M.rotation.T + M.translation
            reach = max(reach, float((P @ n).max() - V[0] @ n))
        if reach <= HULL_SLACK:
            return V
        return V + np.ceil(reach * 1e4) / 1e4 * n

    def link_points(self, frame: str, links: list[str]) -> np.ndarray:
        """Mesh vertices of ``links`` expressed in ``frame`` at the neutral configuration."""
        q = pin.neutral(self.model)
        pin.framesForwardKinematics(self.model, self.data, q)
        oMf = self.data.oMf[self.model.getFrameId(frame)]
        out = []
        for fid, P in self.raw:
            if self.model.frames[fid].name in links:
                M = oMf.inverse() * self.data.oMf[fid]
                out.append((M.rotation @ P.T).T + M.translation)
        return np.vstack(out)

    def face(self, frame: str, links: list[str], axis: str, box: Box, _bil: bool) -> np.ndarray:
        """Rectangle (4x3, CCW seen from outside) on the extreme face of the mesh along ``axis``
        (a frame axis such as ``"+x"``, or ``"+x tilted 10deg to +z"`` for a tilted direction)."""
        P = self.link_points(frame, links)
        if box is not None:
            P = P[
                np.all(
                    [(P[:, i] >= lo) & (P[:, i] <= hi) for i, (lo, hi) in enumerate(box)], axis=0
                )
            ]
        if " tilted " in axis:  # e.g. "+x tilted 10deg to +z": support plane along a tilted normal
            base, rest = axis.split(" tilted ")
            deg, to = rest.split("deg to ")
            e = lambda a: (1.0 if a[0] == "+" else -1.0) * np.eye(3)[AX[a[1]]]  # noqa: E731
            t = np.radians(float(deg))
            n = np.cos(t) * e(base) + np.sin(t) * e(to)
            t2 = np.cross(e(to), e(base))  # in-plane axis kept by the tilt
            t2 /= np.linalg.norm(t2)
            t1 = np.cross(t2, n)  # t1 x t2 = n
            h = P @ n
            on = P[h >= h.max() - BAND]
            a, b = on @ t1, on @ t2
            corners = [
                (a.min(), b.min()),
                (a.max(), b.min()),
                (a.max(), b.max()),
                (a.min(), b.max()),
            ]
            return np.array([h.max() * n + u * t1 + v * t2 for u, v in corners])
        k, sgn = AX[axis[1]], (1.0 if axis[0] == "+" else -1.0)
        h = sgn * P[:, k]
        on = P[h >= h.max() - BAND]
        i, j = [(1, 2), (2, 0), (0, 1)][k]  # e_i x e_j = e_k
        if sgn < 0:
            i, j = j, i
        lo, hi = on.min(0), on.max(0)
        V = np.zeros((4, 3))
        for r, (a, b) in enumerate(
            [(lo[i], lo[j]), (hi[i], lo[j]), (hi[i], hi[j]), (lo[i], hi[j])]
        ):
            V[r, i], V[r, j], V[r, k] = a, b, sgn * h.max()
        return V

    def normal(self, name: str) -> np.ndarray:
        """Outward unit normal of a surface in its frame."""
        V = self.surfaces[name]
        n = np.cross(V[1] - V[0], V[2] - V[1])
        return n / np.linalg.norm(n)

    def q_of(self, joints: dict[str, float], base: np.ndarray) -> np.ndarray:
        """Configuration from base [xyz, rpy] and joint values by name."""
        q = pin.neutral(self.model)
        q[:3] = base[:3]
        q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(*base[3:6])).coeffs()
        for k, v in joints.items():
            q[self.model.joints[self.model.getJointId(k)].idx_q] = v
        return q

    def contact_world(self, q: np.ndarray, contacts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """World vertices (stacked) and normals of the contact surfaces at ``q`` (kinematics updated)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        Vs, Ns = [], []
        for c in contacts:
            M = self.data.oMf[self.model.getFrameId(self.surf_spec[c][0])]
            Vs.append(self.surfaces[c] @ M.rotation.T + M.translation)
            Ns.append(M.rotation @ self.normal(c))
        return np.vstack(Vs), np.array(Ns)

    def lowest(self, q: np.ndarray) -> np.ndarray:
        """Heights of all mesh hull points (after ``contact_world`` updated frames)."""
        return np.concatenate(
            [
                (P @ self.data.oMf[f].rotation.T + self.data.oMf[f].translation)[:, 2]
                for f, P in self.pts
            ]
        )


def hull_margin(p: np.ndarray, pts2d: np.ndarray) -> float:
    """Signed distance of ``p`` inside the 2D convex hull of ``pts2d`` (negative outside)."""
    eq = ConvexHull(pts2d).equations
    return float(-np.max(eq[:, :2] @ p + eq[:, 2]))


def fit(rob: Robot, spec: Spec) -> dict[str, float]:
    """Solve one posture; returns the joint angles by name."""
    contacts, xyz, rpy, neutral, spacing = spec
    m = rob.model
    names = [m.names[j] for j in range(2, m.njoints)]
    idx = [m.joints[j].idx_q for j in range(2, m.njoints)]
    # The joints keep the planner's joint margin from their limits (CAPABILITIES).
    margin = CAPABILITIES.joint_margin
    lo = np.r_[[-5, -5, 0, -np.pi, -np.pi, -np.pi], m.lowerPositionLimit[idx] + margin]
    hi = np.r_[[5, 5, 2, np.pi, np.pi, np.pi], m.upperPositionLimit[idx] - margin]
    x_ref = np.r_[xyz, rpy, [neutral.get(n, 0.0) for n in names]]
    x_ref = np.clip(x_ref, lo + 1e-6, hi - 1e-6)
    feet = [m.getFrameId(rob.surf_spec[f][0]) for f in ("left_foot", "right_foot")]

    def res(x: np.ndarray) -> np.ndarray:
        q = rob.q_of(dict(zip(names, x[6:], strict=True)), x[:6])
        V, N = rob.contact_world(q, contacts)
        com = pin.centerOfMass(m, rob.data, q)
        sup = V[:, :2]
        r = [30 * V[:, 2], 3 * (N[:, :2]).ravel(), 10 * np.minimum(rob.lowest(q) + 0.001, 0.0)]
        r += [
            np.atleast_1d(10 * max(0.0, COM_GOAL - hull_margin(com[:2], sup))),
            0.02 * (com[:2] - sup.mean(0)),
        ]
        if spacing:
            d = rob.data.oMf[feet[0]].translation - rob.data.oMf[feet[1]].translation
            Rb = pin.rpy.rpyToMatrix(0, 0, x[5])
            d = Rb.T @ d
            r.append(5 * np.array([d[0], d[1] - spacing]))
        r += [0.05 * (x[6:] - x_ref[6:]), 0.05 * np.r_[x[:2], x[5]]]
        return np.concatenate(r)

    sol = least_squares(
        res, x_ref, bounds=(lo, hi), x_scale=1.0, xtol=1e-12, ftol=1e-12, max_nfev=150
    )
    return {n: round(float(v), 4) for n, v in zip(names, sol.x[6:], strict=True) if abs(v) > 5e-5}


def verify(
    rob: Robot, joints: dict[str, float], contacts: list[str]
) -> tuple[float, float, float, float, list[str]]:
    """Place the robot from joint angles only; return (height err mm, normal err deg, COM margin m,
    floor penetration mm, colliding non-adjacent mesh pairs)."""
    q = rob.q_of(joints, np.zeros(6))
    V, N = rob.contact_world(q, contacts)
    n = -N.mean(0)
    n /= np.linalg.norm(n)  # common floor normal (pointing up) in the base frame
    ang = np.degrees(np.arccos(np.clip(-N @ n, -1, 1))).max()
    h = V @ n
    off = 0.5 * (h.max() + h.min())  # floor plane offset
    t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    T = np.c_[t1, np.cross(n, t1)].T
    com = pin.centerOfMass(rob.model, rob.data, q)
    margin = hull_margin(T @ com, V @ T.T)
    R = pin.SE3.Identity()
    R.rotation = np.c_[T.T, n].T  # world := [t1 t2 n]^T base
    R.translation = np.array([0, 0, -off])
    qw = q.copy()
    Mb = R * pin.XYZQUATToSE3(q[:7])
    qw[:7] = pin.SE3ToXYZQUAT(Mb)
    rob.contact_world(qw, contacts)
    floor = float(min(0.0, rob.lowest(qw).min()))
    pin.updateGeometryPlacements(rob.model, rob.data, rob.geom, rob.gdata, qw)
    hits = []
    par = rob.model.parents
    for a, b in itertools.combinations(range(rob.geom.ngeoms), 2):
        ja, jb = rob.geom.geometryObjects[a].parentJoint, rob.geom.geometryObjects[b].parentJoint
        if ja == jb or par[ja] == jb or par[jb] == ja or par[par[ja]] == jb or par[par[jb]] == ja:
            continue  # links within two joints (e.g. across a 2-DoF ankle) touch by design
        ga, gb = (rob.geom.geometryObjects[i].geometry for i in (a, b))
        cr = coal.CollisionResult()
        tfa, tfb = coal.Transform3s(rob.gdata.oMg[a]), coal.Transform3s(rob.gdata.oMg[b])
        if coal.collide(ga, tfa, gb, tfb, coal.CollisionRequest(), cr):
            hits.append(f"{rob.geom.geometryObjects[a].name}/{rob.geom.geometryObjects[b].name}")
    return float(np.abs(h - off).max() * 1e3), float(ang), margin, -floor * 1e3, hits


def arch(sole: np.ndarray) -> np.ndarray:
    """The sole rectangle cut to its ``ARCH_LENGTH`` strip across the foot, centred below
    the ankle (the frame origin), same winding."""
    V = sole.copy()
    V[:, 0] = np.where(V[:, 0] < V[:, 0].mean(), -ARCH_LENGTH / 2, ARCH_LENGTH / 2)
    return V


def write_yaml(
    name: str,
    rob: Robot,
    urdf: str,
    hands: str | None,
    posts: dict[str, dict[str, float]],
    specs: dict[str, Spec],
) -> None:
    """Write ``configs/robots/<name>.yaml`` (surfaces from the meshes, fitted postures)."""
    L = [
        f"# Generated by scripts/fit_postures.py; surfaces measured on the {name} visual meshes.",
        f"name: {name}",
        "# Reflected rotor inertia of every joint [kg m²] (IsaacLab's G1 value; for Talos untuned).",
        "armature: 0.01",
        f"urdf: {urdf}",
    ]
    if hands:
        L.append(f"urdf_with_hands: {hands}")
    L.append("surfaces:")
    for s, (frame, _links, axis, _box, bil) in rob.surf_spec.items():
        V = rob.surfaces[s]
        vs = ", ".join("[" + ", ".join(f"{c:.4f}" for c in v) + "]" for v in V)
        L += [
            f"  {s}:",
            f"    frame: {frame}",
            f"    vertices: [{vs}]  # outward normal {axis}",
            f"    bilateral: {str(bil).lower()}",
        ]
    for side in ("left", "right"):
        frame, _links, axis, _box, _bil = rob.surf_spec[f"{side}_foot"]
        V = arch(rob.surfaces[f"{side}_foot"])
        vs = ", ".join("[" + ", ".join(f"{c:.4f}" for c in v) + "]" for v in V)
        L += [
            f"  {side}_foot_arch:  # the sole's strip under the ankle: on a ladder rung",
            f"    frame: {frame}",
            f"    vertices: [{vs}]  # outward normal {axis}",
            "    bilateral: false",
        ]
    L.append("postures:  # radians; joints left out are 0")
    for p, j in posts.items():
        L.append(f"  # contacts: [{', '.join(specs[p][0])}]")
        L.append(f"  {p}: {{" + ", ".join(f"{k}: {v}" for k, v in j.items()) + "}")
    L.append("posture_contacts:")
    L += [f"  {p}: [{', '.join(specs[p][0])}]" for p in posts]
    path = OUT_DIR / f"{name}.yaml"
    # Hand-written sections after posture_contacts (hand_variant_surfaces) are kept.
    previous = path.read_text() if path.is_file() else ""
    marker = "\n# The variant with dexterous hands"
    kept = previous[previous.index(marker) :] if marker in previous else ""
    path.write_text("\n".join(L) + "\n" + kept.lstrip("\n") if kept else "\n".join(L) + "\n")


def main() -> None:
    """Fit, verify and write both robots."""
    cfg: list[tuple[str, str, str | None, Any, dict[str, Spec]]] = [
        (
            "g1",
            "g1_description/urdf/g1_29dof_rev_1_0.urdf",
            "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
            G1_SURF,
            G1_POST,
        ),
        ("talos", "talos_data/robots/talos_reduced.urdf", None, TALOS_SURF, TALOS_POST),
    ]
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    for name, urdf, hands, surf, specs in cfg:
        rob = Robot(urdf, surf)
        for s, V in rob.surfaces.items():
            print(f"{name:6s} {s:14s} {surf[s][0]:24s} size {np.ptp(V, 0).round(3)}")
        posts: dict[str, dict[str, float]] = {}
        for p, spec in specs.items():
            joints = fit(rob, spec)
            hz, ang, mar, fl, hits = verify(rob, joints, spec[0])
            m = rob.model
            q = rob.q_of(joints, np.zeros(6))
            in_lim = bool(
                np.all(q[7:] >= m.lowerPositionLimit[7:] + CAPABILITIES.joint_margin - 1e-9)
                and np.all(q[7:] <= m.upperPositionLimit[7:] - CAPABILITIES.joint_margin + 1e-9)
            )
            ok = in_lim and hz <= 2.0 and ang <= 2.0 and mar >= 0.02 and fl <= 5.0 and not hits
            print(
                f"{name:6s} {p:10s} height err {hz:7.3f} mm  normal err {ang:6.3f} deg  COM margin {mar:6.3f} m"
                f"  floor pen {fl:5.1f} mm  self-collisions {hits or 'none'}  {'OK' if ok else 'FAILED (not written)'}"
            )
            if ok:
                posts[p] = joints
        assert "stand" in posts, name
        for p, joints in posts.items():  # what is written meets every tolerance
            hz, ang, mar, fl, hits = verify(rob, joints, specs[p][0])
            assert hz <= 2.0 and ang <= 2.0 and mar >= 0.02 and fl <= 5.0 and not hits, (name, p)
        write_yaml(name, rob, urdf, hands, posts, specs)


if __name__ == "__main__":
    main()
