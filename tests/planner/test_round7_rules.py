"""Issue 14, seventh round: rules found from fresh DEV probes (``planner.fresh_probes``): homes
and wordings written apart from every split of the dataset."""

import dataclasses

import pytest

from vilabot_warp.planner import glosses
from vilabot_warp.planner.analysis import analyse, purpose_objects
from vilabot_warp.planner.attributes import kind_attribute, names_attribute
from vilabot_warp.planner.categories import eaten, name_tags, nearest_category, usual_colours
from vilabot_warp.planner.lexicon import object_surfaces, receptacle_surfaces
from vilabot_warp.planner.plan import PlanRefusal

RECEPTACLES = ("sideboard", "hall_table")


def _plan(planner, query, objects, **config):
    start = planner.config
    planner.config = dataclasses.replace(start, **config)
    planner._homes.clear()
    try:
        return planner.plan(query, list(objects), list(RECEPTACLES))
    finally:
        planner.config = start
        planner._homes.clear()


def _analyse(query):
    return analyse(query, object_surfaces(), receptacle_surfaces())


def test_a_colour_word_after_something_names_no_object(planner):
    # "Orange" is a catalogue fruit; after "something" it is the colour, as "yellow" would be.
    assert not _analyse("Get me something orange.").goals
    assert not _analyse("Bring me the orange one.").goals
    assert [m.name for m in _analyse("Bring me the orange.").goals] == ["orange"]
    home = ("carrots", "walnuts", "marshmallows", "bagels", "sardines", "honey")
    assert _plan(planner, "Get me something orange.", home).object == "carrots"   # "orange root"


def test_a_relative_clause_after_something_says_a_purpose(planner):
    a = _analyse("Get me something I can light the candles with.")
    assert not a.goals and [m.name for m in a.contexts] == ["candle"] and a.purpose
    assert {"candles", "candle"} <= purpose_objects(a.tokens, a.clause_of)
    assert "light" not in purpose_objects(a.tokens, a.clause_of)          # the verb, not its object
    a = _analyse("Bring me something I can use to tighten this screw.")
    assert purpose_objects(a.tokens, a.clause_of) == {"screw"}
    home = ("matches", "plums", "yarn", "calculator", "flip_flops", "hand_cream")
    assert _plan(planner, "Get me something I can light the candles with.", home).object == "matches"


def test_a_dictionary_compound_is_no_kind_of_its_last_word(planner):
    # WordNet's magnifying glass is a magnifier; its "glass" is no drinking glass (the cup).
    home = planner.home(["magnifying_glass", "coffee_mug"], ["sideboard"])
    cup, mug = planner.object_names.index("cup"), planner.object_names.index("mug")
    assert home.object_anchor[0, cup] < 0.9
    assert home.object_anchor[1, mug] >= 0.9                     # not in WordNet: still a mug
    assert name_tags("magnifying_glass") == {"vision"}
    home = ("magnifying_glass", "marshmallows", "yarn", "flip_flops", "ladle", "envelope")
    assert _plan(planner, "I can't make out the tiny print on this label.", home).object == "magnifying_glass"


def test_a_prepared_food_by_its_food_sense_and_what_preparing_gives_it():
    assert glosses.lookup("salted peanuts")[0] == "peanut"      # the nut, not the vine
    assert glosses.lookup("plush_dog") is None and glosses.lookup("hole_punch") is None
    assert names_attribute("salted_peanuts", ("salty",)) == 1.0
    assert names_attribute("salted_peanuts", ("sweet",)) == -1.0
    # Preserved in vinegar or brine: "pickle: vegetables ... preserved in brine or vinegar".
    assert names_attribute("pickles", ("sour",), glosses.description("pickles"), 1.0) == 1.0


def test_kinds_of_round_seven():
    assert "dessert" in name_tags("cheesecake") and "dessert" in name_tags("gateau")
    assert "dessert" not in name_tags("doughnuts") and "snack" in name_tags("doughnuts")
    assert name_tags("pancakes") == {"food", "sweet", "breakfast"}
    assert name_tags("walnuts") == {"food", "snack"}
    assert name_tags("boom box") == {"electronics", "music"}
    assert nearest_category("cough syrup") == "medicine" and "medicine" in name_tags("cough_syrup")
    assert nearest_category("syrup") != "medicine"
    assert usual_colours("plums") == ("purple",) and usual_colours("corn") == ("yellow",)


