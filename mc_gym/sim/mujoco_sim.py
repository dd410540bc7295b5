"""One MuJoCo model of a robot (from its URDF) in a scene; pinocchio conventions outside.

Pinocchio's configuration is ``[x y z, qx qy qz qw, joints]`` with its joint order;
MuJoCo's is ``[x y z, qw qx qy qz, joints]`` in its own order. Pinocchio's free-flyer
velocity is ``[v, ω]`` in the base frame; MuJoCo's free joint takes the linear
velocity in the world frame and ω in the base frame. This class converts both ways,
so that controllers never see MuJoCo's conventions.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin

from mc_gym.exceptions import InvalidConfigurationError
from mc_gym.robots.robot import (
    Robot,
    padded_surfaces,
    robots_data_dir,
    rolling_pad,
    surface_pad,
)
from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.scenes.scene import Scene

__all__ = ["MujocoSim"]

_SURFACE_RGBA = [0.62, 0.66, 0.72, 1.0]
_GRASP_RGBA = [0.85, 0.55, 0.2, 1.0]
_OBSTACLE_RGBA = [0.55, 0.45, 0.38, 1.0]
_COLLISION_GROUP = 3  # MuJoCo draws geom groups 0-2 by default


def _robot_spec(robot: Robot) -> mujoco.MjSpec:
    """The robot's URDF as an MjSpec with a free joint and resolved mesh paths."""
    text = Path(robot.urdf).read_text()
    text = text.replace("package://example-robot-data/robots/", f"{robots_data_dir()}/")
    # Keep mesh paths and every body (robot surface sites hang on them); keep the
    # visual meshes, which MuJoCo imports as non-colliding geoms.
    compiler = (
        '<mujoco><compiler strippath="false" fusestatic="false" discardvisual="false"/></mujoco>'
    )
    text = re.sub(r"(<robot[^>]*>)", r"\1" + compiler, text, count=1)
    spec = mujoco.MjSpec.from_string(text)
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.contype:
            # Collision meshes in group 3, hidden by default: a picture draws the visual
            # meshes only (both drawn cost a software renderer 40 % more per frame).
            geom.group = _COLLISION_GROUP
    root = spec.worldbody.first_body()
    root.add_freejoint(name="root")
    return spec


def _slab(spec: mujoco.MjSpec, surface: EnvSurface) -> None:
    """A convex slab under a surface polygon (the polygon is its top face), on a static
    body of its own (``surface_<name>``: contact exclusions name bodies)."""
    top = surface.vertices
    bottom = top - surface.thickness * surface.normal
    mesh = spec.add_mesh(name=f"surface_{surface.name}")
    mesh.uservert = np.vstack([top, bottom]).ravel().tolist()
    body = spec.worldbody.add_body(name=f"surface_{surface.name}")
    body.add_geom(
        name=f"surface_{surface.name}",
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=f"surface_{surface.name}",
        rgba=_GRASP_RGBA if surface.graspable else _SURFACE_RGBA,
        friction=[surface.mu, 0.005, 0.0001],
    )


def _box(spec: mujoco.MjSpec, box: Box) -> None:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, box.rotation.ravel())
    spec.worldbody.add_geom(
        name=f"obstacle_{box.name}",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=box.half_extents.tolist(),
        pos=box.center.tolist(),
        quat=quat.tolist(),
        rgba=_OBSTACLE_RGBA,
    )


