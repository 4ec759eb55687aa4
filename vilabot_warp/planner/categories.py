"""What kind of thing a name is, in the catalogue's own tags, from what the dictionary says it is.

A need is met by the catalogue things carrying its tags (``query_needs.Need``: thirsty -> a
drink that is not warm; a meal -> food that is no sweet, snack, fruit or drink). A name the
catalogue does not know gets those tags from its WordNet hypernyms (``glosses.ancestors``):
"iced tea" is a kind of tea, a beverage, so a drink, and meets thirst; "lasagna" is a dish, so
food for a meal; "kiwi" an edible fruit; "torch" a source of illumination, for the dark. The
need is then read off the tags the same way as for a catalogue thing, and no catalogue thing
has to be like the name.

``CATEGORY_TAGS`` is a small table of general English: for a WordNet category, the catalogue
tags any member of it carries (what the category *is* for), written once from the categories'
meaning and the catalogue's tags, not from any request or vocabulary of the dataset. It is
checked on the catalogue itself (``tests/planner/test_categories.py``): a catalogue thing whose
dictionary sense falls in a category carries the category's tags.
"""

from __future__ import annotations

import functools
import re

#: WordNet category (a hypernym's first lemma) -> catalogue tags every member of it carries.
CATEGORY_TAGS: dict[str, tuple[str, ...]] = {
    # Food and drink.
    "beverage": ("drink",),
    "fruit juice": ("drink", "sweet"),
    "soft drink": ("drink", "sweet", "cold"),
    "edible fruit": ("food", "fruit", "healthy"),
    "sweet": ("food", "sweet", "snack"),       # WordNet's confection ("candy", "jelly bean")
    "candy": ("food", "sweet", "snack"),
    "dessert": ("food", "sweet", "dessert"),
    "frozen dessert": ("food", "sweet", "dessert", "cold"),
    "pastry": ("food", "sweet"),
    # A cake is a dessert (a cheesecake, a gateau, a cupcake: the catalogue's cake is one),
    # but for the cakes fried or made on a griddle, nearer in their chains: a doughnut is a
    # snack (as the catalogue's donut is), pancakes and waffles are for breakfast.
    "cake": ("food", "sweet", "dessert"),
    "friedcake": ("food", "sweet", "snack"),   # doughnuts, crullers
    "pancake": ("food", "sweet", "breakfast"),
    "waffle": ("food", "sweet", "breakfast"),
    "cookie": ("food", "sweet", "snack"),      # brownies, granola bars
    "chocolate candy": ("food", "sweet", "snack"),
    "popcorn": ("food", "snack"),
    "edible nut": ("food", "snack"),           # peanuts, walnuts, cashews: nibbled, not a meal
    "snack food": ("food", "snack"),
    "cracker": ("food", "salty", "snack"),
    "sweetening": ("food", "sweet"),          # sugar, honey, syrup: sweet, and never spicy
    "dish": ("food", "meal", "warm"),          # a prepared dish is served hot
    "salad": ("food", "meal", "cold"),         # round 11: but a salad cold (coleslaw, potato salad)
    "meat pie": ("food", "meal", "warm"),      # round 11: a pie of meat is a hot meal, not a pastry's sweet
    "bread": ("food", "breakfast"),
    # Meat and fish (round 9): food, whose tastes are savoury (``KIND_TASTES``).
    "meat": ("food",),
    "seafood": ("food",),
    "cereal": ("food", "breakfast"),
    # Things to eat and drink with, and to cook with.
    "drinking vessel": ("drink", "vessel"),
    "cup": ("drink", "vessel"),                # WordNet's cup is crockery, not a drinking vessel
    "cutlery": ("kitchenware", "eating"),
    "cooking utensil": ("kitchenware", "cooking"),
    "cutting implement": ("cutting", "tool"),
    "opener": ("opening", "tool"),
    # Reading, writing, work, electronics.
    "publication": ("reading", "leisure"),
    "book": ("reading", "leisure"),            # the bound pages (a "hardcover book"), not the work
    "newspaper": ("reading", "news"),
    "writing implement": ("writing", "work"),
    "computer": ("work", "electronics"),
    "telephone": ("electronics", "calling"),
    "phone": ("electronics", "calling"),
    "earphone": ("electronics", "music"),
    "loudspeaker": ("electronics", "music"),
    "radio receiver": ("electronics", "music"),
    # A sense's own words, where its synset's first lemma is another ("radio" is WordNet's
    # "radio receiver", "speaker" its "loudspeaker"): a name is looked up by its own words.
    "radio": ("electronics", "music"),
    "speaker": ("electronics", "music"),
    "audio system": ("electronics", "music"),  # stereos, boom boxes, record players
    "optical instrument": ("vision",),
    "magnifier": ("vision",),                  # a magnifying glass, a loupe: to see small print
    "remote control": ("electronics", "tv"),
    "remote": ("electronics", "tv"),           # WordNet's first "remote" is the remote control
    "television receiver": ("electronics", "tv"),
    "magazine": ("reading", "leisure"),        # the physical magazine, as "book" above
    # Play and comfort.
    "plaything": ("toy", "play"),
    "game equipment": ("toy", "play"),
    "bedclothes": ("warm", "cold_weather", "comfort"),
    # Clothing and devices for the cold: a made thing has no temperature of its own
    # (``attributes.kind_attribute``), except these, which keep one warm.
    "sweater": ("warm", "cold_weather"),       # jumpers, cardigans
    "scarf": ("warm", "cold_weather"),
    "mitten": ("warm", "cold_weather"),
    "overgarment": ("warm", "cold_weather"),   # coats, jackets, cloaks, shawls
    "heater": ("warm", "cold_weather"),        # space heaters, heating pads
    "handwear": ("warm", "cold_weather"),      # mittens
    "glove": ("warm", "cold_weather"),         # WordNet's first glove is the baseball one
    "sock": ("warm", "cold_weather"),
    "beanie": ("warm", "cold_weather"),
    "cushion": ("comfort", "sleep"),
    # Light, going out, washing and health.
    "source of illumination": ("light",),
    "key": ("leaving", "travel"),
    "bag": ("bag", "travel"),
    "towel": ("bath", "drying"),
    "cleansing agent": ("hygiene", "washing"),
    "cleaning implement": ("cleaning",),
    "sponge": ("cleaning",),                   # WordNet's is an absorbent material
    "umbrella": ("rain", "leaving"),
    "raincoat": ("rain",),                     # for the rain, not the cold
    "galosh": ("rain",),
    "wellington": ("rain",),                   # rubber boots
    "wellington boot": ("rain",),
    "bathrobe": ("bath", "drying"),
    "washcloth": ("hygiene", "washing"),
    "earplug": ("sleep",),                     # WordNet's is an earphone, for music
    # Teeth and noses.
    "toothbrush": ("hygiene", "teeth"),
    "dentifrice": ("hygiene", "teeth"),        # toothpaste, tooth powder
    "dental floss": ("hygiene", "teeth"),
    "tissue": ("health", "sneeze"),            # facial tissues (WordNet's is a paper)
    "handkerchief": ("sneeze",),
    "medicine": ("health", "medicine"),
    "drug": ("health", "medicine"),
}

