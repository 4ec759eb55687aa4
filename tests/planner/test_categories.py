"""Issue 14, fourth round: a name's kind (its WordNet hypernyms) gives it the catalogue's tags,
so it meets the needs those tags meet; and a purpose that nothing listed serves is refused."""

import dataclasses

import pytest

from vilabot_warp.planner import glosses
from vilabot_warp.planner.categories import fits_need, name_tags
from vilabot_warp.planner.plan import DELIVER, Plan, PlanRefusal
from vilabot_warp.scene.catalog import OBJECTS


def test_ancestors_reach_the_root():
    chain = glosses.ancestors("iced_tea")
    assert chain[:2] == ("tea", "beverage") and "food" in chain and chain[-1] in ("entity", "abstraction")
    assert glosses.ancestors("zzqx_blorp") == ()


def test_kinds_agree_with_the_catalogue():
    """The table is general knowledge, checked on the catalogue: a catalogue thing's kind gives
    only tags the catalogue gives it too, but for WordNet's own first senses (its "chocolate"
    is the drink, its "notebook" the computer, its "sandwich" a snack food)."""
    known_exceptions = {"chocolate", "notebook", "sandwich"}
    tagged = 0
    for thing in OBJECTS:
        tags = name_tags(thing.name)
        tagged += bool(tags)
        if thing.name not in known_exceptions:
            assert tags <= set(thing.tags), thing.name
    assert tagged >= len(OBJECTS) // 2  # the table says something of most catalogue things


def test_the_nearest_kind_decides():
    assert name_tags("pretzels") == {"food", "salty", "snack"}   # a cracker before it is bread
    assert name_tags("Root Beers") >= {"drink"}                   # plural, free text
    assert name_tags("toy_train") == {"toy", "play"}              # by its own word "toy"
    assert name_tags("zzqx_blorp") == frozenset()


def test_fits_need():
    assert fits_need(frozenset({"drink"}), ("drink",), ("warm",))
    assert not fits_need(frozenset({"drink", "warm"}), ("drink",), ("warm",))
    assert not fits_need(frozenset(), (), ())


@pytest.mark.parametrize("query, objects, answer", [
    # Stew is a dish, food for a meal; nothing in the catalogue is much like the word.
    ("I want some lunch", ("stew", "toffee", "stapler", "kite"), "stew"),
    ("I skipped lunch and I'm really hungry", ("toffee", "kite", "stew", "stapler"), "stew"),
])
def test_a_kind_meets_a_need(planner, query, objects, answer):
    assert planner.plan(query, objects, ("counter",)) == Plan(DELIVER, answer)
    without = dataclasses.replace(planner.config, tag_weight=0.0)
    start = planner.config
    try:
        planner.config, planner._homes = without, {}
        with pytest.raises(PlanRefusal):  # the kinds are what finds it
            planner.plan(query, objects, ("counter",))
    finally:
        planner.config, planner._homes = start, {}


def test_a_purpose_nothing_serves_is_refused(planner):
    query = "Bring me something I can use to sweep up the crumbs."
    home = ("Tomato Soup", "ice_cream", "bath_towel", "highlighter")
    with pytest.raises(PlanRefusal) as refused:
        planner.plan(query, home, ("counter",))
    assert refused.value.reason == "absent"
    # With the thing that serves it, it is found; and the check is what refuses above.
    assert planner.plan(query, home + ("dustpan",), ("counter",)) == Plan(DELIVER, "dustpan")
    start = planner.config
    try:
        planner.config, planner._homes = dataclasses.replace(start, min_lift=None, purpose_min_standing=None), {}
        assert planner.plan(query, home, ("counter",)).object == "bath_towel"
    finally:
        planner.config, planner._homes = start, {}


def test_what_a_kind_says_of_a_taste_or_temperature():
    from vilabot_warp.planner.attributes import kind_attribute

    assert kind_attribute(frozenset({"food", "sweet", "snack"}), False, ("sweet",)) == 1.0
    assert kind_attribute(frozenset({"food", "sweet", "snack"}), False, ("sour",)) == -1.0   # its taste is another
    assert kind_attribute(frozenset({"food", "meal", "warm"}), False, ("hot",)) == 1.0       # a dish is served hot
    assert kind_attribute(frozenset(), True, ("salty",)) == -1.0                            # a made thing has no taste
    assert kind_attribute(frozenset(), True, ("cold",)) == 0.0                              # but may be cold
    assert kind_attribute(frozenset({"food", "sweet"}), False, ("red",)) == 0.0             # nor colours


def test_the_catalogue_knows_its_own_things(planner):
    # WordNet's first "cake" is a block (a made thing, which has no taste): the catalogue's
    # cake is sweet, and what a kind says never overrules it.
    plan = planner.plan("I want something sweet after my meal", ("cake", "bowl", "wallet", "plate"), ("counter",))
    assert plan == Plan(DELIVER, "cake")


def test_a_food_has_the_colour_of_what_it_is_made_of():
    from vilabot_warp.planner.attributes import ingredient_colour

    assert ingredient_colour("Tomato Soup", ("red",)) == 1.0
    assert ingredient_colour("tomato_soup", ("blue",)) == -1.0
    assert ingredient_colour("coffee_mug", ("brown",)) == 0.0    # a mug is not made of coffee
    assert ingredient_colour("lemon", ("yellow",)) == 0.0        # one word: its own gloss speaks


def test_red_soup_among_made_things(planner):
    # A red thing asked for: the soup is red by its tomatoes; the made things' colours are unknown.
    plan = planner.plan("Get me something red.", ("Tomato Soup", "torch", "headset", "pretzels"), ("counter",))
    assert plan == Plan(DELIVER, "tomato_soup")
