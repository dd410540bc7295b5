"""The stance data model: contacts, stances, moves."""

from __future__ import annotations

import pytest

from mc_gym.exceptions import InvalidStanceError
from mc_gym.stance import AddContact, Contact, ContactKind, RemoveContact, Stance


def test_contact_kinds_accept_plain_strings() -> None:
    """A kind given as a string becomes the enum; free contacts need no pose."""
    assert Contact("left_foot", "floor", (0, 0, 0), "zero_force").kind is ContactKind.ZERO_FORCE
    assert Contact("left_foot", "floor", None, "free").pose is None


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"robot_surface": "left_foot", "env_surface": "floor", "pose": None},
            "Contact.pose is required for a fixed contact",
        ),
        (
            {"robot_surface": "left_foot", "env_surface": "floor", "pose": (0, 1)},
            "Contact.pose must be three finite numbers (x, y, yaw), got (0, 1)",
        ),
        (
            {"robot_surface": "", "env_surface": "floor", "pose": (0, 0, 0)},
            "Contact.robot_surface must be a non-empty string, got ''",
        ),
        (
            {"robot_surface": "a", "env_surface": "b", "pose": (0, 0, 0), "kind": "stuck"},
            "Contact.kind must be one of fixed, zero_force, free, got 'stuck'",
        ),
    ],
)
def test_bad_contacts(kwargs: dict, message: str) -> None:
    """Malformed contacts raise InvalidStanceError naming the field."""
    with pytest.raises(InvalidStanceError) as error:
        Contact(**kwargs)
    assert str(error.value) == message


def test_stance_is_an_immutable_set_with_one_contact_per_surface() -> None:
    """Order does not matter; a surface cannot make two contacts; add/remove give new stances."""
    left = Contact("left_foot", "floor", (0, 0.1, 0))
    right = Contact("right_foot", "floor", (0, -0.1, 0))
    stance = Stance([left, right])
    assert stance == Stance([right, left])
    assert hash(stance) == hash(Stance([right, left]))
    assert stance.robot_surfaces == ("left_foot", "right_foot")
    assert stance.removed("left_foot") == Stance([right])
    assert stance.removed("left_foot").added(left) == stance
    with pytest.raises(InvalidStanceError, match="two contacts for robot surface 'left_foot'"):
        Stance([left, Contact("left_foot", "step", (0, 0, 0))])


def test_moves_validate_their_target() -> None:
    """AddContact's optional target is a pose; RemoveContact names a surface."""
    assert AddContact("left_hand", "rail", [0.1, 0.0, 0.0]).target == (0.1, 0.0, 0.0)
    assert RemoveContact("left_hand").robot_surface == "left_hand"
    with pytest.raises(InvalidStanceError, match=r"^AddContact.target must be three finite"):
        AddContact("left_hand", "rail", (0.0, float("nan"), 0.0))
