"""What a name means, from a dictionary: WordNet 3.0's definitions of household nouns.

A home may list things the catalogue has never heard of ("lemonade", "stapler", "kiwi"). The
sentence model alone knows little of them ("the green fruit" is nearer "strawberry" than
"lime"), but a dictionary says what each thing is: "lemon: yellow oval fruit with juicy acidic
flesh", "stapler: a machine that inserts staples into sheets of paper in order to fasten them
together", "iced tea: tea chilled and served with ice". The planner reads a listed name's
definition beside the name itself (``grounding``): for the name's meaning (what it is like and
what it is for) and for the attributes a request may ask by (``attributes.gloss_attributes``).

The shipped file ``wordnet_nouns.tsv.gz`` (beside this module; plain gzip TSV, 2.2 MB) holds,
for every WordNet noun with a sense that is a thing one can hold (an artifact or a food; else
a substance, an object, a plant or a written work), that sense's definition, the first words
of its hypernyms ("a kind of ...") and every hypernym up to the root (``ancestors``: what
``categories`` reads a name's kind from). The most frequent such sense is taken (WordNet orders
senses by frequency): "kiwi" is the fruit, not the bird or the New Zealander. It is built once
from Debian's ``wordnet-base`` (Princeton WordNet 3.0) by

    python -m vilabot_warp.planner.glosses --wordnet /usr/share/wordnet

and needs nothing at run time. WordNet 3.0 Copyright 2006 by Princeton University. All rights
reserved; used under the WordNet 3.0 license (permission to use, copy, modify and distribute,
with this notice; THE DATABASE IS PROVIDED "AS IS", WITHOUT WARRANTIES).
"""

from __future__ import annotations

import argparse
import functools
import gzip
from pathlib import Path

from vilabot_warp.planner.vocabulary import name_words, singular_words

GLOSS_FILE = Path(__file__).with_name("wordnet_nouns.tsv.gz")

#: WordNet lexicographer files of things one can hold, best first: artifact and food; then
#: substance ("lime" is the fruit in a home, not calcium oxide), object, plant (fruit trees),
#: communication (a written work: "comic book").
_FIRST = {"06", "13"}
_SECOND = {"27", "17", "20", "10"}
#: The kind of thing each kept lexicographer file holds.
KINDS = {"06": "artifact", "13": "food", "27": "substance", "17": "object", "20": "plant", "10": "communication"}
#: Hypernym levels kept ("lemonade" -> drink -> food).
_HYPERNYM_LEVELS = 2


def _parse_data(path: Path) -> dict[str, tuple[str, tuple[str, ...], tuple[str, ...], str]]:
    """offset -> (lexicographer file, lemmas, hypernym offsets, definition) of data.noun."""
    synsets = {}
    with open(path, encoding="latin-1") as f:
        for line in f:
            if line.startswith("  "):
                continue  # the licence header
            head, _, gloss = line.partition(" | ")
            fields = head.split()
            offset, lexfile, count = fields[0], fields[1], int(fields[3], 16)
            lemmas = tuple(fields[4 + 2 * i].lower() for i in range(count))
            k = 4 + 2 * count
            num_pointers = int(fields[k])
            pointers = [fields[k + 1 + 4 * i: k + 5 + 4 * i] for i in range(num_pointers)]
            hypernyms = tuple(p[1] for p in pointers if p[0] in ("@", "@i") and p[2] == "n")
            definition = gloss.split('; "')[0].strip().rstrip(";").strip()
            synsets[offset] = (lexfile, lemmas, hypernyms, definition)
    return synsets


def build(wordnet: Path) -> list[tuple[str, str, str, str]]:
    """(lemma, definition, hypernym words, "1" if that is the lemma's most frequent sense else
    "0", its kind: ``KINDS`` of its lexicographer file, every ancestor's first lemma) rows from
    a WordNet 3.0 dict folder."""
    synsets = _parse_data(wordnet / "data.noun")
    rows = []
    with open(wordnet / "index.noun", encoding="latin-1") as f:
        for line in f:
            if line.startswith("  "):
                continue
            fields = line.split()
            lemma, count = fields[0], int(fields[2])
            offsets = fields[-count:]
            chosen = next((o for o in offsets if synsets[o][0] in _FIRST), None) \
                or next((o for o in offsets if synsets[o][0] in _SECOND), None)
            if chosen is None:
                continue
            hypernyms, level = [], [chosen]
            for _ in range(_HYPERNYM_LEVELS):
                level = [h for o in level for h in synsets[o][2][:1]]
                hypernyms += [synsets[h][1][0].replace("_", " ") for h in level]
            rows.append((lemma.replace("_", " "), synsets[chosen][3], ", ".join(hypernyms),
                         "1" if chosen == offsets[0] else "0", KINDS[synsets[chosen][0]],
                         ", ".join(_ancestors(synsets, chosen))))
    return rows


def _ancestors(synsets, offset: str) -> list[str]:
    """Every hypernym of a synset up to the root, nearest first, by its first lemma ("iced
    tea": tea, beverage, food, liquid, ...): what ``categories`` reads a name's kind from."""
    out, level, seen = [], [offset], {offset}
    while level:
        level = [h for o in level for h in synsets[o][2] if h not in seen and not seen.add(h)]
        out += [synsets[h][1][0].replace("_", " ") for h in level]
    return list(dict.fromkeys(out))


