"""Gymnasium tasks whose action is the next contact (registered on ``import mc_gym``).

A new scenario's task is one file in :mod:`mc_gym.envs.tasks` and one line here.
"""

from typing import TYPE_CHECKING, Any

from gymnasium.envs.registration import register, registry

__all__ = ["TASK_IDS", "ContactEnvConfig", "RewardWeights"]

if TYPE_CHECKING:
    from mc_gym.envs.contact_env_config import ContactEnvConfig, RewardWeights

_TASKS = "mc_gym.envs.tasks"

register("mc_gym/Walk-v0", f"{_TASKS}.walk:WalkEnv", max_episode_steps=60)
register("mc_gym/Stairs-v0", f"{_TASKS}.stairs:StairsEnv", max_episode_steps=60)
register(
    "mc_gym/SteppingStones-v0", f"{_TASKS}.stepping_stones:SteppingStonesEnv", max_episode_steps=80
)
register("mc_gym/TiltedSpiral-v0", f"{_TASKS}.tilted_spiral:TiltedSpiralEnv", max_episode_steps=80)
register("mc_gym/Ladder-v0", f"{_TASKS}.ladder:LadderEnv", max_episode_steps=120)
register("mc_gym/WallStandup-v0", f"{_TASKS}.wall_standup:WallStandupEnv", max_episode_steps=40)
register("mc_gym/Crawl-v0", f"{_TASKS}.crawl:CrawlEnv", max_episode_steps=100)
register("mc_gym/CarIngress-v0", f"{_TASKS}.car_ingress:CarIngressEnv", max_episode_steps=60)
register("mc_gym/CargoBay-v0", f"{_TASKS}.cargo_bay:CargoBayEnv", max_episode_steps=100)

# Every registered task, in registration order.
TASK_IDS = tuple(env_id for env_id in registry if env_id.startswith("mc_gym/"))


def __getattr__(name: str) -> Any:
    """The configs on first use: registering the tasks imports no solver."""
    if name in ("ContactEnvConfig", "RewardWeights"):
        from mc_gym.envs import contact_env_config

        return getattr(contact_env_config, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
