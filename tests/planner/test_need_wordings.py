"""The blind extra train wordings: every need has enough, none names a catalogue object, and
all of them reach the train split (and only it)."""

from vilabot_warp.planner.dataset_builder import NEEDS, train_non_tasks, train_wordings
from vilabot_warp.planner.lexicon import find_mentions, object_surfaces, plural, words
from vilabot_warp.planner.need_wordings_extra import EXTRA_TRAIN_NON_TASKS, EXTRA_TRAIN_WORDINGS
from vilabot_warp.scene.catalog import OBJECTS


def test_every_need_has_at_least_eight_train_wordings():
    assert set(EXTRA_TRAIN_WORDINGS) <= {n.name for n in NEEDS}
    for need in NEEDS:
        assert len(set(train_wordings(need))) >= 8, need.name


def test_extra_wordings_name_no_catalogue_object():
    table = object_surfaces()
    # Every name, synonym and plural, checked word for word too (the table is what the
    # planner's lexicon matches, so a hit here would make the query an explicit one).
    surfaces = {w for o in OBJECTS for s in (o.name, *o.synonyms) for w in (s.replace("_", " "),
                                                                             plural(s.replace("_", " ")))}
    assert ("sweets",) in table and "water" in surfaces  # the table knows synonyms
    for need, wordings in EXTRA_TRAIN_WORDINGS.items():
        for text in wordings:
            tokens = words(text)
            assert not find_mentions(tokens, table, {}), (need, text)
            padded = f" {' '.join(tokens)} "
            assert not [s for s in surfaces if f" {s} " in padded], (need, text)


def test_extra_wordings_and_non_tasks_are_in_the_train_split(train_records):
    phrases = {(r["need"], r["need_phrase"]) for r in train_records if r["type"] == "implicit"}
    for need in NEEDS:
        for text in train_wordings(need):
            assert (need.name, text) in phrases, (need.name, text)
    from vilabot_warp.planner.dataset_builder import load_non_tasks

    chat = [n["query"] for n in load_non_tasks("train")]
    assert chat == list(train_non_tasks()) and set(EXTRA_TRAIN_NON_TASKS) <= set(chat)
    assert len(EXTRA_TRAIN_NON_TASKS) >= 30


def test_no_train_wording_or_non_task_is_shared_with_test(train_records, test_records):
    test_needs = {" ".join(words(r["need_phrase"])) for r in test_records if r["type"] == "implicit"}
    assert test_needs
    assert not {" ".join(words(p)) for need in NEEDS for p in train_wordings(need)} & test_needs
    from vilabot_warp.planner.dataset_builder import load_non_tasks

    test_chat = {" ".join(words(n["query"])) for n in load_non_tasks("test")}
    assert test_chat and not {" ".join(words(q)) for q in train_non_tasks()} & test_chat
