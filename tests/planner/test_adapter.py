"""Round 10 (issue 14): the low-rank adapter on the MiniLM embeddings and its training. The
planner does not use it (it lost DEV figures and gained none on the blind sets: ``adapter``'s
docstring); these check that the attempt stays reproducible and its file format safe."""

import numpy as np
import pytest

from vilabot_warp.planner.adapter import Adapter, AdapterError, load_adapter


def _adapter(rank=4, seed=0):
    rng = np.random.default_rng(seed)
    return Adapter(rng.normal(size=(384, rank)).astype(np.float32), rng.normal(size=(384, rank)).astype(np.float32))


def test_adapter_round_trips(tmp_path):
    adapter = _adapter()
    loaded = load_adapter(adapter.save(tmp_path / "sub" / "adapter.npy"))
    assert loaded.rank == 4
    np.testing.assert_array_equal(loaded.u, adapter.u)
    np.testing.assert_array_equal(loaded.v, adapter.v)
    x = np.random.default_rng(1).normal(size=(3, 384)).astype(np.float32)
    np.testing.assert_allclose(loaded(x), adapter(x))


def test_adapted_vectors_are_unit_norm_and_zero_factors_are_identity():
    x = np.random.default_rng(2).normal(size=(5, 384)).astype(np.float32)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(_adapter()(x), axis=1), 1.0, rtol=1e-5)
    identity = Adapter(np.zeros((384, 2), np.float32), np.zeros((384, 2), np.float32))
    np.testing.assert_allclose(identity(x), x, atol=1e-6)


def test_missing_adapter_file_is_none(tmp_path):
    assert load_adapter(tmp_path / "absent.npy") is None


@pytest.mark.parametrize("array", [np.zeros((384, 4)), np.zeros((2, 100, 4)), np.zeros((3, 384, 4)),
                                   np.zeros((2, 384, 4), dtype=np.int32)])
def test_adapter_file_of_wrong_shape_or_type_is_a_clear_error(tmp_path, array):
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(AdapterError, match="not a planner adapter"):
        load_adapter(path)


def test_adapter_file_that_is_no_npy_or_not_finite_is_a_clear_error(tmp_path):
    garbage = tmp_path / "garbage.npy"
    garbage.write_text("not numpy")
    with pytest.raises(AdapterError, match="not a planner adapter"):
        load_adapter(garbage)
    bad = np.zeros((2, 384, 4), np.float32)
    bad[0, 0, 0] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    with pytest.raises(AdapterError, match="non-finite"):
        load_adapter(tmp_path / "nan.npy")


def test_training_is_deterministic_and_lowers_the_loss(planner, tmp_path):
    from vilabot_warp.planner.train_adapter import train

    kwargs = {"seed": 3, "rank": 4, "steps": 5, "negatives": 20, "wordnet_pairs": 10, "kinds_per_thing": 2,
              "planner": planner}
    first, summary = train(**kwargs)
    second, _ = train(**kwargs)
    np.testing.assert_array_equal(first.u, second.u)
    np.testing.assert_array_equal(first.v, second.v)
    assert summary["loss_after"] < summary["loss_before"]
    assert summary["kinds"] > 0 and summary["pairs"] > 433
    np.testing.assert_array_equal(load_adapter(first.save(tmp_path / "a.npy")).u, first.u)


def test_training_pairs_come_from_the_train_split_and_the_catalogue(planner, train_records):
    from vilabot_warp.planner.object_uses import use_phrases
    from vilabot_warp.planner.train_adapter import training_pairs

    vectors, positives = training_pairs(train_records, planner)
    implicit = [r for r in train_records if r["type"] == "implicit"]
    assert len(vectors) == len(positives) == len(implicit) + len(use_phrases())
    assert positives[: len(implicit)] == [tuple(r["objects"]) for r in implicit]
    names = set(planner.object_names)
    assert all(set(p) <= names for p in positives)
