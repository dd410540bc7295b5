"""The benchmark suite's entry point loads: `make bench` runs it, CI does not."""

from __future__ import annotations

import importlib


def test_every_benchmark_module_imports() -> None:
    """``python -m benchmarks`` imports every benchmark module before it runs one; a
    name removed from the package (``mc_gym.demo.DEMO_REACH``, once) fails here, not
    after an hour of benchmarks."""
    main = importlib.import_module("benchmarks.__main__")
    assert callable(main.main)
