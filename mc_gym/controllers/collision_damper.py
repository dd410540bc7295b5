r"""Collision avoidance by velocity dampers (§4.2.1, eq. 32-34, Fig. 12).

For a pair of bodies at distance :math:`d < d_i` (coal, witness points :math:`p_1, p_2`,
unit normal :math:`n` from the first to the second),

.. math::

    \dot d = n^\top (\dot p_2 - \dot p_1), \qquad
    \ddot d \approx n^\top (J_{p_2} \ddot q + \dot J_{p_2} \dot q - J_{p_1} \ddot q - \dot J_{p_1} \dot q)

(eq. 33-34), and the distance one control period ahead may shrink no faster than

.. math::

    \dot d + \bar t \ddot d \geq -\max\Big(\xi \frac{(d - d_s)^+}{d_i - d_s},\
    \sqrt{2 a (d - d_s)^+}\Big).

The first term is eq. 32 (printed in the chapter without its minus sign; with it,
:math:`d \to d_s` makes the allowed approach speed vanish, as Fig. 12 describes).
The second, the speed from which the pair can still stop before :math:`d_s` at a
deceleration :math:`a`, lets a pair enter the influence zone at speed and brake in
time. A pair that approaches faster than allowed anyway (the simulator is not the
model) is asked to brake at :math:`a`, not within one period: the bound is relaxed
to :math:`\dot d + \bar t \ddot d \geq \dot d + a \bar t`, which keeps the QP
feasible. An environment body has :math:`J_{p_2} = 0`.

The limb a step moves to its place may come as close to the trunk as the configuration
the controller takes the robot to has it (:meth:`CollisionDamper.room`): a pair of a
link of that limb and a link of the trunk that it has closer than :math:`d_s` keeps
that distance as its security. The planner keeps links that no contact places at no
margin from each other (``Capabilities``): G1's planned step onto a ladder's first
rung has its hip roll link touching the pelvis's, and held 5 mm apart the hip could not
roll the foot in between the rails (seed 6: the sole stopped against a rail, 2.4 cm
under the rung). The other pairs keep :math:`d_s`, measured in MuJoCo: with no
security between all the links a step does not place (the planner's margins), a sole
crossing in front of the stance leg on the stepping stones (seed 0, step 38) rubbed its
knee along the other hip and hung there; with the goal's distance between every pair
it has closer, the stairs' seed 5 brought an arm against the torso, its shoulder onto
the handrail, and the COM stopped 3.7 cm short; between the moving limb and any other
link, the cargo bay's one executed plan (seed 4) lost its step 26, a knee landing 1 N
short of its touchdown force after a leg had come against a wrist at step 24. Pairs
with the scene keep :math:`d_s` too: those a planned configuration has closer are its
contacts, which the dampers leave out while they touch.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from mc_gym.controllers.collision_witnesses import CollisionWitnesses, PairRows
from mc_gym.controllers.control_state import Constraint, ControlState
from mc_gym.planning.collision_constraints import CollisionConstraints

__all__ = ["CollisionDamper"]

_CREEP = 2e-3  # [m/s] approach speed always allowed (numerical drift of held bodies)


class CollisionDamper:
    r"""Dampers for every pair within its influence distance (eq. 32-34).

    The narrow phase (coal distances, witness points) runs every ``refresh`` ticks; in
    between, each pair keeps its rows and its distance is carried forward with its
    rate, :math:`d \leftarrow d + \dot d \, \bar t` (second order in the motion over a
    few milliseconds).

    Args:
        pairs: the body pairs and their broad phase (their ``activation`` and
            ``self_activation`` are :math:`d_i`).
        period: :math:`\bar t` [s].
        security: :math:`d_s` [m].
        damping: :math:`\xi` [m/s].
        deceleration: :math:`a` [m/s²].
        refresh: ticks between two narrow phases.
    """

    def __init__(
        self,
        pairs: CollisionConstraints,
        period: float,
        security: float = 0.005,
        damping: float = 0.5,
        deceleration: float = 10.0,
        refresh: int = 1,
    ) -> None:
        self.pairs, self.period, self.security = pairs, period, security
        self._witnesses = CollisionWitnesses(pairs)
        self.damping, self.deceleration, self.refresh = damping, deceleration, max(1, refresh)
        self._rows: PairRows | None = None
        self._age = 0
        self.room(None)

    def room(self, goal: tuple[pin.Data, Sequence[int], Sequence[int]] | None) -> None:
        """Each pair's security: :math:`d_s`, or less for a robot body on one of the
        goal's first joints and one on its second ones that the goal's configuration
        (``data`` after its kinematics) has closer, down to 0. None: :math:`d_s` for
        every pair."""
        pairs = self.pairs
        self._security = np.full(len(pairs.first), self.security)
        if goal is None:
            return
        data, moving, still = goal
        near = pairs.witnesses(data)
        own = pairs.is_self[near.pair]
        rows, distance = near.pair[own], near.distance[own]
        on = [np.isin(pairs.joint, list(joints)) for joints in (moving, still)]  # per piece
        first, second = pairs.first[rows], pairs.second[rows]
        between = (on[0][first] & on[1][second]) | (on[1][first] & on[0][second])
        self._security[rows[between]] = np.clip(distance[between], 0.0, self.security)

    def rows(self, state: ControlState) -> Constraint:
        r""":math:`G \ddot q \leq h` at the state."""
        narrow = self._rows is None or self._age >= self.refresh
        if narrow:
            self._rows, self._age = self._witnesses.rows(state), 0
        assert self._rows is not None
        jacobian, drift, distance, influence, pair = self._rows
        rate = jacobian @ state.v
        if not narrow:
            distance = distance + self.period * rate
            self._rows = self._rows._replace(distance=distance)
        self._age += 1
        security = self._security[pair]
        margin = np.maximum(distance - security, 0.0)
        allowed = np.maximum(
            self.damping * margin / (influence - security),
            np.sqrt(2.0 * self.deceleration * margin),
        )
        # A pair already approaching faster than allowed brakes at a, not at once; and
        # a creep of a few mm/s is let through: pairs that contacts hold still (a foot
        # on its step by the next riser) read such rates from numerical drift alone.
        allowed = np.maximum(allowed, -rate - self.deceleration * self.period)
        allowed = np.maximum(allowed, _CREEP)
        # -(t dd/dq) qdd <= d_dot + t drift + allowed
        return Constraint(-self.period * jacobian, rate + self.period * drift + allowed)
