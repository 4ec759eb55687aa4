"""Checks of the paths a command is given, made before any work so a bad one costs nothing.

Each raises ``UserError`` (one line, exit status 2) and creates nothing: a command that fails
here leaves no file or folder behind. The rule, as for ``cp`` or ``tar``: an output *file*'s
folder must already exist; an output *folder* is made with its parents (``mkdir -p``) when the
command writes.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from vilabot_warp.errors import UserError


def cache_dir() -> Path:
    """Where built things are kept between runs (homes, and their BVHs under ``bvh/``):
    ``$VILABOT_CACHE``, else ``$XDG_CACHE_HOME/vilabot_warp/homes`` (``~/.cache/...``). Read at
    each call, so a test or a user can point it elsewhere at any time."""
    default = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vilabot_warp" / "homes"
    return Path(os.environ.get("VILABOT_CACHE", default))


def package_source_hash(package) -> str:
    """sha256 (hex) of a package's Python source files, their paths within it and their bytes:
    what a cache of things built by that code is keyed by."""
    h = hashlib.sha256()
    root = Path(package.__file__).parent
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


#: What ``scene.usd_loader`` opens (kept here so that checking a name does not import pxr).
USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")


def check_usd_file(path: str | Path, option: str = "SCENE") -> Path:
    """``path`` as a Path, if it is an existing file with a USD suffix (its content is the loader's)."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{option} {path}: no such file")
    if path.is_dir():
        raise UserError(f"{option} {path} is a folder, not a USD file")
    if path.suffix.lower() not in USD_SUFFIXES:
        raise UserError(f"{option} {path} is not a USD file (expected one of {', '.join(USD_SUFFIXES)})")
    return path


def check_output_file(path: str | Path, option: str = "--out", suffixes: tuple[str, ...] = ()) -> Path:
    """``path`` as a Path, if a file can be written there (with one of ``suffixes``, when given)."""
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise UserError(f"{option} {path}: name a {' or '.join(suffixes)} file")
    if path.is_dir():
        raise UserError(f"{option} {path} is a folder; name a file in it")
    folder = path.parent
    if not folder.exists():
        raise UserError(f"{option} {path}: folder {folder} does not exist")
    if not folder.is_dir():
        raise UserError(f"{option} {path}: {folder} is a file, not a folder")
    _probe(folder, option, path)
    return path


def check_output_dir(path: str | Path, option: str = "--out") -> Path:
    """``path`` as a Path, if it is a folder, or one can be made there, that files can be written in."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {path} exists and is not a folder")
    existing = path
    while not existing.exists():  # the nearest ancestor that exists (a file, if a part is one)
        existing = existing.parent
    if not existing.is_dir():
        raise UserError(f"{option} {path}: cannot make a folder inside {existing}, which is a file")
    _probe(existing, option, path)
    return path


def _probe(folder: Path, option: str, path: Path) -> None:
    # Try it: permission bits say nothing for root, or on a read-only mount or /proc.
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise UserError(f"{option} {path}: cannot write in {folder} ({error.strerror or error})") from None
