"""``mc_gym/Crawl-v0``: the ``crawl`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["CrawlConfig", "CrawlEnv"]


@dataclass(frozen=True)
class CrawlConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Crawl-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "crawl"


class CrawlEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/Crawl-v0",
        summary="Crawl on knees and forearms (or hands) under a low table.",
        start="is on all fours (knees and forearms) before the table.",
        end="both knees are on the floor, the COM within 0.3 m of the point past the table.",
        parameters="``clearance`` [m] ((0.55, 0.65)); ``length`` [m] (1.2); ``posture`` (``all_fours``).",
        scene="crawl",
    )

    config_class = CrawlConfig
