"""Planning (§3): moves and transitions, IK-and-statics, guide path, stance search.

The stance data model lives in :mod:`mc_gym.stance` and is re-exported here.
"""

from mc_gym.planning.guide_path import GuidePathConfig, GuidePathError, plan_guide_path
from mc_gym.planning.ik_statics import solve_ik_statics
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.plan import Plan
from mc_gym.planning.stance_search import SearchError, StanceSearch, goal_distance
from mc_gym.planning.statics_result import StaticsResult
from mc_gym.planning.transition import Transition, apply_move, moves
from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact, Stance

__all__ = [
    "AddContact",
    "Contact",
    "ContactKind",
    "GuidePathConfig",
    "GuidePathError",
    "IKStaticsConfig",
    "Move",
    "Plan",
    "RemoveContact",
    "SearchError",
    "Stance",
    "StanceSearch",
    "StaticsResult",
    "Transition",
    "apply_move",
    "goal_distance",
    "moves",
    "plan_guide_path",
    "solve_ik_statics",
]
