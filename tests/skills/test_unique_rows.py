"""``unique_rows`` against numpy's row-wise unique: the same rows, order and first indices."""

import numpy as np
import pytest

from vilabot_warp.skills.classical.observation import unique_rows


@pytest.mark.parametrize("seed", range(8))
def test_unique_rows_equals_numpys_row_wise_unique(seed):
    rng = np.random.default_rng(seed)
    for k in (1, 2, 3):
        for scale in (3, 400, 6000):
            rows = rng.integers(-scale, scale, (int(rng.integers(1, 3000)), k))
            np.testing.assert_array_equal(unique_rows(rows), np.unique(rows, axis=0))
            got, got_first = unique_rows(rows, return_index=True)
            want, want_first = np.unique(rows, axis=0, return_index=True)
            np.testing.assert_array_equal(got, want)
            np.testing.assert_array_equal(got_first, want_first)


def test_unique_rows_of_ranges_too_wide_for_one_key_and_of_nothing():
    wide = np.array([[-(2**40), 5, 2**40], [2**40, -5, 0], [-(2**40), 5, 2**40]], np.int64)
    np.testing.assert_array_equal(unique_rows(wide), np.unique(wide, axis=0))
    empty = np.zeros((0, 2), np.int64)
    assert unique_rows(empty).shape == (0, 2)
