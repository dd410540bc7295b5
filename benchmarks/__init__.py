"""Speed benchmarks of mc_gym, each figure a ratio against a peer run in the same process."""