#: A name's own words that say its kind ("toy train", "rain boots").
WORD_TAGS: dict[str, tuple[str, ...]] = {
    "toy": ("toy", "play"), "rain": ("rain",),
    # Cloth that keeps one warm ("wool socks", "fleece jacket").
    "wool": ("warm", "cold_weather"), "woollen": ("warm", "cold_weather"), "woolen": ("warm", "cold_weather"),
    "fleece": ("warm", "cold_weather"),
}


def name_tags(name: str) -> frozenset[str]:
    """The catalogue tags a listed name carries by its kind: those of the nearest
    ``CATEGORY_TAGS`` category its dictionary sense is (itself, else its nearest hypernym in
    the table: a pretzel is a cracker before it is bread, so salty and no breakfast), and of
    its own ``WORD_TAGS`` words; empty when neither says anything."""
    from vilabot_warp.planner.vocabulary import name_words, singular_words

    category = nearest_category(name)
    tags = set(CATEGORY_TAGS[category]) if category is not None else set()
    tags |= {t for w in name_words(name).lower().split() for t in WORD_TAGS.get(w, ())}
    if holds_food(name) and any(HOT_DRINKS & set(kind_chain(w)) for w in singular_words(name).split()[:-1]):
        tags |= {"drink", "warm"}
    if not tags and _remedy_in_a_dose(name):
        tags = set(CATEGORY_TAGS["medicine"])
    return frozenset(tags)


