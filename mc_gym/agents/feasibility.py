r"""The feasibility model: the chance that an IK-and-statics transition succeeds.

A small network :math:`p_\phi(s, m, w)` over the task's flattened observation
:math:`s` of a search node (standardised), the move index :math:`m` (one-hot) and its
``where`` :math:`w`, trained with the binary cross-entropy on the attempts the stance
search recorded beside the demonstrations (:func:`~mc_gym.agents.demonstrations.load_attempts`:
every :func:`~mc_gym.planning.apply_move` call, solved or not). Seeds, not attempts, are
split between training and evaluation, so the figures are those of unseen scenes.

The model file ``<name>.pt`` holds the weights and the standardisation; its card
``<name>.json`` the task, the robot, the sizes and the held-out figures.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mc_gym.exceptions import AgentError

__all__ = ["FeasibilityModel", "classification_metrics", "roc_auc", "train_feasibility"]


def roc_auc(labels: np.ndarray, scores: np.ndarray) -> float:
    """Area under the ROC curve: the chance that a random success scores above a random
    failure (Mann–Whitney U over the ranks, ties counted half)."""
    labels = np.asarray(labels, bool)
    positives, negatives = int(labels.sum()), int((~labels).sum())
    if positives == 0 or negatives == 0:
        raise AgentError("the ROC AUC needs both successes and failures")
    order = np.argsort(scores, kind="stable")
    ranks = np.empty(len(scores))
    sorted_scores = np.asarray(scores)[order]
    # average ranks of ties
    start = 0
    for end in range(1, len(sorted_scores) + 1):
        if end == len(sorted_scores) or sorted_scores[end] != sorted_scores[start]:
            ranks[order[start:end]] = (start + end + 1) / 2.0
            start = end
    u = ranks[labels].sum() - positives * (positives + 1) / 2.0
    return float(u / (positives * negatives))


def classification_metrics(
    labels: np.ndarray, probabilities: np.ndarray, threshold: float = 0.5
) -> dict[str, Any]:
    """ROC AUC (None when every label is the same: it is undefined), and precision,
    recall and accuracy of "succeeds" at ``threshold``, with the base rate."""
    labels = np.asarray(labels, bool)
    predicted = np.asarray(probabilities) >= threshold
    true_positive = int((predicted & labels).sum())
    both = 0 < labels.sum() < len(labels)
    return {
        "roc_auc": roc_auc(labels, probabilities) if both else None,
        "precision": true_positive / max(int(predicted.sum()), 1),
        "recall": true_positive / max(int(labels.sum()), 1),
        "accuracy": float((predicted == labels).mean()),
        "success_rate": float(labels.mean()),
        "examples": len(labels),
    }


def _network(inputs: int, hidden: Sequence[int]) -> Any:
    import torch

    layers: list[Any] = []
    width = inputs
    for size in hidden:
        layers += [torch.nn.Linear(width, size), torch.nn.ReLU()]
        width = size
    layers.append(torch.nn.Linear(width, 1))
    return torch.nn.Sequential(*layers)


@dataclass
class FeasibilityModel:
    """:math:`p_\\phi(s, m, w)`, the predicted success of a move at a node.

    Attributes:
        task: the task id the attempts came from.
        robot: the robot's name.
        moves: M, the size of the task's move table.
        mean, std: standardisation of the flattened observation.
        hidden: the hidden layers' widths.
        network: the torch module (logit out).
        metrics: held-out figures (:func:`classification_metrics`) and the seeds.
    """

    task: str
    robot: str
    moves: int
    mean: np.ndarray
    std: np.ndarray
    hidden: tuple[int, ...]
    network: Any
    metrics: dict[str, Any]

    def features(self, observations: np.ndarray, moves: np.ndarray, where: np.ndarray) -> Any:
        """The network's input (N, D + M + 3) as a float32 tensor."""
        import torch

        observations = np.atleast_2d(np.asarray(observations, np.float32))
        if observations.shape[1] != len(self.mean):
            raise AgentError(
                f"the feasibility model of {self.task} reads {len(self.mean)} observation "
                f"floats, got {observations.shape[1]}"
            )
        one_hot = np.eye(self.moves, dtype=np.float32)[np.asarray(moves, np.int64)]
        x = np.hstack([(observations - self.mean) / self.std, one_hot, np.asarray(where)])
        return torch.as_tensor(x.astype(np.float32))

    def predict(self, observations: np.ndarray, moves: np.ndarray, where: np.ndarray) -> np.ndarray:
        """(N,) success probabilities of moves ``moves`` with ``where`` (N, 3) at nodes
        seen as ``observations`` (N, D; one row is repeated)."""
        import torch

        moves = np.atleast_1d(moves)
        observations = np.atleast_2d(observations)
        if len(observations) == 1 and len(moves) > 1:
            observations = np.repeat(observations, len(moves), axis=0)
        with torch.no_grad():
            logits = self.network(self.features(observations, moves, np.atleast_2d(where)))
        return torch.sigmoid(logits[:, 0]).numpy().astype(float)

    def save(self, path: str | Path) -> Path:
        """``path`` (.pt: weights, standardisation) and its card (.json)."""
        import torch

        path = Path(path).with_suffix(".pt")
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save(
            {"state": self.network.state_dict(), "mean": self.mean, "std": self.std}, str(path)
        )
        card = {
            "kind": "feasibility",
            "task": self.task,
            "robot": self.robot,
            "moves": int(self.moves),
            "observation_size": len(self.mean),
            "hidden": list(self.hidden),
            "metrics": self.metrics,
        }
        path.with_suffix(".json").write_text(json.dumps(card, indent=1))
        return path

    @classmethod
    def load(cls, path: str | Path, task: str | None = None) -> FeasibilityModel:
        """A model file written by :meth:`save`.

        Raises:
            AgentError: no card, not a feasibility model, or one of another task.
        """
        import torch

        path = Path(path).with_suffix(".pt")
        try:
            card = json.loads(path.with_suffix(".json").read_text())
            payload = torch.load(str(path), weights_only=False)
        except (OSError, ValueError) as error:
            raise AgentError(f"{path}: not a feasibility model of mc_gym ({error})") from None
        if card.get("kind") != "feasibility":
            raise AgentError(f"{path}: its card is not a feasibility model's")
        if task is not None and card["task"] != task:
            raise AgentError(f"{path}: a feasibility model of {card['task']}, not of {task}")
        hidden = tuple(card["hidden"])
        network = _network(card["observation_size"] + card["moves"] + 3, hidden)
        network.load_state_dict(payload["state"])
        network.eval()
        return cls(
            card["task"],
            card["robot"],
            card["moves"],
            np.asarray(payload["mean"], np.float32),
            np.asarray(payload["std"], np.float32),
            hidden,
            network,
            card["metrics"],
        )