@functools.lru_cache(maxsize=1)
def _table() -> dict[str, tuple[str, str, str, bool, str]]:
    """lemma -> (definition, hypernym words, kind, it is the lemma's first sense, ancestor
    words), from the shipped file (once a process)."""
    table = {}
    with gzip.open(GLOSS_FILE, "rt", encoding="utf-8") as f:
        for line in f:
            lemma, definition, hypernyms, first, kind, ancestors = line.rstrip("\n").split("\t")
            table[lemma] = (definition, hypernyms, kind, first == "1", ancestors)
    return table


@functools.lru_cache(maxsize=1)
def _household_table() -> dict[str, tuple[str, str, str, bool, str]]:
    """``_table`` less the senses no home lists a thing by (round 11): a controlled substance
    that is no medicine is a street name ("chalk", "snow", "dot", "trash": amphetamine, cocaine,
    LSD), kept where the lemma's household sense is a substance or an object, which the table
    ranks below artifacts. Such a name is looked up as the dictionary does not know it; a
    controlled medicine (codeine, morphine) keeps its sense."""
    def street_drug(row) -> bool:
        kinds = set(row[4].split(", "))
        return "controlled substance" in kinds and "medicine" not in kinds

    return {lemma: row for lemma, row in _table().items() if not street_drug(row)}


def ancestors(name: str) -> tuple[str, ...]:
    """Every WordNet hypernym of a listed name's sense (``lookup``), nearest first; () when
    the dictionary does not know it."""
    found = lookup(name)
    if found is None:
        return ()
    return tuple(a for a in _table()[found[0]][4].split(", ") if a)


def _singulars(words: str) -> list[str]:
    """``words`` with its last word as it is and in the singular forms English spells plurals
    with ("beans", "boxes", "berries"): the dictionary keeps the singular."""
    head, _, last = words.rpartition(" ")
    forms = [last]
    for suffix, stem in (("ies", "y"), ("es", ""), ("s", "")):
        if last.endswith(suffix) and len(last) > len(suffix) + 2:
            forms.append(last[: -len(suffix)] + stem)
    return [f"{head} {f}".strip() for f in forms]


def lookup(name: str) -> tuple[str, str, str, str] | None:
    """(the words defined, definition, hypernym words, kind: "artifact", "food", ...) of a
    listed name: the whole name
    ("ice cream", "tape measure"), its singular ("muffins" -> muffin), or, for a longer name,
    its last words ("fleece blanket" -> blanket) where their most frequent sense is a thing one
    can hold (not "plush dog" -> the sausage, whose "dog" is first an animal), or where the
    sense kept is a made thing of a kind the planner knows (``_known_kind``): a longer name
    ending in a thing's word names that thing ("hardcover book" -> the bound pages, whose
    "book" is first the written work; "portable radio" -> the receiver, first the medium),
    while a kept food sense is not taken ("hole punch" is no drink), unless the word before it
    says how a food is prepared (``PREPARED``: "salted peanuts"), nor a made thing of no
    known kind ("pizza cutter" is no boat); and a food in a form or portion (``PORTIONS``:
    "pretzel sticks") is that food. None when the dictionary has none of them."""
    table = _household_table()
    whole = name_words(name).lower()
    for words in dict.fromkeys([whole, singular_words(name)] + _singulars(whole) + _compound_spellings(whole)):
        if words in table:
            return (words, *table[words][:3])
    tokens = whole.split()
    if len(tokens) > 1 and PORTIONS & set(_singulars(tokens[-1])):
        # A food in a form or portion ("pretzel sticks", "onion rings", "sugar cubes") is that
        # food: the last word alone is a stick, a ring, a cube of anything.
        for k in range(len(tokens) - 1):
            for words in _singulars(" ".join(tokens[k:-1])):
                if words in table and table[words][2] == "food":
                    return (words, *table[words][:3])
    if len(tokens) > 1 and DOSES & set(_singulars(tokens[-1])):
        # Round 11: a remedy in a form it is taken in ("antacid tablets", "vitamin pills") is
        # that remedy: the last word alone is a slab of stone, a small container.
        for k in range(len(tokens) - 1):
            for words in _singulars(" ".join(tokens[k:-1])):
                if words in table and REMEDIES & set(table[words][4].split(", ")):
                    return (words, *table[words][:3])
    for k in range(1, len(tokens)):
        for words in _singulars(" ".join(tokens[k:])):
            if words in table and (table[words][3] or table[words][2] == "artifact" and _known_kind(words)
                                   or table[words][2] == "food" and (tokens[k - 1] in PREPARED
                                                                     or _food_words(tokens[:k]))):
                return (words, *table[words][:3])
    return None


def _food_words(tokens: list[str]) -> bool:
    """Round 11: the words before a food's word name a food too ("treacle tart", "chilli
    sauce", "cheese scone"): a food made with a food is the last one's food sense, however its
    first sense runs; a made thing's words before it ("hole punch") still leave it none."""
    table = _household_table()
    words = " ".join(tokens)
    return any(w in table and table[w][2] == "food" for w in dict.fromkeys([words, *_singulars(words)]))


