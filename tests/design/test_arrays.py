"""The array catalogue: strength 2, names, sources and interaction tables.

Expected interaction tables are the published ones, typed from ../shared/docs/doe.md §4
(Taguchi's L8 triangular table and the standard L27 table).
"""

import itertools
from collections import Counter

import numpy as np
import pytest
from pyDOE3 import get_orthogonal_array

from shearer_doe.design import (
    array_info,
    check_strength2,
    get_array,
    interaction_table,
    list_arrays,
)
from shearer_doe.errors import InvalidParameterError

REQUIRED = [
    "L4(2^3)",
    "L8(2^7)",
    "L9(3^4)",
    "L12(2^11)",
    "L16(2^15)",
    "L16(4^5)",
    "L18(2^1 3^7)",
    "L25(5^6)",
    "L27(3^13)",
    "L32(2^31)",
    "L32(2^1 4^9)",
    "L36(2^11 3^12)",
    "L36(2^3 3^13)",
    "L50(2^1 5^11)",
    "L54(2^1 3^25)",
    "L64(2^63)",
    "L64(4^21)",
    "L81(3^40)",
    "L8(4^1 2^4)",
    "L16(4^1 2^12)",
    "L16(4^2 2^9)",
    "L16(4^3 2^6)",
    "L16(4^4 2^3)",
]


