"""Agents on the contact tasks: demonstrations from the stance search, behaviour
cloning, RL training and evaluation (the ``agents/`` scripts and ``mc-gym`` call these)."""
