"""The ``vilabot`` command. Each concept folder registers its own subcommands.

A module in ``COMMAND_MODULES`` defines ``register(subparsers)``, which adds its subcommands,
each with ``set_defaults(func=callable(args) -> int | None)``. Bad input raises
``vilabot_warp.errors.UserError``: one line on stderr and exit status 2, no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys

from vilabot_warp.errors import UserError

COMMAND_MODULES = (
    "vilabot_warp.scene.cli",
    "vilabot_warp.scene.authoring_cli",
    "vilabot_warp.sensors.cli",
    "vilabot_warp.planner.cli",
    "vilabot_warp.eval.cli",
    "vilabot_warp.demo",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vilabot",
        description="ViLaBot on Warp: home scenes, ray-cast sensors, skills, planner, evaluation.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    # Taichi asks a server for its latest version at start unless told not to; nothing phones home.
    os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        status = args.func(args)
    except UserError as error:
        print(f"vilabot {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vilabot: interrupted", file=sys.stderr)
        return 130
    return int(status or 0)


if __name__ == "__main__":
    sys.exit(main())