def _independent_strength2(array):
    """Counter-based check written without numpy tricks: balanced columns, balanced pairs."""
    rows = [tuple(int(v) for v in r) for r in array]
    n = len(rows)
    for j in range(array.shape[1]):
        counts = Counter(r[j] for r in rows)
        if len(set(counts.values())) != 1 or sorted(counts) != list(range(len(counts))):
            return False
    for i, j in itertools.combinations(range(array.shape[1]), 2):
        si, sj = len({r[i] for r in rows}), len({r[j] for r in rows})
        counts = Counter((r[i], r[j]) for r in rows)
        if len(counts) != si * sj or set(counts.values()) != {n // (si * sj)}:
            return False
    return True


def _levels_from_name(name):
    runs, spec = name[1:].split("(")
    levels = []
    for part in spec.rstrip(")").split():
        s, c = part.split("^")
        levels += [int(s)] * int(c)
    return int(runs), levels


def test_catalogue_has_every_required_array():
    assert set(REQUIRED) <= set(list_arrays())


@pytest.mark.parametrize("name", REQUIRED)
def test_every_array_has_strength_2_and_its_named_shape(name):
    array = get_array(name)
    runs, levels = _levels_from_name(name)
    assert array.shape == (runs, len(levels))
    assert [int(array[:, j].max()) + 1 for j in range(array.shape[1])] == levels
    assert array.min() == 0
    assert _independent_strength2(array)
    assert check_strength2(array) == ""


def test_no_duplicate_columns_in_any_array():
    for name in list_arrays():
        cols = {tuple(c) for c in get_array(name).T}
        assert len(cols) == get_array(name).shape[1], name


@pytest.mark.parametrize(
    ("ours", "pydoe"),
    [
        ("L4(2^3)", "L4(2^3)"),
        ("L8(2^7)", "L8(2^7)"),
        ("L9(3^4)", "L9(3^4)"),
        ("L16(2^15)", "L16(2^15)"),
        ("L16(4^5)", "L16(4^5)"),
        ("L32(2^31)", "L32(2^31)"),
        ("L27(3^13)", "L27(2^1 3^12)"),
        ("L36(2^11 3^12)", "L36(3^23)"),
    ],
)
def test_arrays_that_pydoe3_has_right_are_pydoe3s(ours, pydoe):
    np.testing.assert_array_equal(get_array(ours), np.asarray(get_orthogonal_array(pydoe)))


def test_pydoe3_l64_is_rejected_by_the_check_and_ours_is_a_full_regular_array():
    broken = np.asarray(get_orthogonal_array("L64(2^31)"))
    assert check_strength2(broken) != ""
    assert not _independent_strength2(broken)
    ours = get_array("L64(2^63)")
    assert len({tuple(r) for r in ours}) == 64  # no duplicate runs


def test_l18_split_equals_printed_standard_l18_first_columns():
    # Taguchi's printed L18(2^1 3^7), columns 1 and 2 (1-based levels)
    col1 = [1] * 9 + [2] * 9
    col2 = [1, 1, 1, 2, 2, 2, 3, 3, 3] * 2
    a = get_array("L18(2^1 3^7)") + 1
    assert a[:, 0].tolist() == col1
    assert a[:, 1].tolist() == col2


def test_get_array_unknown_name_lists_the_catalogue():
    with pytest.raises(InvalidParameterError, match=r"L9\(3\^4\)"):
        get_array("L9")


def test_get_array_returns_a_copy():
    a = get_array("L4(2^3)")
    a[0, 0] = 7
    assert get_array("L4(2^3)")[0, 0] == 0


# Published L8 triangular table, doe.md §4: row i lists i x j for j = i+1..7.
L8_TRIANGLE = {
    1: [3, 2, 5, 4, 7, 6],
    2: [1, 6, 7, 4, 5],
    3: [7, 6, 5, 4],
    4: [1, 2, 3],
    5: [3, 2],
    6: [1],
}


def test_l8_interaction_table_equals_the_published_triangular_table():
    table = interaction_table("L8(2^7)")
    for i, row in L8_TRIANGLE.items():
        for j, k in zip(range(i + 1, 8), row, strict=False):
            assert table[(i, j)] == (k,)


# Published standard L27 interaction table, doe.md §4.
L27_TABLE = {
    1: "(3,4) (2,4) (2,3) (6,7) (5,7) (5,6) (9,10) (8,10) (8,9) (12,13) (11,13) (11,12)",
    2: "(1,4) (1,3) (8,11) (9,12) (10,13) (5,11) (6,12) (7,13) (5,8) (6,9) (7,10)",
    3: "(1,2) (9,13) (10,11) (8,12) (7,12) (5,13) (6,11) (6,10) (7,8) (5,9)",
    4: "(10,12) (8,13) (9,11) (6,13) (7,11) (5,12) (7,9) (5,10) (6,8)",
    5: "(1,7) (1,6) (2,11) (3,13) (4,12) (2,8) (4,10) (3,9)",
    6: "(1,5) (4,13) (2,12) (3,11) (3,10) (2,9) (4,8)",
    7: "(3,12) (4,11) (2,13) (4,9) (3,8) (2,10)",
    8: "(1,10) (1,9) (2,5) (3,7) (4,6)",
    9: "(1,8) (4,7) (2,6) (3,5)",
    10: "(3,6) (4,5) (2,7)",
    11: "(1,13) (1,12)",
    12: "(1,11)",
}


def test_l27_interaction_table_equals_the_published_table():
    table = interaction_table("L27(3^13)")
    for i, text in L27_TABLE.items():
        cells = [tuple(sorted(int(x) for x in c.strip("()").split(","))) for c in text.split()]
        for j, cell in zip(range(i + 1, 14), cells, strict=False):
            assert table[(i, j)] == cell, (i, j)


def test_two_level_regular_arrays_obey_xor_rule():
    for name in ("L16(2^15)", "L32(2^31)", "L64(2^63)"):
        table = interaction_table(name)
        for (i, j), cols in table.items():
            assert cols == (i ^ j,), (name, i, j)


def test_l16_4_5_any_pair_determines_the_other_three_columns():
    table = interaction_table("L16(4^5)")
    for (i, j), cols in table.items():
        assert set(cols) == set(range(1, 6)) - {i, j}


def test_non_regular_arrays_have_no_interaction_columns():
    for name in ("L12(2^11)", "L36(2^11 3^12)"):
        assert all(v == () for v in interaction_table(name).values())
        assert not array_info(name).regular
    assert array_info("L27(3^13)").regular


def test_l18_col1_col2_interaction_is_orthogonal_to_other_columns():
    # doe.md §4: the 6-level cell (col1, col2) is balanced against columns 3-8
    a = get_array("L18(2^1 3^7)")
    cell = a[:, 0] * 3 + a[:, 1]
    for k in range(2, 8):
        assert len(Counter(zip(cell, a[:, k], strict=False))) == 18