def _remedy_in_a_dose(name: str) -> bool:
    """Round 11: a name ending in a form a remedy is taken in, whose other words the dictionary
    knows as an agent, a drug or a vitamin ("antacid tablets", "vitamin c tablets";
    ``glosses.DOSES``), is a medicine."""
    from vilabot_warp.planner.glosses import DOSES, REMEDIES, ancestors, lookup
    from vilabot_warp.planner.vocabulary import name_words, singular, singular_words

    words = name_words(name).lower().split()
    found = lookup(name)
    return (len(words) > 1 and singular(words[-1]) in DOSES and found is not None
            and found[0] != singular_words(name) and bool(REMEDIES & set(ancestors(name))))


#: Drinks served hot: a cup or mug named by one ("espresso cup", "coffee mug", "tea cup")
#: holds a hot drink, as the catalogue's mug is a warm drink.
HOT_DRINKS = frozenset({"coffee", "tea", "cocoa", "hot chocolate"})


#: ``CATEGORY_TAGS`` kinds whose members have no marked taste unless their own words or
#: definition give one: plain bread is neither sweet nor sour ("croissant", "bagel"), while a
#: "muffin" is "a sweet quick bread" by its definition, which is read first.
PLAIN_KINDS = frozenset({"bread"})

#: ``CATEGORY_TAGS`` kinds and the tastes their members may have, where their own words or
#: definition say none: a fruit is sweet or sour, never salty or spicy ("something spicy" is no
#: call for the plums), and a nut has no marked taste unless salted or sweetened, which its
#: name says ("salted peanuts", ``attributes._NAME_WORDS``). Read by ``attributes.kind_attribute``.
KIND_TASTES: dict[str, tuple[str, ...]] = {"edible fruit": ("sweet", "sour"), "edible nut": (),
                                           # Round 9: meat and fish are salty or spicy, never
                                           # sweet or sour ("something sour": not the salami).
                                           "meat": ("salty", "spicy"), "seafood": ("salty", "spicy"),
                                           "meat pie": ("salty", "spicy")}


#: Kinds of made thing that hold food or drink, and so may be as hot or cold as what they hold:
#: the catalogue's own mug is a warm drink, a cup a drink ("teacup", "thermos", "soup bowl").
HOLDER_KINDS = frozenset({"vessel", "cup", "crockery"})


@functools.lru_cache(maxsize=4096)
def eaten(name: str) -> bool | None:
    """What a listed name is, for a request: True for a thing to eat or drink (the dictionary's
    food, or a kind the catalogue tags food or drink), False for a made thing that holds none
    (a stapler, mittens; not a cup, bowl or bottle, ``holds_food``), None when the dictionary
    does not say (``offline.OfflineConfig.kind_agreement``)."""
    from vilabot_warp.planner.glosses import lookup

    found = lookup(name)
    # A medicine is swallowed, but is no food: the catalogue's is a made thing (its bottle).
    if found is None or nearest_category(name) == "medicine":
        return None
    if found[3] == "food" or {"food", "drink"} & name_tags(name) and found[3] != "artifact":
        return True
    if found[3] == "artifact" and not holds_food(name):
        return False
    return None


