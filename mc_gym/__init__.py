"""mc_gym."""
