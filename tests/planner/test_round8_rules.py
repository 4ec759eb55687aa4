"""Issue 14, eighth round: a listed kind of a named thing answers for it (``kind_answers``)."""

import pytest

# The round-7 helper (plan in a home of the probes' receptacles with some settings changed);
# pytest puts this folder on the path (no __init__.py here).
from test_round7_rules import _plan

from vilabot_warp.planner.categories import kind_chain
from vilabot_warp.planner.plan import PlanRefusal


def test_a_kind_of_the_named_thing_answers_for_it(planner):
    # A thriller novel is a novel, and a novel a book (the dictionary's hypernyms), so it is what
    # "a good book" asks for in a home with no book; nothing of that kind and it is refused.
    assert "book" in kind_chain("thriller novel")
    home = ("thriller novel", "shoelaces", "oven mitt", "ping pong ball", "pecans", "mustard")
    assert _plan(planner, "I'd like a good book to get lost in.", home).object == "thriller_novel"
    assert _plan(planner, "Bring me a book.", home).object == "thriller_novel"
    with pytest.raises(PlanRefusal):
        _plan(planner, "Bring me a book.", home, kind_answers=False)
    with pytest.raises(PlanRefusal) as refusal:
        _plan(planner, "Bring me a book.", ("shoelaces", "oven mitt", "pecans", "mustard"))
    assert refusal.value.reason == "absent"


def test_a_name_that_only_shares_a_word_is_no_kind_of_it(planner):
    # A bookmark marks a page: "book" is in its word, not in its kind, so it answers no request
    # for a book, and with nothing else the request is refused.
    assert "book" not in kind_chain("bookmark")
    with pytest.raises(PlanRefusal):
        _plan(planner, "Bring me a book.", ("bookmark", "pecans", "shoelaces"))
    assert _plan(planner, "Bring me a book.", ("bookmark", "thriller novel", "pecans")).object == "thriller_novel"


def test_a_food_in_a_form_or_portion_is_that_food():
    # The last word alone is a stick, a ring, a cube of anything; with a food's word before it
    # the name is that food. A name the dictionary knows whole keeps its own sense.
    from vilabot_warp.planner.glosses import lookup

    assert lookup("pretzel sticks")[0] == "pretzel" and lookup("pretzel sticks")[3] == "food"
    assert lookup("onion rings")[0] == "onion"
    assert lookup("sugar cubes")[0] == "sugar"
    assert lookup("fish sticks")[0] == "fish stick"
    assert lookup("ice cubes")[0] == "ice cube"
    assert lookup("soap bar")[3] != "food"  # no food before the form word


def test_a_sweetener_is_sweet_and_so_never_spicy(planner):
    home = ("sugar cubes", "cranberries", "ice cubes", "tote bag", "notepad", "pullover")
    with pytest.raises(PlanRefusal):
        _plan(planner, "Pass me something spicy.", home)
    assert _plan(planner, "Bring me something salty.",
                 ("pretzel sticks", "fudge", "shoelaces", "birthday card", "chalk")).object == "pretzel_sticks"


def test_the_fifth_fresh_set_names_no_catalogue_or_dev_thing():
    from vilabot_warp.planner.fresh_probes import FRESH_PROBES_E
    from vilabot_warp.planner.open_vocab_vocabulary import DEV_THINGS
    from vilabot_warp.planner.vocabulary import canonical_name
    from vilabot_warp.scene.catalog import OBJECTS

    taken = {canonical_name(t.name) for t in DEV_THINGS} | {o.name for o in OBJECTS}
    for kind, _query, objects, good in FRESH_PROBES_E:
        assert kind in ("need", "attribute", "purpose", "nothing_fits")
        assert (kind == "nothing_fits") == (not good) and set(good) <= set(objects)
        assert not {canonical_name(n) for n in objects} & taken, objects
