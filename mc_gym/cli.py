"""The ``mc-gym`` command line."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    from mc_gym.demo import run_contact_demo

    summary = run_contact_demo(args.out)
    print(
        f"static-equilibrium polygon: {summary['static_equilibrium_vertices']} vertices, "
        f"{summary['static_equilibrium_area']:.4f} m² (feet only {summary['feet_only_area']:.4f} m²)"
    )
    print(f"multi-contact wrench cone at the COM: {summary['cwc_facets']} facets")
    print(f"ZMP support area of the whole stance: {summary['whole_stance_zmp_area']}")
    print(f"wrote {summary['figure']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mc-gym``."""
    parser = argparse.ArgumentParser(
        prog="mc-gym", description="Humanoid multi-contact planning and learning."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="run the main job on the default scenario")
    demo.add_argument("--out", default="out", help="folder for the artefacts (default: out)")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mc-gym`` console script."""
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
