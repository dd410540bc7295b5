"""mc_gym: Gymnasium tasks for humanoid multi-contact planning with learned contact selection.

Layers, from the bottom: :mod:`mc_gym.contact` (contact physics, chapter §2), then
robots and scenes, planning, controllers, the MuJoCo simulation and the Gymnasium
tasks in :mod:`mc_gym.envs`.
"""

from mc_gym import envs  # noqa: F401  (registers the tasks)

__version__ = "0.1.0"

__all__ = ["__version__"]
