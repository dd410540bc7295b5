"""The contact tasks, one file per scenario (a config dataclass and a thin env class)."""
