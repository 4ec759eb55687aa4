"""Issue 14, eighth round: a listed kind of a named thing answers for it (``kind_answers``)."""

import dataclasses

import pytest

from vilabot_warp.planner.categories import kind_chain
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
