"""The ``vilabot`` command. Each concept folder registers its own subcommands.

A module in ``COMMAND_MODULES`` defines ``register(subparsers)``, which adds its subcommands,
each with ``set_defaults(func=callable(args) -> int | None)``. Bad input raises
``vilabot_warp.errors.UserError``: one line on stderr and exit status 2, no traceback.

``COMMANDS`` says which module registers which command, so that ``vilabot render ...`` imports
only the render module (some modules import torch at the top, two seconds on a small CPU); a
command missing from it still works, by registering every module.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys

from vilabot_warp.errors import UserError
from vilabot_warp.runtime import configure_process

COMMAND_MODULES = (
    "vilabot_warp.scene.authoring_cli",  # scenes build|samples|show|info (alias: scene)
    "vilabot_warp.perception.render_cli",  # render (the sensors' command, with --seg pred)
    "vilabot_warp.planner.cli",
    "vilabot_warp.eval.cli",
    "vilabot_warp.eval.perception_cli",
    "vilabot_warp.demo",
)

#: command (and alias) -> the module that registers it; tests/test_cli_contract.py keeps it true.
COMMANDS = {
    "scenes": "vilabot_warp.scene.authoring_cli",
    "scene": "vilabot_warp.scene.authoring_cli",
    "render": "vilabot_warp.perception.render_cli",
    "plan": "vilabot_warp.planner.cli",
    "plan-eval": "vilabot_warp.planner.cli",
    "skill-eval": "vilabot_warp.eval.cli",
    "eval": "vilabot_warp.eval.cli",
    "perception": "vilabot_warp.eval.perception_cli",
    "demo": "vilabot_warp.demo",
}

DESCRIPTION = """\
ViLaBot on Warp: USD homes, ray-cast sensors, skills, planner, evaluation.

The main job (`vilabot demo`) loads a home, draws it from above, ray-casts the robot's head
camera, plans requests, and lets the robot find the person with the classical FindPer skill."""


class CommandParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, like every other bad input.

    argparse prints a usage block and exits; this raises ``UsageError`` instead, which the
    entry point prints as ``<prog>: error: <what>; see <prog> --help`` with exit status 2 (and
    ``main(argv)`` called in-process returns 2 rather than raising SystemExit). Subparsers
    inherit the class.
    """

    def error(self, message):
        raise UsageError(f"{self.prog}: error: {message}; see `{self.prog} --help`")


class UsageError(UserError):
    """A command line argparse could not parse; its message is the whole line to print."""


def run_script(prog: str, build_parser, check_args, run, argv=None) -> int:
    """The entry point of a stand-alone script (``train/*.py``): parse, check, run; exit status.

    Bad input is one line on stderr and status 2, as for ``vilabot``; Ctrl-C is status 130.
    ``run(args)`` returns the status (None counts as 0).
    """
    from vilabot_warp.runtime import configure_process

    argv = sys.argv[1:] if argv is None else list(argv)
    configure_process(verbose="--verbose" in argv)
    try:
        args = build_parser().parse_args(argv)
        check_args(args)
        return run(args) or 0
    except UsageError as error:
        print(error, file=sys.stderr)
        return 2
    except UserError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def build_parser(modules: tuple[str, ...] = COMMAND_MODULES) -> argparse.ArgumentParser:
    parser = CommandParser(prog="vilabot", description=DESCRIPTION,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--verbose", action="store_true",
                        help="also show the libraries' banners, warnings and start-up messages")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in modules:
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name).register(subparsers)
    _add_verbose_everywhere(subparsers)
    return parser


def _add_verbose_everywhere(subparsers) -> None:
    """``--verbose`` after the command too (``vilabot render ... --verbose``), at every level."""
    for sub in set(subparsers.choices.values()):  # an alias maps to the same parser
        sub.add_argument("--verbose", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
        for action in sub._actions:
            if isinstance(action, argparse._SubParsersAction):
                _add_verbose_everywhere(action)


def _modules_for(argv: list[str]) -> tuple[str, ...]:
    """Only the module of the command named in ``argv``; all of them for ``vilabot [--help]``.

    UsageError for a word that names no command, without importing any command module.
    """
    words = [a for a in argv if not a.startswith("-")]
    if not words:
        return COMMAND_MODULES
    if words[0] not in COMMANDS:
        names = ", ".join(sorted(COMMANDS))
        raise UsageError(f"vilabot: error: argument COMMAND: invalid choice: {words[0]!r} (choose from {names}); "
                         "see `vilabot --help`")
    return (COMMANDS[words[0]],)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    # Before anything heavy is imported: offline, and quiet unless --verbose.
    configure_process(verbose="--verbose" in argv)
    try:
        status = _run(argv)
        sys.stdout.flush()  # here, so that a closed pipe is caught below and not at exit
        return status
    except KeyboardInterrupt:
        print("vilabot: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`vilabot scenes info X | head -2`): stop quietly, as Unix tools do.
        # Python would still try to flush stdout at exit and complain, so point it at /dev/null.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, what a shell reports for a tool killed by the closed pipe


def _run(argv: list[str]) -> int:
    try:
        parser = build_parser(_modules_for(argv))
        args = parser.parse_args(argv)
    except UsageError as error:
        print(error, file=sys.stderr)
        return 2
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as error:
        print(f"vilabot {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
