"""rsl_rl's ``VecEnv`` over contact tasks: flat actions, TensorDict observations.

Environments are stepped in this process, one after the other; a finished episode is
reset inside :meth:`RslRlVecEnv.step` (rsl_rl expects the next episode's first
observation there), and ``extras["time_outs"]`` flags the truncated ones. rsl_rl's
Gaussian actions are unbounded: they are clipped to the ``Box(-1, 1)`` of
:class:`~mc_gym.envs.wrappers.FlatContactAction`, as SB3 does.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.wrappers import FlattenObservation
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from mc_gym.envs.wrappers.flat_contact_action import FlatContactAction
from mc_gym.exceptions import TaskConfigError

__all__ = ["RslRlVecEnv"]


class RslRlVecEnv(VecEnv):
    """``num_envs`` copies of a task for rsl_rl's runners.

    Args:
        task: a registered task id (``mc_gym/Walk-v0``, ...).
        num_envs: number of environments.
        seed: seed of the first environment (the others take the next ones).
        device: torch device of the tensors.
        kwargs: passed to ``gymnasium.make`` (``low_level``, scenario parameters, ...).

    The observation groups are ``policy`` and ``critic``, both the flattened observation.
    """

    def __init__(
        self,
        task: str,
        num_envs: int = 1,
        seed: int = 0,
        device: str = "cpu",
        **kwargs: Any,
    ) -> None:
        if num_envs < 1:
            raise TaskConfigError(f"num_envs must be positive, got {num_envs}")
        self.envs = [
            FlattenObservation(FlatContactAction(gym.make(task, **kwargs))) for _ in range(num_envs)
        ]
        self.num_envs, self.device, self.cfg = num_envs, device, {"task": task, **kwargs}
        self.num_actions = int(self.envs[0].action_space.shape[0])  # type: ignore[index]
        spec = self.envs[0].spec
        limit = spec.max_episode_steps if spec is not None else None
        self.max_episode_length = int(limit) if limit else 1_000_000
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=device)
        self._observations = np.stack(
            [env.reset(seed=seed + i)[0] for i, env in enumerate(self.envs)]
        )

    def _group(self, observations: np.ndarray) -> TensorDict:
        tensor = torch.as_tensor(observations, dtype=torch.float32, device=self.device)
        return TensorDict(
            {"policy": tensor, "critic": tensor.clone()},
            batch_size=[self.num_envs],
            device=self.device,
        )

    def get_observations(self) -> TensorDict:
        """The current observations."""
        return self._group(self._observations)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Step every environment; reset those whose episode ended."""
        clipped = actions.detach().cpu().numpy().astype(np.float32).clip(-1.0, 1.0)
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        time_outs = np.zeros(self.num_envs, dtype=bool)
        successes = []
        for i, env in enumerate(self.envs):
            observation, reward, terminated, truncated, info = env.step(clipped[i])
            rewards[i] = reward
            dones[i] = terminated or truncated
            time_outs[i] = truncated and not terminated
            if dones[i]:
                successes.append(float(info["is_success"]))
                observation, _ = env.reset()
            self._observations[i] = observation
        self.episode_length_buf += 1
        self.episode_length_buf[torch.as_tensor(dones, device=self.device)] = 0
        extras: dict[str, Any] = {
            "time_outs": torch.as_tensor(time_outs, device=self.device),
            "log": {"/success_rate": float(np.mean(successes))} if successes else {},
        }
        return (
            self.get_observations(),
            torch.as_tensor(rewards, device=self.device),
            torch.as_tensor(dones, dtype=torch.long, device=self.device),
            extras,
        )

    def close(self) -> None:
        """Close every environment."""
        for env in self.envs:
            env.close()
