"""The learning algorithms, their hyperparameters in the RL Zoo's YAML format, and the
models they write.

``configs/agents/<algo>.yml`` holds one entry per task id, with the RL Zoo's keys
(``env_wrapper``, ``env_kwargs``, ``n_envs``, ``n_timesteps``, ``policy``,
``policy_kwargs``) and the algorithm's own keywords; ``python -m rl_zoo3.train`` reads
the same files (PPO, SAC). Beside each model file ``<name>.zip`` a ``<name>.json`` says
which algorithm, task and action wrapper made it, so that evaluation needs no flags.
"""

from __future__ import annotations

import importlib
import inspect
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from mc_gym.agents.demonstrations import make_task
from mc_gym.config_files import config_dir
from mc_gym.exceptions import AgentError

__all__ = [
    "ALGORITHMS",
    "CONFIG_DIR",
    "AgentConfig",
    "ModelCard",
    "load_agent_config",
    "load_model",
    "wrap",
]

CONFIG_DIR = config_dir("agents")

# name -> (module, class)
ALGORITHMS = {
    "ppo": ("stable_baselines3", "PPO"),
    "sac": ("stable_baselines3", "SAC"),
    "maskable_ppo": ("sb3_contrib", "MaskablePPO"),
}
_ZOO_KEYS = {"env_wrapper", "env_kwargs", "n_envs", "n_timesteps", "policy", "policy_kwargs"}


def algorithm_class(algo: str) -> Any:
    """The SB3 class of an algorithm name (``ppo``, ``sac``, ``maskable_ppo``)."""
    if algo not in ALGORITHMS:
        raise AgentError(f"unknown algorithm {algo!r}; the algorithms are {', '.join(ALGORITHMS)}")
    module, name = ALGORITHMS[algo]
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class AgentConfig:
    """One task's entry of ``configs/agents/<algo>.yml``.

    Attributes:
        algo: algorithm name.
        task: task id.
        env_wrapper: action wrappers, ``[(dotted class path, keywords), ...]``.
        env_kwargs: keywords of ``gymnasium.make``.
        n_envs: environments in the vector env.
        n_timesteps: training length [decisions].
        policy: SB3 policy name.
        policy_kwargs: the policy's keywords.
        hyperparameters: the algorithm's other keywords.
    """

    algo: str
    task: str
    env_wrapper: list[tuple[str, dict[str, Any]]]
    env_kwargs: dict[str, Any]
    n_envs: int = 1
    n_timesteps: int = 100_000
    policy: str = "MultiInputPolicy"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparameters: dict[str, Any] = field(default_factory=dict)


def _wrappers(value: Any, where: str) -> list[tuple[str, dict[str, Any]]]:
    items = value if isinstance(value, list) else [value]
    wrappers: list[tuple[str, dict[str, Any]]] = []
    for item in items:
        if isinstance(item, str):
            wrappers.append((item, {}))
        elif isinstance(item, dict) and len(item) == 1:
            ((name, kwargs),) = item.items()
            wrappers.append((name, dict(kwargs or {})))
        else:
            raise AgentError(f"{where}: env_wrapper entries are names or {{name: kwargs}}")
    return wrappers


def _policy_kwargs(value: Any, where: str) -> dict[str, Any]:
    """The zoo writes policy_kwargs as a Python expression (``"dict(net_arch=[64])"``)."""
    if isinstance(value, dict):
        return value
    if isinstance(value, str):
        import torch

        names = {"dict": dict, "nn": torch.nn, "th": torch}
        result = eval(value, {"__builtins__": {}}, names)  # the zoo's own convention
        if isinstance(result, dict):
            return result
    raise AgentError(f"{where}: policy_kwargs must be a dict, got {value!r}")


