"""Planning (§3): moves and transitions, IK-and-statics, guide path, stance search.

The stance data model lives in :mod:`mc_gym.stance` and is re-exported here.
"""

from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact, Stance

__all__ = ["AddContact", "Contact", "ContactKind", "Move", "RemoveContact", "Stance"]
