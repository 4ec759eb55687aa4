"""Surface forms: the words a person may use for a catalogue thing, and finding them in a query.

Objects: the catalogue name with spaces ("soda can"), its catalogue synonyms ("soda", "pop"),
and plurals of both. Receptacles: the catalogue name with spaces plus any aliases the caller
adds (the offline planner learns them from its examples). Matching is longest-first over word
n-grams, so "wine glass" beats "glass" and "coffee table" beats "table".
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

MAX_NGRAM = 4
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")


def words(text: str) -> list[str]:
    """Lower-case word tokens ("I'm" stays one token)."""
    return _WORD.findall(text.lower().replace("\u2019", "'"))


def plural(phrase: str) -> str:
    """English plural of the last word ("soda can" -> "soda cans", "knife" -> "knives")."""
    head, _, last = phrase.rpartition(" ")
    if last.endswith(("s", "x", "ch", "sh")):
        last = last + "es"
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        last = last[:-1] + "ies"
    elif last.endswith("fe"):
        last = last[:-2] + "ves"
    elif last.endswith("f"):
        last = last[:-1] + "ves"
    else:
        last = last + "s"
    return f"{head} {last}".strip()


def object_surfaces() -> dict[tuple[str, ...], str]:
    """Word tuple -> object name. Priority: names, then synonyms, then plurals (so "glasses" is
    the spectacles, not two of the cup's synonym "glass")."""
    table: dict[tuple[str, ...], str] = {}
    names = [(o.name, o.name.replace("_", " ")) for o in OBJECTS]
    synonyms = [(o.name, s.replace("_", " ")) for o in OBJECTS for s in o.synonyms]
    for name, phrase in names + synonyms:
        table.setdefault(tuple(phrase.split()), name)
    for name, phrase in names + synonyms:
        table.setdefault(tuple(plural(phrase).split()), name)
    return table


def receptacle_surfaces(aliases: dict[str, str] | None = None) -> dict[tuple[str, ...], str]:
    """Word tuple -> receptacle name: catalogue names, their plurals, then ``aliases``
    (phrase -> name)."""
    table: dict[tuple[str, ...], str] = {}
    for r in RECEPTACLES:
        phrase = r.name.replace("_", " ")
        table.setdefault(tuple(phrase.split()), r.name)
        table.setdefault(tuple(plural(phrase).split()), r.name)
    for phrase, name in sorted((aliases or {}).items()):
        table.setdefault(tuple(words(phrase)), name)
    return table


@dataclass(frozen=True)
class Mention:
    """A span of query words ``[start, end)`` that names catalogue thing ``name``."""

    start: int
    end: int
    name: str
    kind: str  # "object" or "receptacle"


def find_mentions(tokens: list[str], objects: dict, receptacles: dict) -> list[Mention]:
    """Non-overlapping mentions, longest first, left to right."""
    out: list[Mention] = []
    taken = [False] * len(tokens)
    for n in range(min(MAX_NGRAM, len(tokens)), 0, -1):
        for i in range(len(tokens) - n + 1):
            if any(taken[i:i + n]):
                continue
            key = tuple(tokens[i:i + n])
            # An object name wins over a receptacle alias of the same words.
            if key in objects:
                out.append(Mention(i, i + n, objects[key], "object"))
            elif key in receptacles:
                out.append(Mention(i, i + n, receptacles[key], "receptacle"))
            else:
                continue
            taken[i:i + n] = [True] * n
    return sorted(out, key=lambda m: m.start)
