"""Array selection and column assignment: the cases named in doe.md §3.7 and issue #2."""

import numpy as np
import pytest

from shearer_doe.design import ExperimentSpec, Factor, get_array, select_array
from shearer_doe.design.selection import assign
from shearer_doe.errors import DesignError


def _spec(levels, **kw):
    factors = tuple(Factor(f"f{k}", tuple(range(1, m + 1))) for k, m in enumerate(levels))
    return ExperimentSpec("t", factors, **kw)


def test_four_three_level_factors_get_l9():
    assert select_array(_spec([3, 3, 3, 3])).array_name == "L9(3^4)"


def test_seven_two_level_factors_get_l8():
    a = select_array(_spec([2] * 7))
    assert a.array_name == "L8(2^7)"
    assert a.error_df == 0
    assert "saturated" in a.reason


def test_four_four_level_factors_with_error_df_get_l16_4_5():
    a = select_array(_spec([4] * 4, min_error_df=3))
    assert a.array_name == "L16(4^5)"
    assert a.error_df == 3
    assert [c.role for c in a.columns].count("error") == 1


def test_one_two_level_and_seven_three_level_factors_get_l18():
    a = select_array(_spec([2] + [3] * 7))
    assert a.array_name == "L18(2^1 3^7)"
    assert a.error_df == 17 - 1 - 14


def test_l8_interactions_land_on_the_triangular_table_columns():
    spec = ExperimentSpec(
        "t", tuple(Factor(n, (1, 2)) for n in "ABCD"), interactions=(("A", "B"), ("A", "C"))
    )
    a = select_array(spec)
    assert a.array_name == "L8(2^7)"
    col = {c.name: c.array_columns for c in a.columns}
    # A, B on 1, 2 -> A*B on 3; C on 4 -> A*C on 5 (L8 triangular table)
    assert col["A"] == (1,) and col["B"] == (2,) and col["A*B"] == (3,)
    assert col["C"] == (4,) and col["A*C"] == (5,)


def test_three_level_interaction_takes_two_columns_of_l27():
    spec = ExperimentSpec(
        "t",
        tuple(Factor(n, (1, 2, 3)) for n in "ABCD"),
        interactions=(("A", "B"),),
        min_error_df=1,
    )
    a = select_array(spec)
    assert a.array_name == "L27(3^13)"
    assert [c.array_columns[0] for c in a.columns if c.name == "A*B"] == [3, 4]


def test_four_level_factor_with_two_level_factors_gets_a_merged_array():
    a = select_array(_spec([4, 2, 2, 2]))
    assert a.array_name == "L8(4^1 2^4)"


def test_dummy_level_for_a_three_level_factor_in_a_four_level_array():
    spec = _spec([4, 4, 4, 3], min_error_df=3)
    a = select_array(spec)
    assert a.array_name == "L16(4^5)"
    col = a.factor_column("f3")
    assert col.level_map == (0, 1, 2, 0)
    assert "dummy" in col.note


def test_named_array_that_does_not_fit_fails_clearly():
    with pytest.raises(DesignError, match=r"do not fit array L9\(3\^4\)"):
        select_array(_spec([4, 4], array="L9(3^4)"))


def test_named_array_with_too_few_error_df_fails_clearly():
    with pytest.raises(DesignError, match="min_error_df"):
        select_array(_spec([3] * 4, array="L9(3^4)", min_error_df=1))


def test_no_array_fits_gives_advice():
    with pytest.raises(DesignError, match="full"):
        select_array(_spec([23, 23, 23]))


def test_full_factorial():
    a = select_array(_spec([3, 2], array="full"))
    assert a.array_name == "full" and a.runs == 6


def test_assign_returns_none_when_it_cannot_fit():
    assert assign(_spec([3] * 5), "L9(3^4)") is None


def test_manual_column_is_honoured():
    factors = (Factor("A", (1, 2, 3), column=4), Factor("B", (1, 2, 3)))
    a = select_array(ExperimentSpec("t", factors, array="L9(3^4)"))
    assert a.factor_column("A").array_columns == (4,)


def test_interacting_pairs_are_orthogonal_to_other_factors_in_chosen_array():
    spec = ExperimentSpec(
        "t", tuple(Factor(n, (1, 2)) for n in "ABCDE"), interactions=(("A", "B"), ("C", "D"))
    )
    a = select_array(spec)
    arr = get_array(a.array_name)
    ab = next(c.array_columns[0] - 1 for c in a.columns if c.name == "A*B")
    # the interaction column is the XOR of the two factor columns (an independent check)
    ca, cb = (a.factor_column(n).array_columns[0] - 1 for n in "AB")
    np.testing.assert_array_equal(arr[:, ab], arr[:, ca] ^ arr[:, cb])