def test_a_fruit_is_sweet_or_sour_and_a_nut_has_no_taste_of_its_own(planner):
    fruit = frozenset({"food", "fruit", "healthy"})
    assert kind_attribute(fruit, False, ("spicy",), tastes=("sweet", "sour")) == -1.0
    assert kind_attribute(fruit, False, ("sour",), tastes=("sweet", "sour")) == 0.0
    home = ("marshmallows", "plums", "stapler", "yarn", "lantern", "cardigan")
    with pytest.raises(PlanRefusal):
        _plan(planner, "Could you get me something spicy?", home)
    home = ("hot_sauce",) + home[:5]
    assert _plan(planner, "Could you get me something spicy?", home).object == "hot_sauce"


def test_what_a_request_calls_for_is_food_or_not(planner):
    assert eaten("jam") is True and eaten("envelope") is False and eaten("teacup") is None
    assert eaten("aspirin") is None                      # a medicine is no food
    home = ("boom box", "jam", "ruler", "garden_gloves", "cinnamon", "sieve")
    query = "I'm going to listen to a podcast."
    assert _plan(planner, query, home).object == "boom_box"
    assert _plan(planner, query, home, kind_agreement=False).object == "jam"   # "jam" is near music
    home = ("screwdriver", "crayons", "envelope", "hand_cream", "stapler", "yarn")
    with pytest.raises(PlanRefusal):
        _plan(planner, "I'm famished, I haven't eaten all day.", home)


def test_a_need_exempts_a_purpose_only_where_the_request_states_it(planner):
    # "Something to put these flowers in" fits "I am cold" a little (0.36): a pullover is no vase.
    home = ("jug", "novels", "bobby pins", "notepad", "salsa", "pullover")
    query = "Could you get me something to put these flowers in?"
    assert _plan(planner, query, home, stated_need_least=-1.0).object == "pullover"
    with pytest.raises(PlanRefusal):
        _plan(planner, query, home)
    # "Something to wet my whistle" states thirst (round 5's exemption still holds).
    home = ("orange_juice", "dental_floss", "blueberries", "lasagna", "microfiber_cloth", "desktop_computer")
    assert _plan(planner, "I need something to wet my whistle.", home).object == "orange_juice"


def test_requests_by_purpose_and_bare_attribute_requests_are_tasks(planner):
    home = ("cherries", "avocados", "hazelnuts", "cauliflower", "mandarins", "grapefruit")
    assert _plan(planner, "Something red, please.", home).object == "cherries"
    home = ("pressure gauge", "jam", "frisbee", "mittens", "cherries", "paperback")
    assert _plan(planner, "I need something to check the tyre pressure.", home).object == "pressure_gauge"
    with pytest.raises(PlanRefusal) as refused:
        _plan(planner, "What's the weather like?", home)
    assert refused.value.reason == "not_a_task"


def test_the_fresh_probes_name_no_catalogue_or_dev_thing():
    # A few are other words for catalogue things ("painkillers", "notepad"), as another home's
    # would be; none is a catalogue name or a DEV vocabulary name.
    from vilabot_warp.planner.fresh_probes import FRESH_PROBES, FRESH_PROBES_B, FRESH_PROBES_C
    from vilabot_warp.planner.open_vocab_vocabulary import DEV_THINGS
    from vilabot_warp.planner.vocabulary import canonical_name
    from vilabot_warp.scene.catalog import OBJECTS

    taken = {canonical_name(t.name) for t in DEV_THINGS} | {o.name for o in OBJECTS}
    for kind, query, objects, good in FRESH_PROBES + FRESH_PROBES_B + FRESH_PROBES_C:
        assert kind in ("need", "attribute", "purpose", "nothing_fits")
        assert (kind == "nothing_fits") == (not good) and set(good) <= set(objects)
        assert not {canonical_name(n) for n in objects} & taken, objects


def test_what_a_purpose_acts_on_is_not_the_kind_it_calls_for(planner):
    # "To toast the bread": the catalogue's bread scores high, but the toaster serves it.
    home = ("toaster", "pecans", "shoelaces", "oven mitt", "chalk", "birthday card")
    assert _plan(planner, "I need something to toast the bread.", home).object == "toaster"
