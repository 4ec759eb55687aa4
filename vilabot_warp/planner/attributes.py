"""Attributes a request may ask for ("something yellow", "something salty", "the cold one").

A request for a thing by what it is like is a task however little its words resemble the
examples, it is no request for an unknown named thing, and its answer is a thing *having* the
attribute ("something cold" is a cold drink, not the blanket that the need "I'm cold" calls
for): what the catalogue knows of its things (usual colours, taste and temperature tags) counts
beside the needs (``offline.OfflineConfig.known_attribute_weight``).

Whether a name the catalogue does not know has a colour or a taste is left to how it is like
catalogue things (its anchors). Reading it off the sentence model directly was measured and
dropped: on the DEV vocabulary's colours and traits and the catalogue's usual colours (homes of
one thing with the value and five without), the best direct reading (the name's cosine to the
colour word less its mean cosine to every colour; for tastes and temperatures, the cosine of
"<value> <name>" to "<name>") picks the right thing 38% of the time, and added to the planner's
scores it lowered the DEV figures at every weight tried (0.1 to 20).

The families are plain English word lists, general knowledge, not taken from any request.
"""

from __future__ import annotations

COLOURS = ("red", "orange", "yellow", "green", "blue", "purple", "pink", "brown", "black", "white",
           "grey", "gray", "silver", "gold")
TASTES = ("sweet", "sour", "salty", "bitter", "spicy", "savoury", "savory")
TEMPERATURES = ("hot", "cold", "warm", "chilled", "iced", "frozen")
#: family of each attribute word
FAMILY: dict[str, str] = {**{c: "colour" for c in COLOURS}, **{t: "taste" for t in TASTES},
                          **{t: "temperature" for t in TEMPERATURES}}


def asked_attributes(tokens) -> tuple[str, ...]:
    """The attribute words of a request, in order, each once."""
    return tuple(dict.fromkeys(t for t in tokens if t in FAMILY))


def names_attribute(name: str, asked: tuple[str, ...], gloss: str = "", gloss_weight: float = 0.0) -> float:
    """+1 when a listed name's own words give an asked attribute ("black umbrella" for "black"),
    -1 when they give only another value of its family ("black umbrella" for "yellow"), else 0;
    a name whose words say nothing of it is read the same way from its dictionary ``gloss``
    ("lemon: yellow oval fruit with juicy acidic flesh"), counting ``gloss_weight``."""
    from vilabot_warp.planner.vocabulary import name_words

    own = [w for w in (_NAME_WORDS.get(w, w) for w in name_words(name).lower().split()) if w in FAMILY]
    weight = 1.0
    if not any(FAMILY[w] == FAMILY[v] for w in own for v in asked) and gloss and gloss_weight:
        own, weight = gloss_attributes(gloss), gloss_weight
    if not own or not asked:
        return 0.0
    total = 0.0
    for value in asked:
        same = [_canonical(w) for w in own if FAMILY[w] == FAMILY[value]]
        total += 1.0 if _canonical(value) in same else (-1.0 if same else 0.0)
    return weight * total / len(asked)


#: Words of a definition that state an attribute ("salted cracker", "frozen dessert",
#: "sugar-glazed candy", "juicy acidic flesh"): plain English, not taken from any request.
_GLOSS_WORDS = {"salted": "salty", "salt": "salty", "sugar": "sweet", "sugary": "sweet", "sweetened": "sweet",
                "honey": "sweet", "candy": "sweet", "acid": "sour", "acidic": "sour", "tart": "sour",
                "ice": "cold", "chilled": "cold", "frozen": "cold", "iced": "cold", "refrigerated": "cold",
                "heated": "hot", "warmth": "warm", "steaming": "hot", "pepper": "spicy", "peppery": "spicy",
                # Preserved in vinegar or brine (pickles, sauerkraut, olives): sour or salty.
                "vinegar": "sour", "brine": "salty", "pungent": "spicy"}


#: Words of a name that state an attribute without being one ("salted peanuts" are salty,
#: "sweetened cereal" sweet, "pickled onions" sour): how the thing was prepared. Plain
#: English; not the nouns of ``_GLOSS_WORDS`` ("salt shaker", "sugar bowl" hold the taste, and
#: are made things with none).
_NAME_WORDS = {"salted": "salty", "sweetened": "sweet", "sugared": "sweet", "candied": "sweet", "honeyed": "sweet",
               "sugary": "sweet", "pickled": "sour", "refrigerated": "cold", "heated": "hot", "spiced": "spicy",
               "peppered": "spicy"}


def gloss_attributes(gloss: str) -> list[str]:
    """The attribute words a dictionary definition states, as ``FAMILY`` words (hyphenated
    colours count: "dark-blue berries" are blue)."""
    import re

    out = []
    # Round 9: not the kind's own modifier in "(a kind of cold cereal)": it says how the kind
    # is served or made ("cold cereal" is eaten cold, and no frozen thing), and the kind's
    # attributes are read from what the kind is (``categories.CATEGORY_TAGS``).
    definition = re.sub(r" \(a kind of [^()]*\)$", "", gloss.lower().partition(":")[2])
    for word in re.findall(r"[a-z]+", definition):
        word = _GLOSS_WORDS.get(word, word)
        if word in FAMILY:
            out.append(word)
    return out


