"""Issue 14, fifth round: the usual colours of made things' kinds, what has no temperature or
taste of its own, and refusing a purpose or request that nothing listed fits."""

import dataclasses

import pytest

from vilabot_warp.planner.plan import DELIVER, Plan, PlanRefusal


def _plan(planner, query, objects, **changes):
    """``planner.plan`` in a one-counter home, with ``changes`` to its settings for this call."""
    start = planner.config
    try:
        planner.config, planner._homes = dataclasses.replace(start, **changes), {}
        return planner.plan(query, objects, ("counter",))
    finally:
        planner.config, planner._homes = start, {}


def test_usual_colours_of_kinds():
    from vilabot_warp.planner.categories import usual_colours

    assert usual_colours("wok") == ("black",)              # a pan
    assert usual_colours("espresso_cup") == ("white",)     # crockery
    assert usual_colours("Bath Towels") == ("white",)      # WordNet's "white goods"
    assert usual_colours("headset") == ("black",)          # an earphone, an electro-acoustic transducer
    assert usual_colours("dustpan") == ()                  # comes in any colour
    assert usual_colours("zzqx_blorp") == ()


def test_usual_colours_agree_with_the_catalogue():
    """The table is general knowledge, checked on the catalogue's own usual colours: where both
    say something of a catalogue thing, they agree."""
    from vilabot_warp.planner.categories import usual_colours
    from vilabot_warp.planner.object_uses import OBJECT_COLOURS
    from vilabot_warp.scene.catalog import OBJECTS

    both = 0
    for thing in OBJECTS:
        usual, known = set(usual_colours(thing.name)), set(OBJECT_COLOURS.get(thing.name, ()))
        if usual and known:
            both += 1
            assert usual & known, thing.name
    assert both >= 10


def test_a_usual_colour_makes_likely_and_rules_nothing_out():
    from vilabot_warp.planner.attributes import usual_colour

    assert usual_colour("wok", ("black",)) == 1.0
    assert usual_colour("wok", ("red",)) == 0.0                  # a red wok is still a wok
    assert usual_colour("wok", ("red",), against=True) == -1.0
    assert usual_colour("wok", ("sweet",)) == 0.0                # not a colour
    assert usual_colour("dustpan", ("red",)) == 0.0


def test_a_white_cup_among_made_things(planner):
    home = ("teacup", "stapler", "kite", "lemon")
    assert _plan(planner, "Get me something white.", home) == Plan(DELIVER, "teacup")


def test_a_made_thing_or_a_fruit_is_not_cold(planner):
    home = ("stapler", "dustpan", "lemon", "kite")
    with pytest.raises(PlanRefusal) as refused:
        _plan(planner, "Get me something cold.", home)
    assert refused.value.reason == "absent"
    # Without the rule a guess is made; and a thing that is cold is still found.
    assert _plan(planner, "Get me something cold.", home, made_lacks=("taste",)).object == "lemon"
    assert _plan(planner, "Get me something cold.", ("stapler", "dustpan", "lemon", "popsicle")).object == "popsicle"


def test_a_cold_one_to_open_is_no_request_for_a_cold_thing(planner):
    # "A cold one" is a drink the speaker has in mind: the opener serves it, made or not.
    assert _plan(planner, "I want to open a cold one", ("can_opener", "kite", "pillowcase", "lemon")).object == "can_opener"


@pytest.mark.parametrize("warm", ["cardigan", "wool socks"])
def test_clothing_keeps_one_warm(planner, warm):
    assert _plan(planner, "Get me something warm.", (warm, "stapler", "lemon", "kite")).object == warm.replace(" ", "_")


def test_plain_bread_is_not_sweet(planner):
    home = ("bagel", "stapler", "kite", "lemon")
    with pytest.raises(PlanRefusal):
        _plan(planner, "Get me something sweet.", home)
    # A muffin is "a sweet quick bread" by its own definition, which is read first.
    assert _plan(planner, "Get me something sweet.", home + ("muffins",)).object == "muffins"


def test_a_kind_of_what_a_purpose_acts_on_does_not_serve_it(planner):
    query = "Bring me something I can use to cut the cake."
    home = ("cupcakes", "scissors", "kite")
    assert _plan(planner, query, home).object == "scissors"
    assert _plan(planner, query, home, acted_kind=False).object == "cupcakes"   # the rule decides


def test_acted_kinds():
    from vilabot_warp.planner.categories import acted_kinds

    assert acted_kinds(["loaf"]) == {"loaf", "bread"}
    assert acted_kinds(["food"]) == {"food"}       # its hypernym "solid" is no food: not taken
    assert acted_kinds(["tin"]) == {"tin"}         # a made thing is itself only


def test_a_purpose_answered_by_no_standout_name_is_refused(planner):
    query = "Bring me something I can use to hear the news on the radio."
    home = ("Tomato Soup", "torch", "highlighter", "plush_dog", "throat_lozenges", "hardcover_book")
    with pytest.raises(PlanRefusal) as refused:
        _plan(planner, query, home)
    assert refused.value.reason == "absent"
    # Without it (and without round 7's kind agreement, which also rules out a food for
    # a purpose no catalogue food serves), the soup, near most requests, would be brought.
    assert _plan(planner, query, home, purpose_min_standing=None, kind_agreement=False).object == "tomato_soup"
    with pytest.raises(PlanRefusal):
        _plan(planner, query, home, purpose_min_standing=None)
    # A thing made for it stands out, and is found.
    assert _plan(planner, query, home + ("portable_radio",)).object == "portable_radio"


def test_a_kind_meeting_the_stated_need_is_not_held_to_standing(planner):
    # "Something to wet my whistle" reads as a purpose; orange juice is a drink, which meets
    # the thirst the request states, so it serves however little its words stand out.
    query = "I need something to wet my whistle."
    home = ("orange_juice", "dental_floss", "blueberries", "lasagna", "microfiber_cloth", "desktop_computer")
    assert _plan(planner, query, home).object == "orange_juice"
    with pytest.raises(PlanRefusal):  # without the exemption, the standing check refuses it
        _plan(planner, query, home, stated_need_margin=-10.0)


def test_a_cup_may_be_as_hot_as_what_it_holds(planner):
    from vilabot_warp.planner.categories import holds_food

    assert holds_food("teacup") and holds_food("thermos") and not holds_food("stapler")
    # A teacup is not ruled out as a made thing with no temperature: it holds the hot tea.
    assert _plan(planner, "I want something hot to drink", ("teacup", "stapler", "kite", "lemon")).object == "teacup"


def test_a_thing_much_like_a_catalogue_thing_has_its_usual_colour(planner):
    # A plush dog is much like the catalogue's teddy bear, which is brown; the dictionary does
    # not know the name, and the made things' colours are unknown.
    home = ("plush_dog", "stapler", "kite", "dustpan")
    assert _plan(planner, "Get me something brown.", home).object == "plush_dog"
    assert _plan(planner, "Get me something brown.", home, anchor_colour_weight=0.0).object != "plush_dog"