def _compound_spellings(whole: str) -> list[str]:
    """The closed and hyphenated spellings of a name of two words (round 9): English writes a
    compound noun open, closed or hyphenated ("fruit cake", "fruitcake"; "flip flops",
    "flip-flop"), and the dictionary keeps one of them; it is looked up before a longer name
    falls back to its last word ("fruit cake" is WordNet's "fruitcake", a rich cake, not the
    "cake" that is first a block of soap or wax). One word the dictionary lacks is not split
    into two ("cornflakes" as "corn flake"): measured on DEV, that lost a nothing-fits refusal
    and gained nothing."""
    from vilabot_warp.planner.vocabulary import singular

    tokens = whole.split()
    if len(tokens) != 2:
        return []
    spellings = [f for sep in ("", "-") for f in _singulars(sep.join(tokens)) + [tokens[0] + sep + singular(tokens[1])]]
    if tokens[0].endswith("s") and len(tokens[0]) > 3:
        # Round 11: a possessive compound loses its apostrophe in a listed name ("shepherds
        # pie", "shepherds_pie" is WordNet's "shepherd's pie"; "carpenters level").
        spellings += _singulars(f"{tokens[0][:-1]}'s {tokens[1]}")
    return list(dict.fromkeys(spellings))


#: Words for the form or portion a food comes in: a longer name ending in one, with a food's
#: word before it, names that food (``lookup``: "pretzel sticks" is a pretzel, not an implement;
#: "onion rings" no gymnastic apparatus; "cheese balls" no game equipment). A name the
#: dictionary knows whole keeps its own sense ("fish sticks", "potato chips", "ice cubes").
PORTIONS = frozenset({"stick", "ring", "ball", "nugget", "bar", "cake", "cube", "slice", "roll", "chip", "drop",
                      "strip", "bite", "flake", "wedge", "piece", "chunk", "square", "finger", "bit", "twist",
                      "patty", "lump", "crisp"})

#: Forms a remedy is taken or put on in, and the kinds of thing a remedy is (``lookup``, round
#: 11: "antacid tablets" is an antacid, an agent, not WordNet's first tablet, a slab of stone).
DOSES = frozenset({"tablet", "pill", "capsule", "lozenge", "drop", "spray", "gel", "ointment", "cream", "syrup"})
REMEDIES = frozenset({"drug", "medicine", "agent", "remedy", "vitamin"})

#: Words for how a food is prepared: a longer name with one before its last word names that
#: word's food sense, whatever its first sense ("salted peanuts": the nut, not the vine; "roasted
#: chestnuts", "dried apricots", "smoked salmon": the food, not the tree or the fish).
PREPARED = frozenset({"salted", "roasted", "toasted", "smoked", "dried", "fried", "pickled", "boiled", "baked",
                      "grilled", "candied", "canned", "tinned", "sweetened", "mashed", "steamed", "stewed",
                      "sliced", "chopped", "frozen", "spiced", "honeyed", "sugared", "buttered"})


def _known_kind(words: str) -> bool:
    """The dictionary places ``words`` (a lemma of the shipped table) in a kind of thing the
    planner knows (``categories.CATEGORY_TAGS``): a last word's made-thing sense that is not
    its first is taken only then ("book", "radio", "light"; not the "wash" that is a paint, the
    "cutter" that is a boat)."""
    from vilabot_warp.planner.categories import CATEGORY_TAGS

    row = _table()[words]
    return any(k in CATEGORY_TAGS for k in (words, *row[4].split(", ")))


def description(name: str) -> str | None:
    """"<name>: <definition>" for the sentence model, or None: what the name is, in words a
    request may use ("iced tea: tea chilled and served with ice")."""
    found = lookup(name)
    if found is None:
        return None
    _, definition, hypernyms, _ = found
    kind = f" (a kind of {hypernyms.split(', ')[0]})" if hypernyms else ""
    return f"{singular_words(name)}: {definition}{kind}"


def made_thing(name: str) -> bool:
    """The dictionary knows ``name`` as an artifact: a made thing, which comes in any colour
    (a dustpan may be red or blue; a lemon is yellow)."""
    found = lookup(name)
    return found is not None and found[3] == "artifact"


def write(rows: list[tuple[str, ...]], out: Path) -> None:
    # mtime 0: the same rows give the same bytes (a rebuild shows no diff).
    with open(out, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as f:
        f.write("".join("\t".join(row) + "\n" for row in rows).encode("utf-8"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="build the shipped WordNet noun definitions")
    parser.add_argument("--wordnet", type=Path, default=Path("/usr/share/wordnet"),
                        help="a WordNet 3.0 dict folder (Debian: apt-get install wordnet-base)")
    parser.add_argument("--out", type=Path, default=GLOSS_FILE)
    args = parser.parse_args(argv)
    rows = build(args.wordnet)
    write(rows, args.out)
    print(f"{len(rows)} nouns -> {args.out} ({args.out.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
