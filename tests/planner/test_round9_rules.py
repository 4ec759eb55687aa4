"""Issue 14, ninth round: rules of general English, each judged on the DEV figures and the fresh
DEV probes (set F written before any of them), never on a test split."""

import pytest

# The round-7 helper (plan in a home of the probes' receptacles with some settings changed);
# pytest puts this folder on the path (no __init__.py here).
from test_round7_rules import _plan

from vilabot_warp.planner.plan import PlanRefusal


# Sets F and G came with round 9, H and I with round 11: one check for all four.
@pytest.mark.parametrize("which, count", [("F", 40), ("G", 30), ("H", 42), ("I", 30)])
def test_the_fresh_sets_from_round_nine_on_name_no_catalogue_or_dev_thing(which, count):
    from vilabot_warp.planner import fresh_probes
    from vilabot_warp.planner.open_vocab_vocabulary import DEV_THINGS
    from vilabot_warp.planner.vocabulary import canonical_name
    from vilabot_warp.scene.catalog import OBJECTS

    taken = {canonical_name(t.name) for t in DEV_THINGS} | {o.name for o in OBJECTS}
    probes = getattr(fresh_probes, f"FRESH_PROBES_{which}")
    assert len(probes) == count
    for kind, _query, objects, good in probes:
        assert kind in ("need", "attribute", "purpose", "nothing_fits")
        assert (kind == "nothing_fits") == (not good) and set(good) <= set(objects)
        assert not {canonical_name(n) for n in objects} & taken, objects


def test_validation_runs_the_sixth_and_seventh_sets(planner):
    from vilabot_warp.planner.validation import fresh_probe_results

    for which, count in (("f", 40), ("g", 30)):
        rows = fresh_probe_results(planner, which)
        assert len(rows) == count and {r["kind"] for r in rows} == {"need", "attribute", "purpose", "nothing_fits"}


def test_a_compound_of_two_words_is_looked_up_closed_and_hyphenated():
    # "fruit cake" is WordNet's "fruitcake", a rich cake, not the "cake" that is first a block
    # of soap; "flip flops" its "flip-flop", a sandal. One word is not split ("cornflakes").
    from vilabot_warp.planner.glosses import lookup

    assert lookup("fruit cake")[0] == "fruitcake" and lookup("fruit cake")[3] == "food"
    assert lookup("flip_flops")[0] == "flip-flop"
    assert lookup("tin foil")[0] == "tin foil"  # known open: kept
    assert lookup("cornflakes") is None


def test_a_fruit_cake_is_sweet(planner):
    home = ("fruit cake", "salami", "rice crackers", "doormat", "corkscrew", "garden hose")
    assert _plan(planner, "Could you fetch me something sweet?", home).object == "fruit_cake"


def test_a_named_thing_that_is_not_asked_for_leaves_the_request_implicit(planner):
    from vilabot_warp.planner.analysis import analyse, asked_for

    def goal_asked(query):
        a = analyse(query, planner.object_table, planner.receptacle_table)
        return asked_for(a, a.goals[0])

    assert goal_asked("Bring me a cup.") and goal_asked("Could you get me the red mug?")
    assert not goal_asked("I'd like a cup of tea.")            # a measure of what is wanted
    assert not goal_asked("My glasses are all smudged.")       # the state the person is in
    assert not goal_asked("I'm going to bake some bread.")     # what another verb acts on
    assert not goal_asked("I have to jot down a phone number quickly.")
    home = ("teabags", "doormat", "shoehorn", "picture frame", "garden hose", "corkscrew")
    assert _plan(planner, "I'd like a cup of tea.", home).object == "teabags"
    home = ("lens cloth", "salami", "doormat", "garden hose", "teabags", "shoehorn")
    assert _plan(planner, "My glasses are all smudged.", home).object == "lens_cloth"


def test_a_named_thing_that_is_asked_for_is_still_refused_where_absent(planner):
    with pytest.raises(PlanRefusal) as refusal:
        _plan(planner, "Bring me a cup.", ("doormat", "shoehorn", "picture frame", "garden hose"))
    assert refusal.value.reason == "absent"


