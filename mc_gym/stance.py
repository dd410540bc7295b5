"""The stance data model shared by scenes, planners, controllers and envs (§3).

A :class:`Contact` pairs a robot surface with an environment surface, by name; a
:class:`Stance` is an immutable set of contacts (σ in §3); a move adds or removes
one contact. Nothing here knows a robot model or a solver.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from enum import Enum

from mc_gym.exceptions import InvalidStanceError

__all__ = ["AddContact", "Contact", "ContactKind", "Move", "RemoveContact", "Stance"]


class ContactKind(str, Enum):
    """How a contact enters the IK-and-statics problem (§3.2, Fig. 9)."""

    FIXED = "fixed"  # c: at its pose, bears force in its friction cone
    ZERO_FORCE = "zero_force"  # ĉ: at its pose, carries no force (about to be removed)
    FREE = "free"  # c̄: on the surface, pose chosen by the solver, no force yet


Pose = tuple[float, float, float]


def _pose(value: Iterable[float] | None, field_name: str) -> Pose | None:
    if value is None:
        return None
    pose = tuple(float(v) for v in value)
    if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
        raise InvalidStanceError(
            f"{field_name} must be three finite numbers (x, y, yaw), got {value}"
        )
    return pose[0], pose[1], pose[2]


@dataclass(frozen=True)
class Contact:
    """A robot surface on an environment surface.

    Attributes:
        robot_surface: name of the robot surface (``left_foot``, ...).
        env_surface: name of the environment surface.
        pose: (x [m], y [m], yaw [rad]) of the robot surface's frame in the
            environment surface's frame; None only for a ``free`` contact.
        kind: ``fixed``, ``zero_force`` or ``free`` (plain strings accepted); only
            ``fixed`` contacts bear force (§3.2: ĉ and c̄ carry none).
    """

    robot_surface: str
    env_surface: str
    pose: Pose | None = None
    kind: ContactKind = ContactKind.FIXED

    def __post_init__(self) -> None:
        try:
            kind = ContactKind(self.kind)
        except ValueError:
            choices = ", ".join(k.value for k in ContactKind)
            raise InvalidStanceError(
                f"Contact.kind must be one of {choices}, got {self.kind!r}"
            ) from None
        for name in ("robot_surface", "env_surface"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise InvalidStanceError(
                    f"Contact.{name} must be a non-empty string, got {getattr(self, name)!r}"
                )
        pose = _pose(self.pose, "Contact.pose")
        if pose is None and kind is not ContactKind.FREE:
            raise InvalidStanceError(f"Contact.pose is required for a {kind.value} contact")
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "pose", pose)

    def with_kind(self, kind: ContactKind | str) -> Contact:
        """The same contact with another kind."""
        return Contact(self.robot_surface, self.env_surface, self.pose, ContactKind(kind))


@dataclass(frozen=True)
class Stance:
    """An immutable set of contacts, at most one per robot surface.

    Args:
        contacts: the contacts, in any iterable.
    """

    contacts: frozenset[Contact] = field(default_factory=frozenset)

    def __init__(self, contacts: Iterable[Contact] = ()) -> None:
        contacts = frozenset(contacts)
        seen: set[str] = set()
        for contact in sorted(contacts, key=lambda c: c.robot_surface):
            if not isinstance(contact, Contact):
                raise InvalidStanceError(f"Stance holds Contact objects, got {contact!r}")
            if contact.robot_surface in seen:
                raise InvalidStanceError(
                    f"Stance has two contacts for robot surface {contact.robot_surface!r}"
                )
            seen.add(contact.robot_surface)
        object.__setattr__(self, "contacts", contacts)

    def __repr__(self) -> str:
        inner = ", ".join(f"{c.robot_surface}@{c.env_surface}" for c in self)
        return f"Stance({inner})"

    def __iter__(self) -> Iterator[Contact]:
        return iter(sorted(self.contacts, key=lambda c: c.robot_surface))

    def __len__(self) -> int:
        return len(self.contacts)

    @property
    def robot_surfaces(self) -> tuple[str, ...]:
        """Names of the robot surfaces in contact, sorted."""
        return tuple(sorted(c.robot_surface for c in self.contacts))

    def contact(self, robot_surface: str) -> Contact:
        """The contact of a robot surface; KeyError when it makes none."""
        for contact in self.contacts:
            if contact.robot_surface == robot_surface:
                return contact
        raise KeyError(robot_surface)

    def added(self, contact: Contact) -> Stance:
        """This stance with one more contact."""
        return Stance(self.contacts | {contact})

    def removed(self, robot_surface: str) -> Stance:
        """This stance without the contact of ``robot_surface``."""
        return Stance(c for c in self.contacts if c.robot_surface != robot_surface)


@dataclass(frozen=True)
class AddContact:
    """Make a contact between two surfaces; ``target`` is an optional desired pose on it."""

    robot_surface: str
    env_surface: str
    target: Pose | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "target", _pose(self.target, "AddContact.target"))


@dataclass(frozen=True)
class RemoveContact:
    """Break the contact of a robot surface."""

    robot_surface: str


Move = AddContact | RemoveContact
