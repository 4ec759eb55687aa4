"""Issue 14, eleventh round: rules of general English judged on the DEV figures and the fresh
DEV probes (set H written before any of them; set I held out), never on a test split."""

import pytest

# The round-7 helper (plan in a home of the probes' receptacles with some settings changed);
# pytest puts this folder on the path (no __init__.py here).
from test_round7_rules import _plan

from vilabot_warp.planner.plan import PlanRefusal


def test_validation_runs_set_h_by_default_and_set_i_only_by_name(planner):
    from vilabot_warp.planner.validation import FRESH_SETS, fresh_probe_results

    assert "h" in FRESH_SETS and "i" not in FRESH_SETS
    for which, count in (("h", 42), ("i", 30)):
        assert len(fresh_probe_results(planner, which)) == count


def test_an_unknown_fresh_set_is_one_line_and_exit_2(capsys):
    from vilabot_warp.planner.validation import main

    for sets in ("z", "a,zz", ","):
        with pytest.raises(SystemExit) as stop:
            main(["--fresh", "--sets", sets])
        assert stop.value.code == 2
        assert "--sets: no fresh set" in capsys.readouterr().err


HOME = ("heating pad", "chess set", "lemonade", "stapler", "dice", "yarn")


def test_a_receptacle_the_home_lacks_in_a_stated_need_says_where_the_person_is(planner):
    # "Sitting at the desk": the home lists no desk, and nothing is asked to go there.
    query = "My back is killing me from sitting at the desk all day."
    assert _plan(planner, query, HOME).object == "heating_pad"
    with pytest.raises(PlanRefusal) as refused:
        _plan(planner, query, HOME, absent_target_needs_request=False)
    assert refused.value.reason == "no_target"


def test_a_request_to_put_a_thing_on_a_missing_receptacle_is_still_refused(planner):
    for query in ("Put the heating pad on the desk.", "Leave the stapler on the desk, please."):
        with pytest.raises(PlanRefusal) as refused:
            _plan(planner, query, HOME)
        assert refused.value.reason == "no_target"


def test_fancy_after_its_subject_asks_for_a_thing(planner):
    assert _plan(planner, "I fancy a game of chess.", HOME).object == "chess_set"
    for chat in ("Fancy seeing you here!", "Do you fancy a walk later?"):
        with pytest.raises(PlanRefusal) as refused:
            _plan(planner, chat, HOME)
        assert refused.value.reason == "not_a_task"


def test_a_street_name_for_a_drug_is_no_household_sense():
    # WordNet's artifact "chalk" is amphetamine, "snow" cocaine: a home's chalk is neither. A
    # controlled medicine keeps its sense.
    from vilabot_warp.planner.categories import name_tags
    from vilabot_warp.planner.glosses import lookup

    assert lookup("chalk") is None and lookup("snow") is None
    assert "medicine" not in name_tags("chalk")
    assert lookup("codeine")[0] == "codeine" and "medicine" in name_tags("codeine")


def test_chalk_is_no_medicine_for_an_ache(planner):
    home = ("shoelaces", "birthday card", "ping pong ball", "chalk", "pecans", "fudge")
    with pytest.raises(PlanRefusal):
        _plan(planner, "My back is aching terribly.", home)


def test_a_salad_is_a_dish_served_cold():
    from vilabot_warp.planner.categories import name_tags

    assert {"food", "cold"} <= name_tags("coleslaw") and "warm" not in name_tags("potato salad")
    assert "warm" in name_tags("lasagne") or "warm" in name_tags("stew")


def test_a_warm_meal_is_not_the_coleslaw(planner):
    home = ("coleslaw", "ice lolly", "pasta_tongs", "shoehorn", "birthday_cards", "iced_lemon_tea")
    with pytest.raises(PlanRefusal):
        _plan(planner, "Could I have something warm to eat?", home)


def test_a_possessive_compound_is_looked_up_with_its_apostrophe():
    from vilabot_warp.planner.categories import name_tags
    from vilabot_warp.planner.glosses import lookup

    assert lookup("shepherds_pie")[0] == "shepherd's pie"
    assert lookup("carpenters level")[0] == "carpenter's level"
    # A meat pie is a hot savoury meal, not a sweet pastry; an apple pie is still sweet.
    assert {"meal", "warm"} <= name_tags("shepherds pie") and "sweet" not in name_tags("pork pie")
    assert "sweet" in name_tags("apple pie")


def test_a_remedy_in_a_dose_is_that_remedy():
    from vilabot_warp.planner.categories import name_tags
    from vilabot_warp.planner.glosses import lookup

    assert lookup("antacid_tablets")[0] == "antacid"       # not WordNet's slab of stone
    assert "medicine" in name_tags("antacid tablets") and "medicine" in name_tags("vitamin c tablets")
    # A made thing named with a dose word is no remedy: iron tablets fall back to the tablet,
    # hand cream and hair gel keep their own senses.
    for name in ("iron tablets", "hand cream", "hair gel", "dishwasher tablets"):
        assert "medicine" not in name_tags(name), name


def test_round_11_needs_and_attributes_land_on_what_fits(planner):
    home = ("antacid_tablets", "tealights", "shoehorn", "bird feeder", "pecans", "watercolour paints")
    assert _plan(planner, "I feel queasy after that big meal.", home).object == "antacid_tablets"
    home = ("shepherds pie", "coleslaw", "ice lolly", "pasta_tongs", "shoehorn", "birthday_cards")
    assert _plan(planner, "Could I have something warm to eat?", home).object == "shepherds_pie"


def test_a_food_made_with_a_food_is_the_last_ones_food():
    from vilabot_warp.planner.categories import name_tags
    from vilabot_warp.planner.glosses import lookup

    assert lookup("treacle tart")[0] == "tart" and "sweet" in name_tags("treacle tart")
    assert lookup("cheese scone")[0] == "scone"
    assert lookup("hole punch") is None     # a made thing's word before it: still no drink


def test_something_sweet_is_the_treacle_tart_not_the_chilli_sauce(planner):
    home = ("treacle tart", "cucumber", "chilli sauce", "key ring", "plant pot", "bath plug")
    assert _plan(planner, "Something sweet, please.", home).object == "treacle_tart"