class MujocoSim:
    """MuJoCo simulation of ``robot`` in ``scene``, torque-controlled.

    Args:
        robot: the robot (its URDF is MuJoCo's source too).
        scene: the scene; None for the robot alone above a floor.
        timestep: integration step [s].

    Attributes:
        model: the ``mujoco.MjModel``.
        data: the ``mujoco.MjData``.
    """

    def __init__(self, robot: Robot, scene: Scene | None = None, timestep: float = 0.002) -> None:
        self.robot = robot
        self.scene = scene
        self.timestep = timestep
        spec = _robot_spec(robot)
        spec.option.timestep = timestep
        # Elliptic cones with a high impedance ratio: MuJoCo's soft friction otherwise
        # lets loaded feet creep (mm/s) under steady tangential forces.
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
        spec.worldbody.add_light(
            name="sun",
            pos=[0, 0, 4],
            dir=[0.2, 0.1, -1],
            type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        )
        spec.worldbody.add_light(
            name="fill", pos=[2, -2, 3], dir=[-0.5, 0.5, -0.6], diffuse=[0.4, 0.4, 0.4]
        )
        self._add_backdrop(spec)
        if scene is None:
            spec.worldbody.add_geom(
                name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1]
            )
        else:
            for surface in scene.surfaces.values():
                _slab(spec, surface)
            for box in scene.obstacles:
                _box(spec, box)
            self._exclude_grasped_wrists(spec, scene)
        self._add_surface_sites(spec)
        self._add_grips(spec)
        self._add_actuators(spec)
        root = spec.worldbody.first_body()
        root.add_camera(
            name="track",
            mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
            pos=[1.8, -2.6, 1.2],
            xyaxes=[0.82, 0.57, 0, -0.2, 0.29, 0.94],
        )
        self._compile(spec, root.name)
        start = robot.q_home if scene is None else scene.q_start
        overlapping = self._overlapping_links(start)
        if overlapping:  # excluded, and the model built again
            for first, second in overlapping:
                spec.add_exclude(bodyname1=first, bodyname2=second)
            self._compile(spec, root.name)
        mujoco.mj_resetData(self.model, self.data)  # the check leaves no state behind
        self._renderer: Any = None
        if scene is not None:
            self.set_configuration(scene.q_start)

    # --- model assembly ------------------------------------------------------------

    def _compile(self, spec: mujoco.MjSpec, root: str) -> None:
        """The model and data of ``spec``, and the indices read from them."""
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._index_joints()
        self._root_body = self.model.body(root).id

    def _overlapping_links(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Pairs of robot links whose collision geometry interpenetrates at q, the start
        configuration the planner certified free of collisions: neighbours whose meshes
        overlap by design, which the planner's collision model does not pair (Talos'
        base and thighs, 8 cm deep standing). MuJoCo excludes only a body and its parent
        from contact and would push such a pair apart from rest (Talos, no torque: 665
        N m on the hip pitch, joint accelerations of 3 400 rad/s²)."""
        self.set_configuration(q)
        mujoco.mj_forward(self.model, self.data)
        model, pairs = self.model, set()
        for contact in self.data.contact[: self.data.ncon]:
            bodies = (model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2])
            own = all(model.body_rootid[b] == self._root_body for b in bodies)
            if own and contact.dist < 0:
                first, second = sorted(model.body(b).name for b in bodies)
                pairs.add((first, second))
        return sorted(pairs)

    def _add_surface_sites(self, spec: mujoco.MjSpec) -> None:
        """A site per robot surface, at its frame, to read surface poses from MuJoCo,
        and a contact pad (a thin box on the polygon's rectangle, just inside it) for
        each of :func:`~mc_gym.robots.robot.padded_surfaces`.

        The site hangs on the link that the surface frame's parent joint moves; that
        link's body frame sits at ``link_placement`` in the pinocchio joint frame.
        """
        model = self.robot.model
        padded = padded_surfaces(self.robot.surfaces)
        for name, surface in self.robot.surfaces.items():
            frame = model.frames[model.getFrameId(surface.frame)]
            link = model.frames[model.getFrameId(self._link_of(name))]
            local = link.placement.inverse() * frame.placement * surface.placement
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, local.rotation.ravel())
            body = spec.body(link.name)
            body.add_site(
                name=f"robot_surface_{name}",
                pos=local.translation.tolist(),
                quat=quat.tolist(),
                size=[0.01] * 3,
            )
            if name not in padded:
                continue
            if surface.rolling:  # a point contact: a sphere on the polygon's centre
                radius, pad = rolling_pad(surface)
                shape, size = mujoco.mjtGeom.mjGEOM_SPHERE, [radius, 0.0, 0.0]
            else:  # the pad the collision model has too
                half, pad = surface_pad(surface)
                shape, size = mujoco.mjtGeom.mjGEOM_BOX, half.tolist()
            body.add_geom(
                name=f"pad_{name}",
                type=shape,
                size=size,
                pos=local.act(pad.translation).tolist(),
                quat=quat.tolist(),
                rgba=[0.2, 0.2, 0.2, 1.0],
            )

    def _add_grips(self, spec: mujoco.MjSpec) -> None:
        """A simulated grasp per gripper surface: a weld, off until :meth:`grasp`, of its
        link to a mocap body placed where the link is at the grasp (the rubber hands
        of G1 have no fingers; the weld stands for a closed gripper)."""
        for name, surface in self.robot.surfaces.items():
            if not surface.bilateral:
                continue
            spec.worldbody.add_body(name=f"grip_{name}", mocap=True)
            weld = spec.add_equality(
                name=f"grip_{name}",
                type=mujoco.mjtEq.mjEQ_WELD,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
                name1=self._link_of(name),
                name2=f"grip_{name}",
                active=False,
            )
            weld.data = [0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0]  # anchor, relpose = identity
            weld.solref = [2 * self.timestep, 1.0]  # as stiff as the time step allows

    def _exclude_grasped_wrists(self, spec: mujoco.MjSpec, scene: Scene) -> None:
        """No contact between a gripper's wrist (the link before the one that carries
        it) and the bars it may grasp, as in the planner's collision model: the wrist's
        hull reaches past the palm onto a held bar, where the simulated grasp (a weld,
        no fingers) puts it."""
        model = self.robot.model
        for robot_surface, env_surface in scene.allowed_pairs:
            if not (
                self.robot.surfaces[robot_surface].bilateral
                and scene.surfaces[env_surface].graspable
            ):
                continue
            wrist = self._joint_link(model.parents[self.robot.surface_joints[robot_surface]])
            spec.add_exclude(bodyname1=wrist, bodyname2=f"surface_{env_surface}")

    def _link_of(self, surface: str) -> str:
        """The link body that carries a robot surface."""
        return self._joint_link(self.robot.surface_joints[surface])

    def _joint_link(self, joint: int) -> str:
        """The link body a pinocchio joint moves."""
        return next(
            f.name
            for f in self.robot.model.frames
            if f.parentJoint == joint and f.type == pin.FrameType.BODY
        )

    def grasp(self, surface: str) -> None:
        """Close a gripper where its link is: the link is welded to the world."""
        body = self.data.body(self._link_of(surface))
        mocap = self.model.body(f"grip_{surface}").mocapid[0]
        self.data.mocap_pos[mocap] = body.xpos
        self.data.mocap_quat[mocap] = body.xquat
        self.data.eq_active[self.model.equality(f"grip_{surface}").id] = 1

    def release(self, surface: str) -> None:
        """Open a gripper."""
        self.data.eq_active[self.model.equality(f"grip_{surface}").id] = 0

    @property
    def grasped(self) -> set[str]:
        """The robot surfaces whose grippers are closed."""
        return {name for name, weld in self._grip_welds.items() if self.data.eq_active[weld]}

    @staticmethod
    def _add_backdrop(spec: mujoco.MjSpec) -> None:
        """A sky gradient and a visual-only ground grid far below the scene's surfaces."""
        spec.add_texture(
            name="sky",
            type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
            rgb1=[0.75, 0.82, 0.9],
            rgb2=[0.25, 0.3, 0.38],
            width=256,
            height=256,
        )
        spec.add_texture(
            name="grid",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            rgb1=[0.32, 0.35, 0.38],
            rgb2=[0.28, 0.31, 0.34],
            width=512,
            height=512,
        )
        material = spec.add_material(name="grid", texrepeat=[20, 20])
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
        spec.worldbody.add_geom(
            name="backdrop",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[20, 20, 0.1],
            pos=[0, 0, -0.3],
            material="grid",
            contype=0,
            conaffinity=0,
        )

    def _add_actuators(self, spec: mujoco.MjSpec) -> None:
        model = self.robot.model
        for name in self.robot.joint_names:  # the rotor inertia pinocchio's model has
            joint = model.joints[model.getJointId(name)]
            spec.joint(name).armature = float(model.armature[joint.idx_v])
        for name in self.robot.joint_names:
            joint = model.joints[model.getJointId(name)]
            effort = float(model.effortLimit[joint.idx_v])
            spec.add_actuator(
                name=name,
                target=name,
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                ctrllimited=True,
                ctrlrange=[-effort, effort],
            )

    def _index_joints(self) -> None:
        model = self.robot.model
        names = self.robot.joint_names
        self._qpos_index = np.array([self.model.joint(n).qposadr[0] for n in names])
        self._qvel_index = np.array([self.model.joint(n).dofadr[0] for n in names])
        self._pin_q_index = np.array([model.joints[model.getJointId(n)].idx_q for n in names])
        self._pin_v_index = np.array([model.joints[model.getJointId(n)].idx_v for n in names])
        self._actuator_index = np.array([self.model.actuator(n).id for n in names])
        # The pinocchio joint of each robot surface's link (public: judges use it), and
        # the joint moving each geom's body (-1 for the scene's geoms).
        self.surface_joints = self.robot.surface_joints
        # ... and of the link before it (0, the universe's, which bears nothing, for the
        # floating base's children): surface_forces counts both.
        parents = model.parents
        self._surface_names = list(self.surface_joints)
        links = list(self.surface_joints.values())
        self._surface_links = np.array(links)
        self._surface_before = np.array([parents[j] if parents[j] > 1 else 0 for j in links])
        self._geom_names = [
            self.model.geom(g).name.split("_", 1)[-1] for g in range(self.model.ngeom)
        ]
        self._contacts_key: tuple[float, int] | None = None
        self._contacts: tuple[np.ndarray, np.ndarray, np.ndarray] = (
            np.zeros(0, dtype=int),
            np.zeros(0, dtype=int),
            np.zeros((0, 3)),
        )
        self._geom_joint = np.full(self.model.ngeom, -1, dtype=int)
        for geom in range(self.model.ngeom):
            body = self.model.body(self.model.geom_bodyid[geom]).name
            if model.existFrame(body) and self.model.geom_bodyid[geom] != 0:
                self._geom_joint[geom] = model.frames[model.getFrameId(body)].parentJoint
        self._grip_welds = {  # gripper surface: its weld's equality id
            name: self.model.equality(f"grip_{name}").id
            for name, surface in self.robot.surfaces.items()
            if surface.bilateral
        }
        self._ctrl_range = self.model.actuator_ctrlrange[self._actuator_index]
        self._ctrl_low = self._ctrl_range[:, 0] - 1e-9
        self._ctrl_high = self._ctrl_range[:, 1] + 1e-9

    # --- state in pinocchio's conventions ----------------------------------------------

    def set_configuration(self, q: Any) -> None:
        """Set the configuration, given in pinocchio's convention, and zero the velocity."""
        q = self.robot.check_configuration(q)
        qpos = self.data.qpos
        qpos[0:3] = q[0:3]
        qpos[3:7] = [q[6], q[3], q[4], q[5]]
        qpos[self._qpos_index] = q[self._pin_q_index]
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def configuration(self) -> np.ndarray:
        """The configuration in pinocchio's convention."""
        qpos = self.data.qpos
        q = np.zeros(self.robot.model.nq)
        q[0:3] = qpos[0:3]
        q[3:7] = [qpos[4], qpos[5], qpos[6], qpos[3]]
        q[self._pin_q_index] = qpos[self._qpos_index]
        return q

    def velocity(self) -> np.ndarray:
        """The velocity in pinocchio's convention (free-flyer twist in the base frame)."""
        qvel = self.data.qvel
        rotation = self.data.xmat[self._root_body].reshape(3, 3)
        v = np.zeros(self.robot.model.nv)
        v[0:3] = rotation.T @ qvel[0:3]
        v[3:6] = qvel[3:6]
        v[self._pin_v_index] = qvel[self._qvel_index]
        return v

    def set_velocity(self, v: Any) -> None:
        """Set the velocity, given in pinocchio's convention."""
        v = np.asarray(v, dtype=float)
        if v.shape != (self.robot.model.nv,) or not np.all(np.isfinite(v)):
            raise InvalidConfigurationError(
                f"v must be a finite ({self.robot.model.nv},) vector, got shape {v.shape}"
            )
        rotation = self.data.xmat[self._root_body].reshape(3, 3)
        self.data.qvel[0:3] = rotation @ v[0:3]
        self.data.qvel[3:6] = v[3:6]
        self.data.qvel[self._qvel_index] = v[self._pin_v_index]
        mujoco.mj_forward(self.model, self.data)

    def com(self) -> np.ndarray:
        """The robot's centre of mass [m]."""
        return self.data.subtree_com[self._root_body].copy()

    def surface_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of a robot surface frame, read from MuJoCo."""
        site = self.data.site(f"robot_surface_{name}")
        return site.xpos.copy(), site.xmat.reshape(3, 3).copy()

    def scene_contacts(self) -> list[tuple[int, str, np.ndarray]]:
        """Contacts between the robot and the scene: (pinocchio joint moving the robot
        body, scene surface or obstacle name, world force the scene exerts on the robot
        [N])."""
        joints, others, forces = self._robot_scene_contacts()
        return [
            (int(joint), self._geom_names[other], force)
            for joint, other, force in zip(joints, others, forces, strict=True)
        ]

    def surface_forces(self) -> dict[str, np.ndarray]:
        """Per robot surface: the summed world force [N] the scene exerts on the links
        its frame's joint moves and on the link before them (none before the base's
        children): a body lands on its surface with either. G1's palm lands on its
        wrist: the wrist pitch link's end cap, on the wrist yaw axis, reaches 4.6 mm past
        the rubber hand's face at every yaw (IK-and-statics lets it sink 5 mm,
        ``contact_sink``), and held the palm 1.4 mm over the cargo bay's panels."""
        joints, _, forces = self._robot_scene_contacts()
        by_joint = np.zeros((self.robot.model.njoints, 3))
        np.add.at(by_joint, joints, forces)
        summed = by_joint[self._surface_links] + by_joint[self._surface_before]
        return dict(zip(self._surface_names, summed, strict=True))

    def _robot_scene_contacts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The robot-scene contacts as arrays: pinocchio joint (K,), scene geom (K,),
        world force on the robot (K, 3) [N]. Computed once per simulation state."""
        key = (self.data.time, self.data.ncon)
        if self._contacts_key != key:
            contact = self.data.contact
            geoms = np.column_stack([contact.geom1, contact.geom2])
            joints = self._geom_joint[geoms]
            k = np.flatnonzero((joints[:, 0] < 0) != (joints[:, 1] < 0))
            robot = (joints[k, 1] >= 0).astype(int)  # the robot's side of each contact
            # the force on geom2 from geom1 is the robot's when it is geom2
            forces = self._contact_forces(k) * (2 * robot - 1)[:, None]
            self._contacts = (joints[k, robot], geoms[k, 1 - robot], forces)
            self._contacts_key = key
        return self._contacts

    def _contact_forces(self, contacts: np.ndarray) -> np.ndarray:
        """World forces (K, 3) [N] on geom2 from geom1 of the given contacts, at once:
        with this model's elliptic cones, ``mj_contactForce`` copies a contact's first
        ``dim`` rows of ``efc_force`` (the normal, then the tangents) in its frame, whose
        rows are the normal and the tangents; an excluded contact has no rows."""
        contact = self.data.contact
        address, dim = contact.efc_address[contacts], contact.dim[contacts]
        axes = np.arange(3)
        present = (address[:, None] >= 0) & (axes < dim[:, None])
        local = np.zeros((len(contacts), 3))
        local[present] = self.data.efc_force[(address[:, None] + axes)[present]]
        frames = contact.frame[contacts].reshape(-1, 3, 3)
        return np.einsum("kji,kj->ki", frames, local)

    def step(self, torques: Any, steps: int = 1) -> None:
        """Apply joint torques (pinocchio joint order, [N m]) for ``steps`` steps.

        Raises:
            InvalidConfigurationError: torques of the wrong size, non-finite, or beyond
                the effort limits (nothing is clamped silently).
        """
        tau = np.asarray(torques, dtype=float)
        if tau.shape != self._ctrl_low.shape or not (
            np.all(tau >= self._ctrl_low) and np.all(tau <= self._ctrl_high)
        ):  # NaN fails both comparisons
            self._refuse(tau)
        self.data.ctrl[self._actuator_index] = tau
        mujoco.mj_step(self.model, self.data, nstep=steps)

    def _refuse(self, tau: np.ndarray) -> None:
        n = len(self._actuator_index)
        if tau.shape != (n,) or not np.all(np.isfinite(tau)):
            raise InvalidConfigurationError(
                f"torques must be a finite ({n},) vector, got shape {tau.shape}"
            )
        over = int(np.flatnonzero((tau < self._ctrl_low) | (tau > self._ctrl_high))[0])
        raise InvalidConfigurationError(
            f"torques[{over}] ({self.robot.joint_names[over]}) = {tau[over]:.3f} N m is beyond "
            f"its limit {self._ctrl_range[over, 1]:.3f}"
        )

    # --- pictures -----------------------------------------------------------------

    def overview_camera(self, azimuth: float = 135.0, elevation: float = -25.0) -> mujoco.MjvCamera:
        """A free camera that frames the robot and every scene surface."""
        points = [self.data.xpos[self._root_body]]
        if self.scene is not None:
            points += [s.vertices for s in self.scene.surfaces.values()]
            points += [box.corners() for box in self.scene.obstacles]
        cloud = np.vstack(points)
        low, high = cloud.min(axis=0), cloud.max(axis=0)
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = (low + high) / 2
        camera.distance = max(2.2, 1.3 * float(np.linalg.norm(high - low)))
        camera.azimuth, camera.elevation = azimuth, elevation
        return camera

    def robot_camera(
        self, distance: float = 2.4, azimuth: float = 135.0, elevation: float = -20.0
    ) -> mujoco.MjvCamera:
        """A free camera looking at the robot's centre of mass from ``distance`` [m]."""
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = self.data.subtree_com[self._root_body]
        camera.distance = distance
        camera.azimuth, camera.elevation = azimuth, elevation
        return camera

    def render(
        self,
        width: int = 640,
        height: int = 480,
        camera: str | mujoco.MjvCamera = "track",
        shadows: bool = True,
    ) -> np.ndarray:
        """An RGB picture (height, width, 3) uint8, headless with ``MUJOCO_GL=egl``.

        Args:
            width: picture width [px].
            height: picture height [px].
            camera: a camera name of the model (``track`` follows the COM) or a
                ``mujoco.MjvCamera`` such as :meth:`overview_camera`.
            shadows: cast shadows (a software renderer spends most of a frame on
                them: videos go without).
        """
        cast = self.model.light_castshadow.copy()
        if not shadows:
            self.model.light_castshadow[:] = 0
        if self._renderer is None or (self._renderer.width, self._renderer.height) != (
            width,
            height,
        ):
            if self._renderer is not None:
                self._renderer.close()
            self._renderer = mujoco.Renderer(self.model, height=height, width=width)
        self._renderer.update_scene(self.data, camera=camera)
        picture = self._renderer.render().copy()
        self.model.light_castshadow[:] = cast
        return picture

    def close(self) -> None:
        """Release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