def holds_food(name: str) -> bool:
    """A listed name is a kind of ``HOLDER_KINDS``: a cup, mug, bottle, bowl or pot."""
    return bool(HOLDER_KINDS & set(kind_chain(name)))


#: ``CATEGORY_TAGS`` categories of things to eat or drink.
FOOD_CATEGORIES = frozenset(k for k, tags in CATEGORY_TAGS.items() if {"food", "drink"} & set(tags)
                            and "vessel" not in tags)


#: Words of a definition that make a food or substance a medicine whatever its kind: a cough
#: drop is "a medicated lozenge", a candy by its hypernyms, but taken for a sore throat, not for
#: hunger.
MEDICINE_WORDS = frozenset({"medicated", "medicinal", "medication"})


#: Ailments a remedy is named by ("cough syrup", "flu tablets", "allergy pills", "sinus spray"):
#: a name with one before its last word is a medicine, whatever its last word is (WordNet's
#: "syrup" is a sweetener). Not "cold", which names temperatures too ("cold brew", "cold pack").
AILMENT_WORDS = frozenset({"cough", "flu", "allergy", "allergies", "sinus", "headache", "migraine", "fever",
                           "nausea", "heartburn", "indigestion", "pain", "itch", "hayfever"})


def nearest_category(name: str) -> str | None:
    """The nearest ``CATEGORY_TAGS`` category a listed name's dictionary sense is (``name_tags``).
    A made thing is no food whatever its hypernyms' words: WordNet's crockery "dish" (a soup
    bowl, a butter dish) shares its first lemma with the food "dish", a meal served hot. A
    thing its definition calls medicated is a medicine (``MEDICINE_WORDS``), and so is one
    named by an ailment (``AILMENT_WORDS``: "cough syrup")."""
    from vilabot_warp.planner.glosses import lookup
    from vilabot_warp.planner.vocabulary import name_words

    if AILMENT_WORDS & set(name_words(name).lower().split()[:-1]):
        return "medicine"
    found = lookup(name)
    # Only a food or a substance: a plant "with medicinal bark" or a cabinet "for medications" is none.
    if found is not None and found[3] in ("food", "substance") and MEDICINE_WORDS & set(
            re.findall(r"[a-z]+", found[1].lower())):
        return "medicine"
    made = found is not None and found[3] == "artifact"
    return next((k for k in kind_chain(name) if k in CATEGORY_TAGS and not (made and k in FOOD_CATEGORIES)), None)


def fits_need(tags: frozenset[str], all_of: tuple[str, ...], none_of: tuple[str, ...]) -> bool:
    """A thing with ``tags`` meets a need of ``all_of`` / ``none_of`` (``query_needs.Need``)."""
    return bool(tags) and set(all_of) <= tags and not set(none_of) & tags