def load_agent_config(algo: str, task: str, path: str | Path | None = None) -> AgentConfig:
    """A task's hyperparameters from ``configs/agents/<algo>.yml`` (or ``path``).

    Raises:
        AgentError: an unknown algorithm or task, or a key the algorithm does not take.
    """
    cls = algorithm_class(algo)
    file = Path(path) if path is not None else CONFIG_DIR / f"{algo}.yml"
    try:
        entries = yaml.safe_load(file.read_text()) or {}
    except OSError as error:
        raise AgentError(f"{file}: cannot read the agent config ({error})") from None
    if task not in entries:
        raise AgentError(f"{file}: no entry for task {task!r}; it has {', '.join(entries)}")
    entry = dict(entries[task])
    where = f"{file} [{task}]"
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "policy"}
    unknown = sorted(set(entry) - _ZOO_KEYS - accepted)
    if unknown:
        raise AgentError(f"{where}: unknown keys {unknown} for {cls.__name__}")
    return AgentConfig(
        algo,
        task,
        _wrappers(entry.pop("env_wrapper", []), where),
        dict(entry.pop("env_kwargs", {}) or {}),
        int(entry.pop("n_envs", 1)),
        int(float(entry.pop("n_timesteps", 100_000))),
        str(entry.pop("policy", "MultiInputPolicy")),
        _policy_kwargs(entry.pop("policy_kwargs", {}), where),
        entry,
    )


def wrap(env: gym.Env, wrappers: list[tuple[str, dict[str, Any]]]) -> gym.Env:
    """``env`` inside the named wrappers, first innermost."""
    for name, kwargs in wrappers:
        module, _, attribute = name.rpartition(".")
        env = getattr(importlib.import_module(module), attribute)(env, **kwargs)
    return env


@dataclass(frozen=True)
class ModelCard:
    """What made a model file: the algorithm, the task and its wrappers, the settings."""

    algo: str
    task: str
    env_wrapper: list[tuple[str, dict[str, Any]]]
    env_kwargs: dict[str, Any]
    notes: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, config: AgentConfig, **notes: Any) -> ModelCard:
        return cls(config.algo, config.task, config.env_wrapper, config.env_kwargs, notes)

    def make_env(self, **env_kwargs: Any) -> gym.Env:
        """The task the model acts in (``env_kwargs`` over the card's)."""
        return wrap(make_task(self.task, **{**self.env_kwargs, **env_kwargs}), self.env_wrapper)

    def save(self, model_path: str | Path) -> Path:
        path = Path(model_path).with_suffix(".json")
        payload = {
            "algo": self.algo,
            "task": self.task,
            "env_wrapper": [[n, k] for n, k in self.env_wrapper],
            "env_kwargs": self.env_kwargs,
            "notes": self.notes,
        }
        path.write_text(json.dumps(payload, indent=1))
        return path

    @classmethod
    def load(cls, model_path: str | Path) -> ModelCard:
        """The card beside a model file, else its run's ``card.json`` (a checkpoint's)."""
        path = Path(model_path).with_suffix(".json")
        if not path.exists():
            for folder in Path(model_path).parents[:2]:
                if (folder / "card.json").exists():
                    path = folder / "card.json"
                    break
        try:
            payload = json.loads(path.read_text())
            return cls(
                payload["algo"],
                payload["task"],
                [(n, dict(k)) for n, k in payload["env_wrapper"]],
                dict(payload["env_kwargs"]),
                dict(payload.get("notes", {})),
            )
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise AgentError(f"{path}: not a model card of mc_gym ({error})") from None


def load_model(model_path: str | Path, task: str | None = None) -> tuple[Any, ModelCard]:
    """A model file written by ``mc-gym train`` or behaviour cloning, with its card (an
    rsl_rl checkpoint comes as its :class:`~mc_gym.agents.rsl_rl_training.RslRlActor`).

    Raises:
        AgentError: no card beside the file, or a model of another task (``task``),
            or spaces that differ from the task's.
    """
    card = ModelCard.load(model_path)
    if task is not None and task != card.task:
        raise AgentError(f"{model_path}: a model of {card.task}, not of {task}")
    if card.algo == "rsl_rl_ppo":
        from mc_gym.agents.rsl_rl_training import RslRlActor

        return RslRlActor(model_path, card), card
    env = card.make_env()
    model = algorithm_class(card.algo).load(str(Path(model_path).with_suffix(".zip")), device="cpu")
    check_spaces(model, env, str(model_path))
    env.close()
    return model, card


def check_spaces(model: Any, env: Any, what: str) -> None:
    """Refuse a model whose observation or action space differs from the task's."""
    for name in ("observation_space", "action_space"):
        mine, theirs = getattr(model, name), getattr(env, name)
        if mine != theirs:
            raise AgentError(f"{what}: its {name} {mine} differs from the task's {theirs}")
