r"""A capture-point bound for a single support: the QP may not let the robot tip over.

In single support the whole-body QP trades the COM task against the swinging body's;
when the swing needs more moment than the sole gives, the centre of pressure sits on an
edge and the COM walks off the sole (tilted spiral, seed 200: the COM 4 cm off its
target 1.5 s after lift-off, then a fall). Weights only move that trade; a
balance bound removes it. Of the linear inverted pendulum of height :math:`h` over the
support, :math:`\omega = \sqrt{g / h}`, the divergent component of motion (the capture
point; the chapter's ref. [50], Hopkins et al., and Englsberger et al.)

.. math::

    \xi = c_{xy} + \dot c_{xy} / \omega, \qquad
    \dot \xi = \dot c_{xy} + \ddot c_{xy} / \omega = \omega (\xi - p)

moves away from the centre of pressure :math:`p`: once :math:`\xi` leaves the support
polygon no centre of pressure brings it back. The bound keeps it inside a polygon
:math:`\{x : a_k^\top x \leq b_k\}` (the sole shrunk to ``scale`` about its centre,
projected along gravity) and lets it approach an edge at most at the rate of its
distance over the horizon :math:`T` — a damper on :math:`\xi`, in the manner of the
chapter's velocity dampers (§4.2.1):

.. math::

    a_k^\top (\xi + T \dot \xi) \leq b_k
    \iff \tfrac{T}{\omega} a_k^\top J_{c,xy}\, \ddot q
    \leq b_k - a_k^\top \big(\xi + T \dot c_{xy} + \tfrac{T}{\omega} \dot J_{c,xy} \dot q\big).

Held on the boundary, :math:`\dot \xi = 0` asks for the centre of pressure at
:math:`\xi` (with no change of angular momentum), inside the QP's own force polygon
when ``scale`` is below the controller's support scale: the bound stays feasible.
"""

from __future__ import annotations

import numpy as np

from mc_gym.contact.polyhedra import halfplanes_from_polygon
from mc_gym.controllers.control_contact import ControlContact
from mc_gym.controllers.control_state import Constraint, ControlState

__all__ = ["capture_point_rows"]

_GRAVITY = 9.81
_LEAST_HEIGHT = 0.05  # [m] a COM this low over its support is no inverted pendulum
_LEAST_SLOPE_COSINE = 0.5  # a support steeper than 60° has no polygon under the COM


def capture_point_rows(
    state: ControlState, contact: ControlContact, scale: float, horizon: float
) -> Constraint:
    """The bound's rows over :math:`\\ddot q` for the only support ``contact``, its
    force polygon (at ``contact``'s support scale) shrunk again to ``scale`` of the
    full polygon; no rows when the contact cannot carry the robot as a pendulum."""
    data, nv = state.data, state.nv
    none = Constraint(np.zeros((0, nv)), np.zeros(0))
    if contact.bilateral or contact.surface.normal[2] < _LEAST_SLOPE_COSINE:
        return none
    placement = data.oMi[contact.joint]
    vertices = contact.vertices @ placement.rotation.T + placement.translation
    centre = vertices.mean(axis=0)
    vertices = centre + (scale / contact.support_scale) * (vertices - centre)
    com, J = data.com[0], data.Jcom
    height = float(com[2] - centre[2])
    if height < _LEAST_HEIGHT:
        return none
    omega = np.sqrt(_GRAVITY / height)
    velocity = J[:2] @ state.v
    xi = com[:2] + velocity / omega
    A, b = halfplanes_from_polygon(vertices[:, :2])  # the sole's ring, seen from above
    G = (horizon / omega) * (A @ J[:2])
    h = b - A @ (xi + horizon * velocity + (horizon / omega) * state.com_drift[:2])
    return Constraint(G, h)
