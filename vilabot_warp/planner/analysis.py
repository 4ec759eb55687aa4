"""What the lexicon finds in one request, before any embedding: the words, the clauses, which
mentions are goals, contexts, places, sources or times, and the request's own object phrase.

An object after "this"/"these"/"that" is what the person is holding ("to open this soda"), and
so is one inside a purpose after an indefinite head ("something to cut the bread", "anything
for my soup"): the thing asked for is what serves the purpose, not what the purpose mentions. A
receptacle after "from"/"off"/"out of" is where the object is, not where it goes; a receptacle
word governed by a time preposition ("before bed", "until bed time") names a time, and one
inside such a purpose ("something to wipe the table") is what the purpose acts on: neither is
where the object goes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from vilabot_warp.planner.lexicon import Mention, find_mentions, words

_DEMONSTRATIVES = {"this", "these", "that", "those"}
#: A clause opening with these asks a question ("what's the weather like", "is it going to
#: rain"); polite requests open with can/could/would/will and stay requests.
_QUESTION_OPENERS = {"what", "what's", "whats", "who", "who's", "whom", "whose", "when", "where", "where's",
                     "why", "how", "how's", "which", "is", "are", "was", "were", "do", "does", "did", "am"}
_SOURCE_WORDS = {"from", "off", "out"}
#: A receptacle word governed by these ("before bed", "until bed time") names a time, not a place.
_TIME_WORDS = {"before", "after", "until", "till", "during"}
_TIME_NOUNS = {"time", "times"}
_PLACE_WORDS = ("onto", "on", "into", "in", "to", "at", "inside", "beside", "near")
#: Words that ask for an action on an object (the skills' verbs and their everyday forms) or say
#: a want: a query with none of them, naming no object or receptacle, must fit a need wording.
_REQUEST_WORDS = {"bring", "get", "fetch", "give", "hand", "pass", "put", "move", "take", "carry", "place",
                  "set", "leave", "grab", "find", "deliver", "drop", "stick", "transfer", "relocate", "pick",
                  "need", "want", "like", "use"}
_STOP_PHRASE = {"please", "for", "and", "thanks", "thank", "so", "if", "when", "now", "then", "because"}
_DETERMINERS = {"the", "a", "an", "my", "our", "your", "his", "her", "their", "that", "this", "top", "of"}
OBJECT_SLOT = "thing"
RECEPTACLE_SLOT = "place"
#: Heads that stand for a thing not named ("something to ...", "anything for ...").
_INDEFINITE = {"something", "anything", "somethin", "thing", "stuff", "tool"}
#: Words that end a purpose ("something to eat and then put it ...").
_PURPOSE_END = {"and", "then", "or", "but"}
#: Words that open a purpose after such a head.
_PURPOSE_WORDS = {"to", "for", "with", "so"}
#: Words that end an object phrase ("the red mug on the shelf" -> "red mug").
_PHRASE_END = _STOP_PHRASE | set(_PLACE_WORDS) | _SOURCE_WORDS | {"that", "which", "who", "from", "with",
                                                                  "it", "one", "here", "there", "over", "me"}
_ASK_VERBS = {"bring", "get", "fetch", "give", "hand", "pass", "grab", "find", "want", "need", "like", "have",
              "deliver", "take", "carry", "move", "put", "place", "leave", "set"}
_OBJECTS_OF_VERB = {"me", "us", "him", "her", "them", "you", "over", "up", "down", "some", "any"}


@dataclass(frozen=True)
class QueryAnalysis:
    """What the lexicon finds in one query (no embedding yet).

    Attributes:
        tokens: lower-case words.
        clause_of: clause index of each token (clauses end at , . ; ! ?).
        goals: object mentions that may be the goal; contexts: "this <object>" mentions.
        places: receptacle mentions that are not a source; sources: "from/off the <receptacle>".
        delexicalised: the query with goal -> "thing" and receptacles -> "place".
        times: receptacle words that name a time ("before bed"): neither target nor source, and
            left as they are in ``delexicalised``.
        acted_on: receptacle words inside a purpose after an indefinite head ("something to
            wipe the table"): what the purpose acts on, neither target nor source, left as they
            are in ``delexicalised``.
        object_phrase: the words the request asks for ("bring me the red fruit" -> "red fruit"),
            None when it asks for "something" or names nothing after its verb.
    """

    tokens: tuple[str, ...]
    clause_of: tuple[int, ...]
    goals: tuple[Mention, ...]
    contexts: tuple[Mention, ...]
    places: tuple[Mention, ...]
    sources: tuple[Mention, ...]
    delexicalised: tuple[str, ...]
    times: tuple[Mention, ...] = ()
    object_phrase: str | None = None
    acted_on: tuple[Mention, ...] = ()

    def window(self, mention: Mention, before: int = 5, after: int = 3) -> str:
        """The delexicalised words around ``mention`` within its clause."""
        clause = self.clause_of[mention.start]
        lo = max(0, mention.start - before)
        hi = min(len(self.tokens), mention.end + after)
        picked = [self.delexicalised[i] for i in range(lo, hi)
                  if self.clause_of[i] == clause and self.delexicalised[i]]
        return " ".join(picked)

    def clauses(self) -> list[str]:
        out: dict[int, list[str]] = {}
        for word, clause in zip(self.delexicalised, self.clause_of):
            if word:
                out.setdefault(clause, []).append(word)
        return [" ".join(ws) for ws in out.values()]

    def is_question(self) -> bool:
        """Every clause asks a question (no clause requests anything)."""
        firsts: dict[int, str] = {}
        for word, clause in zip(self.tokens, self.clause_of):
            firsts.setdefault(clause, word)
        return bool(firsts) and all(w in _QUESTION_OPENERS for w in firsts.values())

    @property
    def purpose(self) -> bool:
        """The request asks for a thing by what it is for: some word lies in a purpose after
        an indefinite head ("something to punch holes in this paper")."""
        return any(_position_in_purpose(self.tokens, self.clause_of, i) for i in range(len(self.tokens)))

    @property
    def text(self) -> str:
        return " ".join(w for w in self.delexicalised if w)



def asked_for(a: QueryAnalysis, m: Mention) -> bool:
    """Round 9: ``m`` (an object mention) is what the request asks for: an asking verb
    (``_ASK_VERBS``) comes at most four words before it in its clause with no "to" between,
    and no "of" follows it. Otherwise the thing is named for another reason, in plain English:
    as a measure or container of what is wanted ("I'd like a cup of tea": tea, not the cup),
    as what another verb acts on ("I'm going to bake some bread", "I want to read a book"),
    as a modifier of another noun ("jot down a phone number"), or as the subject of the state
    the person is in ("My glasses are all smudged": a thing to clean them with)."""
    t, c = a.tokens, a.clause_of
    if m.end < len(t) and c[m.end] == c[m.start] and t[m.end] == "of":
        return False
    for i in range(m.start - 1, max(-1, m.start - 5), -1):
        if c[i] != c[m.start] or t[i] == "to":
            return False
        if t[i] in _ASK_VERBS:
            return True
    return False


def as_context(a: QueryAnalysis, m: Mention) -> QueryAnalysis:
    """``a`` with the goal mention ``m`` taken as a context: no goal, its words left as they
    are in ``delexicalised`` (round 9, ``offline``: a named thing the home lacks that is not
    asked for, ``asked_for``, leaves the request an implicit one)."""
    from dataclasses import replace

    delex = list(a.delexicalised)
    delex[m.start:m.end] = a.tokens[m.start:m.end]
    return replace(a, goals=tuple(g for g in a.goals if g != m), contexts=a.contexts + (m,), delexicalised=tuple(delex))


def analyse(query: str, object_table: dict, receptacle_table: dict) -> QueryAnalysis:
    tokens, clause_of = [], []
    for c, clause in enumerate(re.split(r"[,.;!?]+", query)):
        ws = words(clause)
        tokens += ws
        clause_of += [c] * len(ws)
    mentions = [m for m in find_mentions(tokens, object_table, receptacle_table)
                if not _attribute_word(tokens, clause_of, m)]
    goals, contexts, places, sources, times, acted_on = [], [], [], [], [], []
    for m in mentions:
        before = tokens[max(0, m.start - 3):m.start]
        if m.kind == "object":
            held = before and before[-1] in _DEMONSTRATIVES
            (contexts if held or _in_a_purpose(tokens, clause_of, m) else goals).append(m)
        elif _names_a_time(tokens, clause_of, m):
            times.append(m)
        elif _in_a_purpose(tokens, clause_of, m):
            acted_on.append(m)
        else:
            (sources if _SOURCE_WORDS & set(before[-2:]) else places).append(m)
    delex = list(tokens)
    for m in mentions:
        if m in contexts or m in times or m in acted_on:
            continue
        delex[m.start] = OBJECT_SLOT if m.kind == "object" else RECEPTACLE_SLOT
        for i in range(m.start + 1, m.end):
            delex[i] = ""
    return QueryAnalysis(tuple(tokens), tuple(clause_of), tuple(goals), tuple(contexts), tuple(places),
                         tuple(sources), tuple(delex), tuple(times), _object_phrase(tokens, clause_of),
                         tuple(acted_on))


def _attribute_word(tokens, clause_of, m: Mention) -> bool:
    """``m`` is one attribute word that is also an object's name, used as an attribute: after
    an indefinite head of its clause ("something orange", "anything nice and orange") or before
    "one" ("the orange one"). "Orange" is a fruit and a colour; after "something" it says what
    the thing is like, as "something yellow" does, and names no fruit."""
    from vilabot_warp.planner.attributes import FAMILY

    if m.end - m.start != 1 or tokens[m.start] not in FAMILY:
        return False
    before = range(max(0, m.start - 3), m.start)
    after_head = any(tokens[j] in _INDEFINITE and clause_of[j] == clause_of[m.start] for j in before)
    before_one = m.end < len(tokens) and tokens[m.end] in ("one", "ones")
    return after_head or before_one


def _in_a_purpose(tokens, clause_of, m: Mention) -> bool:
    """``m`` lies in a purpose after an indefinite head of its clause ("something to cut the
    bread", "anything for my soup"): what the purpose mentions, not what serves it. The purpose
    ends at a coordinating word ("something to eat and put it on the desk")."""
    return _position_in_purpose(tokens, clause_of, m.start)


def _position_in_purpose(tokens, clause_of, start: int) -> bool:
    """The word at ``start`` lies in a purpose after an indefinite head (``_in_a_purpose``)."""
    head = None
    for i in range(start - 1, -1, -1):
        if clause_of[i] != clause_of[start] or (head is None and tokens[i] in _PURPOSE_END):
            break
        if tokens[i] in _INDEFINITE:
            head = i
    if head is None:
        return False
    return bool(_PURPOSE_WORDS & set(tokens[head + 1:start])) or _relative_purpose(tokens, head) < start


#: A subject and a modal after an indefinite head open a relative clause that says what the thing
#: is for ("something I can light the candles with", "anything we could cut it with").
_RELATIVE_SUBJECTS = {"i", "we", "you"}
_MODALS = {"can", "could", "might", "may", "will", "would"}


def _relative_purpose(tokens, head: int) -> int:
    """The index of the verb of a relative clause that says a purpose right after the
    indefinite head at ``head`` ("something I can light the candles with": "light"), or
    len(tokens) when there is none. "Something I can use to ..." says it after "to"."""
    if head + 3 < len(tokens) and tokens[head + 1] in _RELATIVE_SUBJECTS and tokens[head + 2] in _MODALS:
        if tokens[head + 3] == "use" and head + 4 < len(tokens) and tokens[head + 4] == "to":
            return len(tokens)
        return head + 3
    return len(tokens)


def purpose_objects(tokens, clause_of) -> set[str]:
    """The words (as written and singular) of what a purpose acts on: the object of its verb
    ("something I can use to open this tin of beans": tin, of, beans, bean), up to a preposition
    other than "of" ("to hear the news on the radio": the news, not the radio, which serves it),
    without the verb itself ("to punch holes": punch is what it does)."""
    from vilabot_warp.planner.vocabulary import singular

    out: set[str] = set()
    started = False
    for i in range(1, len(tokens)):
        inside = _position_in_purpose(tokens, clause_of, i)
        if not inside:
            started = False
            continue
        if not started:
            started = True
            if tokens[i - 1] in ("to", "so") or tokens[i - 1] in _MODALS:
                continue  # the purpose's verb ("to open", "I can light")
        if tokens[i] in _PURPOSE_PREPOSITIONS:
            break
        out |= {tokens[i], singular(tokens[i])}
    return out - _DETERMINERS - _STOP_PHRASE - {"it", "them", "up", "out", "down", "of"}


#: Prepositions that end the object of a purpose's verb.
_PURPOSE_PREPOSITIONS = {"on", "in", "at", "with", "from", "into", "onto", "for", "to", "by", "off", "under",
                         "over", "near", "around", "through", "across", "before", "after", "while"}


def _object_phrase(tokens: list[str], clause_of: list[int]) -> str | None:
    """The words after the first asking verb, its "me" and determiners, up to a preposition or
    the clause's end ("could you grab me the red mug on the shelf" -> "red mug")."""
    for v, tok in enumerate(tokens):
        if tok not in _ASK_VERBS:
            continue
        i = v + 1
        while i < len(tokens) and clause_of[i] == clause_of[v] and (tokens[i] in _OBJECTS_OF_VERB
                                                                     or tokens[i] in _DETERMINERS):
            i += 1
        phrase = []
        while i < len(tokens) and clause_of[i] == clause_of[v] and tokens[i] not in _PHRASE_END and len(phrase) < 4:
            phrase.append(tokens[i])
            i += 1
        if phrase and phrase[0] not in _INDEFINITE and phrase[0] not in _ASK_VERBS and phrase[0] != "to":
            return " ".join(phrase)
        return None
    return None


def _names_a_time(tokens: list[str], clause_of: list[int], m: Mention) -> bool:
    """A receptacle word used for a time of day, not a place: governed by a time preposition
    ("before bed", "after the bath"... "until bed") or heading a time noun ("bed time"). Such a
    word is never a placement target; a query that wants something put on the bed says so with
    a place preposition ("put it on the bed")."""
    i = m.start - 1
    while i >= 0 and clause_of[i] == clause_of[m.start] and tokens[i] in _DETERMINERS:
        i -= 1
    governed = i >= 0 and clause_of[i] == clause_of[m.start] and tokens[i] in _TIME_WORDS
    heads_time = m.end < len(tokens) and clause_of[m.end] == clause_of[m.start] and tokens[m.end] in _TIME_NOUNS
    return governed or heads_time



def _target_phrase(tokens: list[str], clause_of: list[int] | None = None) -> str | None:
    """The words after the last placement preposition and a determiner ("... on the settee
    please" -> "settee"); None when there is none ("bring it to me"). With ``clause_of``, one
    inside a purpose ("something to light the way to the garden") is what the purpose is about,
    not where the object goes, and is passed over."""
    for i in range(len(tokens) - 2, -1, -1):
        if clause_of is not None and _position_in_purpose(tokens, clause_of, i):
            continue
        if tokens[i] in _PLACE_WORDS and tokens[i + 1] in _DETERMINERS:
            phrase = []
            for tok in tokens[i + 2:]:
                if tok in _STOP_PHRASE:
                    break
                if phrase or tok not in _DETERMINERS:
                    phrase.append(tok)
            if phrase:
                return " ".join(phrase[:3])
    return None

