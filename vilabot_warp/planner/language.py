"""Is a request something the planners can read at all: not empty, and in English.

The planners understand English only (the sentence model, the lexicon and the examples are
English), so a request in another language is refused saying so, not mistaken for an empty
request or for chat. Two tests, both cheap and without a model:

- script: letters that are not Latin (Chinese, Cyrillic, Arabic, ...) make up most of the text;
- function words: the request uses the little words of Spanish, French, German, Italian,
  Portuguese or Dutch ("por favor", "bitte", "une", "quiero") and more of them than English
  ones. A foreign word for a thing inside an English request ("bring me the croissant") does not
  trip it: its English function words outnumber the foreign ones.
"""

from __future__ import annotations

import re
import unicodedata

from vilabot_warp.planner.plan import PlanRefusal

_TOKEN = re.compile(r"[^\W\d_]+(?:'[^\W\d_]+)?", re.UNICODE)
_ENGLISH = frozenset(str.split(
    "the a an my me i you your it its to of and or please can could would will should bring get fetch give "
    "hand pass put move take carry place set find grab want need like have has am is are was be do does "
    "something anything some any this that these those on in into onto from off for with at here there "
    "now over up down what where how why who i'm i'd it's don't can't thanks thank hey hi feel feeling so "
    "very too just let us our we they them he she his her him one"))
#: Little words of other languages written in Latin letters, none of them an English word too.
_FOREIGN = frozenset(str.split(
    # Spanish
    "el los las una unos unas por favor tráeme traeme dame quiero necesito algo para que del mi "
    "puedes podrías hay con estoy tengo hambre sed frío frio dulce beber comer sobre encima mesa "
    "lleva pon ponlo llévalo trae muy también tambien"
    # German
    " der das den dem ein eine einen einem bitte mir ich möchte moechte brauche etwas und ist auf zum "
    "zur mit kannst bringe bringst hole gib mich habe durst kalt süßes suesses tisch legen leg "
    "stell auch sehr nicht"
    # French
    " le les une des moi je veux s'il plaît plait apporte apportez donne donnez j'ai faim soif quelque "
    "chose sur avec est suis mets aussi très tres"
    # Italian, Portuguese, Dutch
    " il lo gli per portami voglio qualcosa sono ho fame sete tavolo metti anche "
    "os uma traga quero preciso alguma coisa estou mesa também "
    "het een breng mij alsjeblieft alstublieft ik wil iets heb honger dorst tafel ook"))


def _latin_share(text: str) -> float:
    letters = [c for c in text if c.isalpha()]
    if not letters:
        return 1.0
    return sum("LATIN" in unicodedata.name(c, "") for c in letters) / len(letters)


def not_english(query: str) -> bool:
    """True when ``query`` is plainly written in a language other than English."""
    if _latin_share(query) < 0.5:
        return True
    tokens = [t.lower().replace("\u2019", "'") for t in _TOKEN.findall(query)]
    english = sum(t in _ENGLISH for t in tokens)
    foreign = sum(t in _FOREIGN and t not in _ENGLISH for t in tokens)
    return foreign >= 2 and foreign > english or (foreign >= 1 and english == 0 and len(tokens) >= 2)


def check_request(query: str) -> None:
    """``PlanRefusal`` for a request no planner can read: empty, or not in English."""
    if not query or not query.strip() or not any(c.isalnum() for c in query):
        raise PlanRefusal("empty", "the request is empty: say what to bring or where to put it")
    if not_english(query):
        raise PlanRefusal("not_english", f"{query.strip()!r} is not in English: only English requests "
                          "are understood (say it in English, e.g. 'Bring me an apple')")
