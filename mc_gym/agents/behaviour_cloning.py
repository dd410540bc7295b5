r"""Behaviour cloning: the SB3 policy network trained on demonstrations, as the start
of RL fine-tuning.

With :math:`\pi_\theta` the policy, :math:`m_t` the action mask and :math:`a_t^*` the
demonstrated action of state :math:`s_t`, the loss of a batch is

.. math::

    \mathcal{L} = -\frac{1}{B} \sum_t \log \operatorname{softmax}_{m_t}(z_\theta(s_t))_{a_t^*}
        + \lambda_w \lVert \mu^w_\theta(s_t) - w_t^* \rVert^2
        + \lambda_V (V_\theta(s_t) - G_t)^2

— the masked cross-entropy over the discrete action (MaskablePPO on
``DiscreteContactAction``: moves × the placement grid, :math:`z` the logits), or over
the move scores of ``FlatContactAction`` (PPO, SAC: :math:`z` the mean scores, ``where``
:math:`w` regressed, :math:`\lambda_w = 1`), and the value regressed on the discounted
demonstration return :math:`G_t` (:math:`\lambda_V = 0.5`), so that fine-tuning starts
from a critic that knows the demonstrations.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mc_gym.agents.algorithms import AgentConfig, ModelCard, algorithm_class, check_spaces
from mc_gym.envs.wrappers import DiscreteContactAction, FlatContactAction
from mc_gym.exceptions import AgentError

__all__ = ["Demonstrations", "behaviour_cloning", "check_demonstrations", "demonstrations_from"]


@dataclass(frozen=True)
class Demonstrations:
    """Demonstrated steps as arrays: ``observations`` (dict of (N, …)), ``moves`` (N,),
    ``where`` (N, 3), ``masks`` (N, M) int8 (the task's mask before each action),
    ``returns`` (N,) discounted returns, ``episodes`` (N,) episode index."""

    observations: dict[str, np.ndarray]
    moves: np.ndarray
    where: np.ndarray
    masks: np.ndarray
    returns: np.ndarray
    episodes: np.ndarray

    def __len__(self) -> int:
        return len(self.moves)


def demonstrations_from(dataset: Any, gamma: float = 0.99) -> Demonstrations:
    """The steps of a Minari dataset of :mod:`mc_gym.agents.demonstrations`."""
    parts: dict[str, list] = {"moves": [], "where": [], "masks": [], "returns": [], "episodes": []}
    observations: dict[str, list] = {}
    for index, episode in enumerate(dataset.iterate_episodes()):
        T = len(episode.rewards)
        for key, value in episode.observations.items():
            observations.setdefault(key, []).append(np.asarray(value)[:T])
        parts["moves"].append(np.asarray(episode.actions["move"]).reshape(T))
        parts["where"].append(np.asarray(episode.actions["where"]).reshape(T, 3))
        parts["masks"].append(np.asarray(episode.infos["action_mask"])[:T])
        returns = np.zeros(T)
        total = 0.0
        for t in reversed(range(T)):
            total = float(episode.rewards[t]) + gamma * total
            returns[t] = total
        parts["returns"].append(returns)
        parts["episodes"].append(np.full(T, index))
    if not parts["moves"]:
        raise AgentError("the dataset holds no episode")
    return Demonstrations(
        {k: np.concatenate(v).astype(np.float32) for k, v in observations.items()},
        np.concatenate(parts["moves"]).astype(np.int64),
        np.concatenate(parts["where"]).astype(np.float32),
        np.concatenate(parts["masks"]).astype(np.int8),
        np.concatenate(parts["returns"]).astype(np.float32),
        np.concatenate(parts["episodes"]),
    )


def check_demonstrations(demos: Demonstrations, env: gym.Env) -> None:
    """Refuse demonstrations whose observations or moves differ from the task's (another
    task's, robot's or surface count's)."""
    space = env.unwrapped.observation_space
    for key, box in space.items():  # type: ignore[attr-defined]
        got = demos.observations.get(key)
        if got is None or got.shape[1:] != box.shape:
            shape = None if got is None else got.shape[1:]
            raise AgentError(
                f"the demonstrations' observation {key!r} has shape {shape}, the task's {box.shape}"
            )
    moves = int(env.unwrapped.action_space["move"].n)  # type: ignore[index]
    if demos.masks.shape[1] != moves:
        raise AgentError(f"the demonstrations have {demos.masks.shape[1]} moves, the task {moves}")


def _find(env: gym.Env, kind: type) -> Any:
    while isinstance(env, gym.Wrapper):
        if isinstance(env, kind):
            return env
        env = env.env
    return None


def discrete_labels(
    wrapper: DiscreteContactAction, demos: Demonstrations
) -> tuple[np.ndarray, np.ndarray]:
    """(N,) discrete actions (each add at the grid point nearest its ``where``) and their
    (N, A) masks."""
    adds, G = wrapper.adds, len(wrapper.placements)
    nearest = np.argmin(
        np.linalg.norm(demos.where[:, None, :] - wrapper.placements[None], axis=2), axis=1
    )
    labels = np.where(demos.moves < adds, demos.moves * G + nearest, adds * G + demos.moves - adds)
    masks = np.concatenate(
        [np.repeat(demos.masks[:, :adds], G, axis=1), demos.masks[:, adds:]], axis=1
    )
    return labels.astype(np.int64), masks.astype(bool)


def behaviour_cloning(
    demos: Demonstrations,
    config: AgentConfig,
    output: str | Path,
    epochs: int = 50,
    batch_size: int = 256,
    learning_rate: float = 1e-3,
    seed: int = 0,
    log: Any = None,
) -> tuple[Any, list[dict[str, float]]]:
    """Train a fresh model of ``config`` on ``demos`` and save it (with its card).

    Args:
        demos: the demonstrations.
        config: algorithm, task, wrappers and network (``configs/agents``).
        output: model file (``.zip``; the card ``.json`` beside).
        epochs: passes over the data.
        batch_size: states per gradient step.
        learning_rate: Adam's step.
        seed: seed of the network and the batches.
        log: called with each epoch's figures (``epoch``, ``loss``, ``accuracy``).

    Returns:
        The model and the per-epoch history (``loss``, ``accuracy``: the share of
        states whose masked greedy action is the demonstrated one).
    """
    import torch
    from stable_baselines3.common.utils import set_random_seed

    set_random_seed(seed)
    env = ModelCard.of(config).make_env()
    model = algorithm_class(config.algo)(
        config.policy, env, policy_kwargs=config.policy_kwargs, seed=seed, device="cpu",
        **config.hyperparameters,
    )  # fmt: skip
    check_spaces(model, env, "behaviour cloning")
    check_demonstrations(demos, env)
    policy = model.policy
    discrete = _find(env, DiscreteContactAction)
    flat = _find(env, FlatContactAction)
    if discrete is not None:
        labels, masks = discrete_labels(discrete, demos)
    elif flat is not None:
        labels, masks = demos.moves, demos.masks.astype(bool)
    else:
        raise AgentError("behaviour cloning needs DiscreteContactAction or FlatContactAction")
    moves = flat.moves if flat is not None else 0
    has_values = hasattr(policy, "predict_values")
    optimizer = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    rng = np.random.default_rng(seed)
    history = []
    obs_all = {k: torch.as_tensor(v) for k, v in demos.observations.items()}
    labels_t, masks_t = torch.as_tensor(labels), torch.as_tensor(masks)
    where_t, returns_t = torch.as_tensor(demos.where), torch.as_tensor(demos.returns)
    policy.set_training_mode(True)
    for epoch in range(epochs):
        order = rng.permutation(len(demos))
        total, hits = 0.0, 0
        for start in range(0, len(order), batch_size):
            batch = torch.as_tensor(order[start : start + batch_size])
            obs = {k: v[batch] for k, v in obs_all.items()}
            logits, where = _heads(policy, obs, discrete is not None, moves)
            logits = logits.masked_fill(~masks_t[batch], -1e9)
            loss = torch.nn.functional.cross_entropy(logits, labels_t[batch])
            if where is not None:
                loss = loss + ((where - where_t[batch]) ** 2).sum(dim=1).mean()
            if has_values:
                values = policy.predict_values(obs).flatten()
                loss = loss + 0.5 * ((values - returns_t[batch]) ** 2).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(batch)
            hits += int((logits.argmax(dim=1) == labels_t[batch]).sum())
        row = {"epoch": epoch + 1, "loss": total / len(demos), "accuracy": hits / len(demos)}
        history.append(row)
        if log is not None:
            log(row)
    policy.set_training_mode(False)
    path = Path(output).with_suffix(".zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(str(path))
    ModelCard.of(config, method="bc", steps=len(demos), epochs=epochs, **history[-1]).save(path)
    env.close()
    return model, history


def _heads(policy: Any, obs: dict[str, Any], discrete: bool, moves: int) -> tuple[Any, Any]:
    """(logits over the discrete action or the move scores, ``where`` mean or None)."""
    if discrete:
        distribution = policy.get_distribution(obs)
        return distribution.distribution.logits, None
    if hasattr(policy, "actor"):  # SAC: the deterministic action of the squashed actor
        mean = policy.actor(obs, deterministic=True)
    else:
        mean = policy.get_distribution(obs).distribution.mean
    return mean[:, :moves] * 5.0, mean[:, moves:]