def train_feasibility(
    attempts: dict[str, np.ndarray],
    task: str,
    robot: str,
    moves: int,
    heldout_seeds: Sequence[int],
    hidden: Sequence[int] = (128, 128),
    epochs: int = 40,
    seed: int = 0,
) -> FeasibilityModel:
    """Fit the model on the attempts of every seed but ``heldout_seeds``, and measure it
    on those (``metrics``).

    Args:
        attempts: :func:`~mc_gym.agents.demonstrations.load_attempts`'s arrays.
        task: the task id.
        robot: the robot's name.
        moves: M, the task's move-table size.
        heldout_seeds: scene seeds kept out of training, evaluated on.
        hidden: hidden widths.
        epochs: passes over the training attempts (Adam, batches of 256).
        seed: torch's seed.
    """
    import torch

    heldout = np.isin(attempts["seeds"], list(heldout_seeds))
    train = ~heldout
    if not train.any() or not heldout.any():
        raise AgentError("the held-out seeds must leave attempts on both sides")
    observations = attempts["observations"].astype(np.float32)
    mean = observations[train].mean(axis=0)
    std = observations[train].std(axis=0) + 1e-6
    # Batches of 256 small rows: more intra-op threads only add their overhead (and
    # spin against other processes on a shared machine).
    torch.set_num_threads(1)
    torch.manual_seed(seed)
    network = _network(observations.shape[1] + moves + 3, hidden)
    model = FeasibilityModel(task, robot, moves, mean, std, tuple(hidden), network, {})
    x = model.features(observations[train], attempts["moves"][train], attempts["where"][train])
    y = torch.as_tensor(attempts["success"][train].astype(np.float32))
    optimiser = torch.optim.Adam(network.parameters(), lr=1e-3, weight_decay=1e-5)
    loss_of = torch.nn.BCEWithLogitsLoss()
    generator = torch.Generator().manual_seed(seed)
    network.train()
    for _ in range(epochs):
        for batch in torch.randperm(len(y), generator=generator).split(256):
            optimiser.zero_grad()
            loss = loss_of(network(x[batch])[:, 0], y[batch])
            loss.backward()
            optimiser.step()
    network.eval()
    probabilities = model.predict(
        observations[heldout], attempts["moves"][heldout], attempts["where"][heldout]
    )
    model.metrics = {
        **classification_metrics(attempts["success"][heldout], probabilities),
        "train_seeds": sorted({int(s) for s in attempts["seeds"][train]}),
        "heldout_seeds": sorted({int(s) for s in attempts["seeds"][heldout]}),
    }
    return model