def ingredient_colour(name: str, asked: tuple[str, ...]) -> float:
    """+1 / -1 / 0 as ``names_attribute`` for the asked colours, from the food a longer name is
    made of: "tomato soup" is the colour the dictionary gives a tomato ("mildly acid red or
    yellow pulpy fruit"), "orange juice" that of an orange. Only a modifier that is a food
    counts ("coffee mug" is not the colour of coffee: a mug is not made of it)."""
    from vilabot_warp.planner.glosses import lookup
    from vilabot_warp.planner.vocabulary import singular_words

    colours = tuple(v for v in asked if FAMILY[v] == "colour")
    tokens = singular_words(name).split()
    head = lookup(name)
    if not colours or len(tokens) < 2 or head is None or head[3] != "food":
        return 0.0
    for word in tokens[:-1]:
        found = lookup(word)
        if found is not None and found[3] == "food":
            said = names_attribute(word, colours, f"{word}: {found[1]}", 1.0)
            if said:
                return said
    return 0.0


def kind_attribute(tags, made: bool, asked: tuple[str, ...], made_families: tuple[str, ...] = ("taste",),
                   plain: bool = False, tastes: tuple[str, ...] | None = None) -> float:
    """+1 / -1 / 0 as ``names_attribute``, from what a name's kind says (``categories``): the
    taste and temperature tags of its kind ("candy": sweet; "frozen dessert": cold; "dish":
    served hot); a made thing (a WordNet artifact) has none of ``made_families`` (a taste; a
    temperature too, where the request asks for the thing that has it), a solid food no
    temperature but its kind's, and a ``plain`` kind (``categories.PLAIN_KINDS``: bread) no
    taste; with ``tastes`` (``categories.KIND_TASTES``: a fruit is sweet or sour), a taste
    outside them is ruled out (a plum is not spicy), one inside them left open. Colours are not
    read here: a kind says nothing of them."""
    own = [t for t in tags if t in FAMILY and FAMILY[t] != "colour"]
    total, counted = 0.0, 0
    for value in asked:
        if FAMILY[value] == "colour":
            continue
        counted += 1
        same = [_canonical(w) for w in own if FAMILY[w] == FAMILY[value]]
        if _canonical(value) in same:
            total += 1.0
        elif same or (made and FAMILY[value] in made_families) or (plain and FAMILY[value] == "taste") or (
                tastes is not None and FAMILY[value] == "taste" and _canonical(value) not in tastes) or (
                FAMILY[value] == "temperature" and "temperature" in made_families and _solid_food(tags)):
            total -= 1.0
    return total / counted if counted else 0.0


def _solid_food(tags) -> bool:
    """A food of a known kind that is not a drink (fruit, bread, candy, a cracker): it is hot or
    cold only where its kind says so (a dish is served hot, a frozen dessert is cold); a drink
    may be served chilled whatever its kind."""
    return "food" in tags and "drink" not in tags


def _canonical(value: str) -> str:
    """One word for the values that are the same for this purpose ("iced tea" is cold)."""
    return {"gray": "grey", "savory": "salty", "savoury": "salty", "chilled": "cold", "iced": "cold",
            "frozen": "cold", "warm": "hot"}.get(value, value)


def catalogue_has(value: str, thing) -> bool:
    """The catalogue knows ``thing`` (a ``catalog.ObjectClass``) to have ``value``."""
    from vilabot_warp.planner.object_uses import OBJECT_COLOURS

    if FAMILY[value] == "colour":
        return ("grey" if value == "gray" else value) in OBJECT_COLOURS.get(thing.name, ())
    return value in thing.tags or any(value in words and tag in thing.tags for tag, words in _TAG_WORDS.items())


#: Catalogue tags and the attribute words that mean them.
_TAG_WORDS = {"cold": ("chilled", "iced", "frozen"), "warm": ("hot",), "salty": ("savoury", "savory")}


def usual_colour(name: str, asked: tuple[str, ...], against: bool = False) -> float:
    """+1 when an asked colour is one the name's kind usually has (``categories.usual_colours``:
    a wok is a pan, and pans are mostly black), else 0: a made thing comes in any colour, so
    its kind's usual colour makes it likely, and another colour does not rule it out (with
    ``against``, it does: -1)."""
    from vilabot_warp.planner.categories import usual_colours

    colours = [v for v in asked if FAMILY[v] == "colour"]
    usual = {_canonical(c) for c in usual_colours(name)}
    if not colours or not usual:
        return 0.0
    total = sum(1.0 if _canonical(v) in usual else (-1.0 if against else 0.0) for v in colours)
    return total / len(colours)
