"""Homes whose names are not ours: the planner grounds them by meaning, refuses what nothing fits,
and says plainly what input it cannot use."""

import json

import pytest

from vilabot_warp.errors import UserError
from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan, PlanRefusal
from vilabot_warp.planner.vocabulary import canonical_name, home_vocabulary, singular, singular_words

OTHER_HOME_O = ("apple", "candy_bar", "remote_control", "scissors")
OTHER_HOME_R = ("counter", "couch")


@pytest.mark.parametrize("query, objects, receptacles, plan", [
    # The vocabulary from another home.
    ("Bring me an apple", OTHER_HOME_O, OTHER_HOME_R, Plan(DELIVER, "apple")),
    ("Put the scissors on the couch", OTHER_HOME_O, OTHER_HOME_R, Plan(RELOCATE, "scissors", "couch")),
    ("Bring me the remote", OTHER_HOME_O, OTHER_HOME_R, Plan(DELIVER, "remote_control")),  # a catalogue synonym
    ("Get me a chocolate bar", OTHER_HOME_O, OTHER_HOME_R, Plan(DELIVER, "candy_bar")),     # by meaning
    # Free text, plural names, and a receptacle the catalogue has never heard of.
    ("Move the coffee mug to the TV cabinet", ("Coffee Mug", "Paper Clips"), ("TV cabinet", "sideboard"),
     Plan(RELOCATE, "coffee_mug", "tv_cabinet")),
    ("Could you get me a paper clip?", ("Coffee Mug", "Paper Clips"), ("sideboard",), Plan(DELIVER, "paper_clips")),
    ("Leave the toy robot on the sideboard", ("toy_robot", "stapler"), ("sideboard", "ottoman"),
     Plan(RELOCATE, "toy_robot", "sideboard")),
    # The request's own word for a listed thing ("torch" for a flashlight).
    ("Grab me the torch", ("flashlight", "apple"), (), Plan(DELIVER, "flashlight")),
])
def test_unseen_names_are_grounded(planner, query, objects, receptacles, plan):
    assert planner.plan(query, objects, receptacles) == plan


def test_implicit_requests_land_on_the_listed_thing_that_fits(planner):
    # A need, with names the catalogue does not have.
    assert planner.plan("I'm thirsty", ("lemonade", "stapler", "flip_flops"), ()) == Plan(DELIVER, "lemonade")
    # An attribute (a colour) among catalogue fruit: not the fruit that shares a setting.
    assert planner.plan("Bring me the yellow fruit", ("apple", "banana", "orange", "mug"), ()).object == "banana"
    # A purpose: the thing that serves it, not the thing it mentions.
    assert planner.plan("I need something to cut the bread", ("bread", "knife", "mug"), ()).object == "knife"
    assert planner.plan("I need something to open this bottle", ("water_bottle", "bottle_opener", "book"),
                        ()).object == "bottle_opener"


@pytest.mark.parametrize("query, objects", [
    ("I have a headache", OTHER_HOME_O),
    ("I'm cold", ("stapler", "toy_robot", "skillet")),
    ("I'm thirsty", ("wok", "toy_train", "highlighter")),
    ("Bring me the laptop", OTHER_HOME_O),          # a catalogue thing this home does not list
    ("Bring me a giraffe", OTHER_HOME_O),           # nothing the robot knows
])
def test_refused_with_the_reason_when_nothing_listed_fits(planner, query, objects):
    with pytest.raises(PlanRefusal) as refused:
        planner.plan(query, objects, OTHER_HOME_R)
    assert refused.value.reason == "absent" and str(refused.value)


@pytest.mark.parametrize("query", ["给我一个苹果", "Tráeme una manzana, por favor", "Bring mir bitte einen Apfel",
                                   "Apporte-moi une pomme, s'il te plaît"])
def test_other_languages_are_refused_as_not_english(planner, query):
    with pytest.raises(PlanRefusal) as refused:
        planner.plan(query, OTHER_HOME_O, OTHER_HOME_R)
    assert refused.value.reason == "not_english" and "only English" in str(refused.value)


def test_a_foreign_word_in_an_english_request_is_fine(planner):
    assert planner.plan("Bring me the croissant", ("croissant", "mug"), ()) == Plan(DELIVER, "croissant")


@pytest.mark.parametrize("objects, receptacles, message", [
    ((), ("couch",), "lists no objects"),
    (("apple", "!!!"), ("couch",), "has no letter or digit"),
    (("apple",), ("  ...  ",), "has no letter or digit"),
])
def test_bad_vocabularies_are_one_clear_error(planner, objects, receptacles, message):
    with pytest.raises(UserError, match=message):
        planner.plan("Bring me an apple", objects, receptacles)


@pytest.mark.parametrize("argv, message", [
    (["--objects", "", "--receptacles", "couch"], "--objects is empty"),
    (["--objects", "apple,...", "--receptacles", "couch"], "has no letter or digit"),
    (["--objects", "apple", "--receptacles", "couch,-"], "has no letter or digit"),
])
def test_cli_bad_vocabularies_exit_2_one_line(capsys, argv, message):
    from vilabot_warp.cli import main

    assert main(["plan", "Bring me an apple", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err


def test_cli_plans_with_another_home_s_names(capsys):
    from vilabot_warp.cli import main

    argv = ["plan", "Bring me an apple", "--objects", ",".join(OTHER_HOME_O), "--receptacles", "counter,couch", "--json"]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["steps"] == ["Find apple", "Pick it", "Bring it to person", "Done"] and err == ""


def test_names_normalise():
    assert canonical_name("Coffee Mug") == "coffee_mug" and canonical_name("crème brûlée") == "creme_brulee"
    assert canonical_name(" -- ") == ""
    assert [singular(w) for w in ("knives", "boxes", "berries", "glasses", "scissors", "apples")] == \
        ["knife", "box", "berry", "glasses", "scissors", "apple"]
    assert singular_words("paper_clips") == "paper clip"
    assert home_vocabulary(["Apple", "apple", "TV cabinet"], ["Couch"]).objects == ("apple", "tv_cabinet")


def test_open_vocab_split_has_no_catalogue_names_and_is_committed(tmp_path):
    from vilabot_warp.planner.dataset_builder import default_dataset_dir
    from vilabot_warp.planner.open_vocab_dataset import build_open_split, load_open_split, write_open_splits
    from vilabot_warp.planner.plan import parse_plan, validate_plan
    from vilabot_warp.scene.catalog import OBJECT_BY_NAME, RECEPTACLE_BY_NAME

    records = load_open_split("test")
    assert len(records) >= 100 and {r["type"] for r in records} == {"structured", "abstract_noun", "unstructured",
                                                                   "implicit"}
    for r in records:
        names = r["home"]["objects"] + r["home"]["receptacles"]
        assert not {canonical_name(n) for n in names} & (set(OBJECT_BY_NAME) | set(RECEPTACLE_BY_NAME))
        validate_plan(parse_plan(r["steps"]), r["home"]["objects"], r["home"]["receptacles"])
    dev_names = {n for r in load_open_split("dev") for n in r["home"]["objects"]}
    assert not dev_names & {n for r in records for n in r["home"]["objects"]}  # tuned on dev only
    assert build_open_split("test") == records
    write_open_splits(tmp_path)
    for name in ("test_open_vocab.jsonl", "dev_open_vocab.jsonl"):
        assert (tmp_path / name).read_bytes() == (default_dataset_dir() / name).read_bytes(), name