#: WordNet category (a hypernym's first lemma, or a lemma itself) -> the colours things of it
#: usually are, for made things, whose colour a dictionary definition rarely states (a dustpan
#: may be any colour; most frying pans are black and most cups white). General knowledge of
#: household things, written once; "white goods" is WordNet's own name for linen and for
#: appliances "typically finished in white enamel". Checked on the catalogue's usual colours
#: (``tests/planner/test_usual_colours_and_refusals.py``). A usual colour is a likelihood, not a
#: fact: it may make a thing the answer to its colour, never rule it out for another
#: (``attributes.usual_colour``).
CATEGORY_COLOURS: dict[str, tuple[str, ...]] = {
    "white goods": ("white",),            # sheets, towels, napkins; fridges, washing machines
    "crockery": ("white",),               # cups, bowls of china
    "plate": ("white",),
    "porcelain": ("white",),
    "paper": ("white",),                  # tissues, notepads, toilet paper
    "pillow": ("white",),
    "candle": ("white",),
    "cutlery": ("silver",),
    "knife": ("silver",),
    "key": ("silver",),
    "pan": ("black",),                    # frying pans, skillets, woks
    "electronic equipment": ("black",),   # phones, radios, television sets, printers
    "electro-acoustic transducer": ("black",),  # headphones, speakers, microphones
    "remote control": ("black",),
    "umbrella": ("black",),
    "tire": ("black",),
    "teddy bear": ("brown",),
    "wallet": ("brown",),
    "jean": ("blue",),                    # jeans are denim
    "denim": ("blue",),
    "pencil": ("yellow",),
    "sponge": ("yellow",),
    "fire extinguisher": ("red",),
    "brick": ("red",),
    "piano": ("black",),
    "camera": ("black",),
    "sunglasses": ("black",),
    "coal": ("black",),
    "ink": ("black", "blue"),
    "cotton": ("white",),
    "bandage": ("white",),
    "toothpaste": ("white",),
    "golf ball": ("white",),
    "tennis ball": ("yellow",),
    "basketball": ("orange",),
    # Fruit and vegetables whose WordNet definitions name no colour (the others' do: "orange
    # root", "red fruit", "green acidic fruit", read by ``attributes.gloss_attributes``).
    "plum": ("purple",),
    "prune": ("black", "purple"),
    "raisin": ("brown", "black"),
    "lettuce": ("green",),
    "pea": ("green",),
    "green bean": ("green",),
    "celery": ("green",),
    "kale": ("green",),
    "asparagus": ("green",),
    "cabbage": ("green",),
    "gooseberry": ("green",),
    "olive": ("green", "black"),
    "corn": ("yellow",),
    "pineapple": ("yellow",),
    "mango": ("orange", "yellow"),
    "papaya": ("orange",),
    "peach": ("orange",),
    "radish": ("red",),
    "potato": ("brown",),
    "garlic": ("white",),
    "mushroom": ("white", "brown"),
    "walnut": ("brown",),
    "chestnut": ("brown",),
    "coffee": ("brown", "black"),
    "chocolate": ("brown",),
    "milk": ("white",),
    "egg": ("white", "brown"),
    "rice": ("white",),
    "sugar": ("white",),
    "salt": ("white",),
    "flour": ("white",),
}


def usual_colours(name: str) -> tuple[str, ...]:
    """The colours a listed name's kind usually has: those of the nearest ``CATEGORY_COLOURS``
    category its dictionary sense is (itself, else its nearest hypernym in the table); () when
    the dictionary does not know it or its kind has no usual colour."""
    return next((CATEGORY_COLOURS[k] for k in kind_chain(name) if k in CATEGORY_COLOURS), ())


@functools.lru_cache(maxsize=4096)
def kind_chain(name: str) -> tuple[str, ...]:
    """The words a listed name's dictionary sense is defined as, then every hypernym of it
    ("muffins": muffin, quick bread, bread, baked goods, ...); () when the dictionary does not
    know it."""
    from vilabot_warp.planner.glosses import ancestors, lookup

    found = lookup(name)
    return ((found[0],) + ancestors(name)) if found is not None else ()


def acted_kinds(words) -> set[str]:
    """The kinds that what a purpose acts on is (``analysis.purpose_objects``' words): each
    word's own sense, and for a food its nearest kind where that is a food too ("loaf" -> loaf,
    bread; "food" -> food, not "solid"), so that a thing of that kind is taken as more of what is acted on, not
    as what serves the purpose. A made thing counts as itself only ("tin": a cookie tin opens
    no tin, but a can opener is no tin)."""
    from vilabot_warp.planner.glosses import ancestors, lookup

    out: set[str] = set()
    for word in words:
        found = lookup(word)
        if found is None:
            continue
        out.add(found[0])
        kind = ancestors(word)[:1]
        if found[3] == "food" and kind and (lookup(kind[0]) or ("", "", "", ""))[3] == "food":
            out.update(kind)
    return out