def test_a_cup_or_mug_says_neither_kind(planner):
    # The catalogue's cup and mug stand for the drink they hold: where the request calls for
    # them and for drinks, a made thing that holds none is no answer ("I'm so thirsty" is not
    # for a corkscrew), and where it calls for the mug alone, a food or drink may answer.
    with pytest.raises(PlanRefusal):
        _plan(planner, "I'm so thirsty.", ("doormat", "shoehorn", "picture frame", "garden hose", "corkscrew",
                                           "clothes pegs"))
    home = ("sparkling_water", "stapler", "detective novel", "hairbrush", "walnuts", "flip_flops")
    assert _plan(planner, "I'm so thirsty after that walk.", home).object == "sparkling_water"


def test_a_purpose_acting_on_a_drink_may_be_served_by_a_made_thing(planner):
    home = ("teaspoon", "ruler", "frisbee", "mittens", "postcards", "paperback")
    assert _plan(planner, "Could you bring me something to stir my coffee?", home).object == "teaspoon"


def test_the_kinds_modifier_is_no_attribute_of_the_thing():
    # "(a kind of cold cereal)": a cold cereal is served cold, and is no frozen thing; the
    # definition's own words still count.
    from vilabot_warp.planner.attributes import gloss_attributes

    assert gloss_attributes("cornflake: crisp flake made from corn (a kind of cold cereal)") == []
    assert gloss_attributes("lemon: yellow oval fruit with juicy acidic flesh (a kind of citrus)") == ["yellow", "sour"]


def test_the_best_credible_name_answers_where_the_best_scored_is_none(planner):
    # The chalk scores best for "fix this puncture" but is no more for it than for most
    # requests; the bicycle pump is credible and stands out, so it answers (``next_credible``).
    home = ("bicycle pump", "pecans", "fudge", "birthday card", "chalk", "broccoli")
    with pytest.raises(PlanRefusal):
        _plan(planner, "I need something to fix this puncture.", home, next_credible=False)
    assert _plan(planner, "I need something to fix this puncture.", home).object == "bicycle_pump"
    with pytest.raises(PlanRefusal):
        _plan(planner, "I need something to fix this puncture.", ("pecans", "fudge", "birthday card", "chalk"))


def test_a_thing_to_eat_or_drink_is_no_made_thing(planner):
    # Dominoes are WordNet's hooded cloak, an overgarment, so warm; "something warm to drink"
    # says the kind outright, and a made thing is no answer whatever its attribute.
    home = ("iced coffee", "shortbread", "birdseed", "tin foil", "dominoes", "olives")
    with pytest.raises(PlanRefusal):
        _plan(planner, "I want something warm to drink.", home)
    assert _plan(planner, "I want something warm to drink.", home, stated_eating=False).object == "dominoes"
    home = ("mulled wine", "iced coffee", "shortbread", "birdseed", "tin foil", "dominoes")
    assert _plan(planner, "I want something warm to drink.", home).object == "mulled_wine"
    with pytest.raises(PlanRefusal):
        _plan(planner, "Get me something to eat.", ("tin foil", "dominoes", "cufflinks"))


def test_a_name_barely_like_its_anchor_does_not_stand_for_it(planner):
    # Yarn is the best-scored thing for a headache only by a weak likeness to a catalogue
    # thing; with the likeness counted in the fit it is refused (``fit_likeness_penalty``).
    home = ("marshmallows", "shoe_polish", "clothespins", "sketchbook", "tangerine", "yarn")
    assert _plan(planner, "I have a splitting headache.", home, fit_likeness_penalty=0.0).object == "yarn"
    with pytest.raises(PlanRefusal):
        _plan(planner, "I have a splitting headache.", home)
    home = ("aspirin", "marshmallows", "shoe_polish", "clothespins", "sketchbook", "tangerine")
    assert _plan(planner, "I have a splitting headache.", home).object == "aspirin"


def test_meat_and_fish_are_savoury_never_sweet_or_sour(planner):
    from vilabot_warp.planner.categories import KIND_TASTES, nearest_category

    assert nearest_category("salami") == "meat" and nearest_category("sardines") == "seafood"
    assert "sour" not in KIND_TASTES["meat"] and "sweet" not in KIND_TASTES["seafood"]
    with pytest.raises(PlanRefusal):
        _plan(planner, "Bring me something sour.", ("salami", "oatcakes", "cotton wool", "doormat", "shoehorn",
                                                    "fruit cake"))
    home = ("salami", "fruit cake", "ice lolly", "bilberries", "doormat", "shoehorn")
    assert _plan(planner, "I'd like something savoury.", home).object == "salami"
