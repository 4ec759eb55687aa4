"""Issue 14, third round: what a dictionary says a listed name is (WordNet definitions shipped in
``planner/wordnet_nouns.tsv.gz``), and the rules that use it."""

import gzip

import pytest

from vilabot_warp.planner import glosses
from vilabot_warp.planner.analysis import analyse, purpose_objects
from vilabot_warp.planner.attributes import gloss_attributes, names_attribute
from vilabot_warp.planner.lexicon import object_surfaces, receptacle_surfaces
from vilabot_warp.planner.plan import DELIVER, Plan, PlanRefusal


def test_lookup_takes_the_holdable_sense_the_singular_and_a_sound_head():
    assert "yellow" in glosses.lookup("lemon")[1]
    assert glosses.lookup("kiwi")[3] == "food"             # the fruit, not the bird or the person
    assert glosses.lookup("muffins")[0] == "muffin"        # the dictionary keeps the singular
    assert glosses.lookup("jelly_beans")[0] == "jelly bean"
    assert glosses.lookup("Fleece Blanket")[0] == "blanket"  # a longer name by its last word
    # ... but not a last word whose first sense is no thing one holds ("dog" is an animal first).
    assert glosses.lookup("plush_dog") is None
    assert glosses.lookup("zzqx_blorp") is None
    assert glosses.description("iced_tea").startswith("iced tea: ")


def test_made_things_come_in_any_colour():
    assert glosses.made_thing("dustpan") and glosses.made_thing("rain_boots")
    assert not glosses.made_thing("lemon") and not glosses.made_thing("zzqx_blorp")


def test_definitions_state_attributes():
    assert gloss_attributes("lemon: yellow oval fruit with juicy acidic flesh") == ["yellow", "sour"]
    assert gloss_attributes("pretzel: glazed and salted cracker") == ["salty"]
    assert "blue" in gloss_attributes("blueberry: sweet edible dark-blue berries")
    assert gloss_attributes("yellow umbrella: a canopy") == []   # the name part is not read here
    # The name's own words decide first; the gloss speaks only where they say nothing.
    assert names_attribute("lemon", ("yellow",), "lemon: yellow oval fruit", 1.0) == 1.0
    assert names_attribute("lemon", ("blue",), "lemon: yellow oval fruit", 0.5) == -0.5
    assert names_attribute("black_lemon", ("yellow",), "lemon: yellow oval fruit", 1.0) == -1.0
    assert names_attribute("lemon", ("yellow",), "lemon: yellow oval fruit", 0.0) == 0.0


def test_build_reads_a_wordnet_folder(tmp_path):
    """A two-synset WordNet in its own format: the artifact sense is taken over the animal one,
    hypernyms are followed, the row round-trips through the shipped format."""
    header = "  1 This is a licence line\n"
    lines = ["00000001 03 n 01 entity 0 000 | that which is perceived",
             "00000002 06 n 01 gadget 0 001 @ 00000001 n 0000 | a small tool; \"an example\"",
             "00000003 05 n 01 gadget 0 000 | a small animal"]
    (tmp_path / "data.noun").write_text(header + "".join(f"{line}\n" for line in lines), encoding="latin-1")
    (tmp_path / "index.noun").write_text(f"{header}gadget n 2 1 @ 2 0 00000003 00000002  \n", encoding="latin-1")
    rows = glosses.build(tmp_path)
    assert rows == [("gadget", "a small tool", "entity", "0", "artifact", "entity")]
    out = tmp_path / "nouns.tsv.gz"
    glosses.write(rows, out)
    with gzip.open(out, "rt") as f:
        assert f.read() == "gadget\ta small tool\tentity\t0\tartifact\tentity\n"


def _purpose(query):
    a = analyse(query, object_surfaces(), receptacle_surfaces({}))
    return purpose_objects(a.tokens, a.clause_of)


def test_what_a_purpose_acts_on():
    assert {"tin", "beans"} <= _purpose("Bring me something I can use to open this tin of beans.")
    assert _purpose("I need something to hear the news on the radio") == {"news"}  # the radio serves it
    assert "punch" not in _purpose("get me something to punch holes in this paper")  # the verb
    assert _purpose("Bring me an apple") == set()


@pytest.mark.parametrize("query, objects, answer", [
    # A purpose's object is not what serves it (the jelly beans are no tin opener) ...
    ("Bring me something I can use to open this tin of beans.", ("jelly_beans", "can_opener", "stapler"),
     "can_opener"),
    # ... but a name that only shares a modifier with it may be (a bread knife cuts bread).
    ("I need something to slice the bread", ("bread_knife", "jelly_beans", "stapler"), "bread_knife"),
    # Attributes the dictionary states.
    ("Get me something sour.", ("lemon", "stapler", "dustpan", "croissant"), "lemon"),
    ("Could you bring me something salty?", ("pretzels", "jelly_beans", "stapler"), "pretzels"),
    # A colour no listed thing is known to have: a made thing may have it, a yellow fruit does not.
    ("Get me something red.", ("lemon", "banana", "dustpan"), "dustpan"),
])
def test_the_dictionary_grounds_unknown_names(planner, query, objects, answer):
    assert planner.plan(query, objects, ("counter",)) == Plan(DELIVER, answer)


def test_a_colour_nothing_listed_can_have_is_refused(planner):
    # Fruit whose colours are known, and no made thing: nothing here is blue.
    with pytest.raises(PlanRefusal) as refused:
        planner.plan("Get me something blue.", ("lemon", "banana"), ("counter",))
    assert refused.value.reason == "absent"


def test_a_household_sense_before_a_substance(planner):
    # "lime" is the green fruit in a home, not calcium oxide (whose gloss would say white).
    assert glosses.lookup("lime")[3] == "food"
    assert planner.plan("Get me something green", ("strawberries", "lime", "lemonade", "stapler"),
                        ("table",)) == Plan(DELIVER, "lime")
