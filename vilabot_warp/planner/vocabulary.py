"""A home's vocabulary: the object names O and receptacle names R, whatever the home calls them.

A name may be snake_case ("candy_bar") or free text ("Coffee Mug", "TV cabinet"), singular or
plural. ``canonical_name`` gives the one spelling plans use (lower-case snake_case of the name as
listed: "Coffee Mug" -> "coffee_mug", "apples" stays "apples"), and ``name_words`` the words a
request uses for it ("coffee mug"). ``singular`` undoes an English plural, so "apples" and
"apple" are matched as one word. ``home_vocabulary`` checks a whole home: a name with no letter
or digit, or an empty list, is a ``UserError`` (one line).
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

from vilabot_warp.errors import UserError

_NON_WORD = re.compile(r"[^a-z0-9]+")
#: Words whose final "s" is no plural (glasses are one thing, and so is a bus).
_NOT_PLURAL = {"glasses", "scissors", "pants", "trousers", "jeans", "shorts", "tongs", "pliers",
               "headphones", "earphones", "binoculars", "goggles", "tweezers", "clothes", "news",
               "chips", "crisps", "keys", "sweets", "pills", "tissues", "series", "species", "lens",
               "bus", "gas", "glass", "grass", "class", "dress", "mattress", "canvas", "atlas", "iris",
               "cactus", "citrus", "asparagus", "hummus", "couscous", "octopus", "walrus", "virus",
               "bonus", "campus", "chassis", "lotus", "focus", "crackers", "cards", "notes", "beans"}


def canonical_name(text: str) -> str:
    """Lower-case snake_case of ``text`` (accents dropped); "" when it has no letter or digit."""
    ascii_text = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode("ascii")
    return _NON_WORD.sub("_", ascii_text.lower()).strip("_")


def singular(word: str) -> str:
    """The singular of one English word ("knives" -> "knife", "boxes" -> "box", "glasses" stays)."""
    if len(word) <= 3 or word in _NOT_PLURAL or not word.endswith("s") or word.endswith(("ss", "us", "is")):
        return word
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith("ves") and word not in ("gloves", "sleeves", "olives", "valves", "curves", "stoves"):
        stem = word[:-3]
        return stem + ("fe" if stem.endswith(("kni", "wi", "li")) else "f")
    if word.endswith(("ches", "shes", "xes", "zes", "sses", "oes")):
        return word[:-2]
    return word[:-1]


def name_words(name: str) -> str:
    """The words of a (canonical or free-text) name: "candy_bar" -> "candy bar"."""
    return canonical_name(name).replace("_", " ")


def singular_words(name: str) -> str:
    """``name_words`` with the last word made singular ("paper_clips" -> "paper clip")."""
    head, _, last = name_words(name).rpartition(" ")
    return f"{head} {singular(last)}".strip()


@dataclass(frozen=True)
class HomeVocabulary:
    """The canonical names of one home: ``objects`` O and ``receptacles`` R, each once, in the
    order given."""

    objects: tuple[str, ...]
    receptacles: tuple[str, ...]


def canonical_names(names, what: str) -> tuple[str, ...]:
    """Canonical names of ``names`` (duplicates dropped); ``UserError`` for a name that is only
    punctuation or space."""
    out: list[str] = []
    for raw in names:
        name = canonical_name(raw)
        if not name:
            raise UserError(f"{what} name {str(raw)!r} has no letter or digit: name each thing in words "
                            "(snake_case or free text)")
        if name not in out:
            out.append(name)
    return tuple(out)


def home_vocabulary(objects, receptacles) -> HomeVocabulary:
    """The checked, canonical vocabulary of a home; an empty object list is a ``UserError``."""
    objs = canonical_names(objects, "object")
    if not objs:
        raise UserError("the home lists no objects: give at least one object name")
    return HomeVocabulary(objs, canonical_names(receptacles, "receptacle"))
