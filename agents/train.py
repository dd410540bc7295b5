"""Train an agent on a contact task (the same as ``mc-gym train``).

    python agents/train.py --algo ppo --task mc_gym/Stairs-v0 --init models/Stairs-v0-bc.zip

Hyperparameters: ``configs/agents/<algo>.yml`` (the RL Zoo's format).
"""

import sys

from mc_gym.cli import main

if __name__ == "__main__":
    sys.exit(main(["train", *sys.argv[1:]]))
