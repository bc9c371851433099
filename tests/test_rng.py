"""The one gate for seeds: as_generator accepts what it documents, refuses the rest with one message."""

import numpy as np
import pytest

from gbs_theory import InvalidInputError
from gbs_theory._rng import as_generator, check_generators, spawn


@pytest.mark.parametrize("seed", [0, 7, np.int64(7), 2**70, [1, 2], (3,), np.array([4, 5], dtype=np.uint32)],
                         ids=repr)
def test_seeds_give_numpys_stream(seed):
    expected = np.random.default_rng(seed if not isinstance(seed, tuple) else list(seed)).random(3)
    np.testing.assert_array_equal(as_generator(seed).random(3), expected)


def test_numpy_objects_are_used_as_is():
    g = np.random.default_rng(0)
    assert as_generator(g) is g
    seq, bits = np.random.SeedSequence(5), np.random.PCG64(5)
    np.testing.assert_array_equal(as_generator(seq).random(2), np.random.default_rng(np.random.SeedSequence(5))
                                  .random(2))
    assert as_generator(bits).bit_generator is bits
    assert isinstance(as_generator(None), np.random.Generator)


def test_spawned_streams_depend_on_seed_and_index_only():
    a, b = spawn(3, 2), spawn(3, 5)
    np.testing.assert_array_equal(a[1].random(4), b[1].random(4))
    assert not np.array_equal(spawn(3, 1)[0].random(4), spawn(4, 1)[0].random(4))


_RULE = ("must be None, a non-negative integer seed, a sequence of them, or a numpy.random SeedSequence, "
         "BitGenerator or Generator")
BAD = [
    ("string", "abc", "'abc'"),
    ("numeric-string", "1", "'1'"),
    ("float", 1.5, "1.5"),
    ("integral-float", 2.0, "2.0"),
    ("negative", -1, "-1"),
    ("bool", True, "True"),
    ("numpy-bool", np.bool_(False), "np.False_"),
    ("empty-list", [], "a list []"),
    ("negative-in-list", [1, -2], "a list [1, -2]"),
    ("bool-in-list", [True], "a list [True]"),
    ("nested-list", [[1, 2]], "a list [[1, 2]]"),
    ("float-array", np.array([1.0]), "a ndarray array([1.])"),
    ("dict", {}, "an object of type dict"),
]


@pytest.mark.parametrize("rng, shown", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_seeds_are_refused_naming_the_caller(rng, shown):
    with pytest.raises(InvalidInputError) as info:
        as_generator(rng, "some_function")
    assert str(info.value) == f"The 'rng' parameter of some_function {_RULE}; got {shown} instead."


def test_check_generators():
    gens = [np.random.default_rng(0), np.random.default_rng(1)]
    assert check_generators(gens, "f", 2) is gens
    with pytest.raises(InvalidInputError, match=r"^The 'rngs' parameter of f must hold one generator per row \(3\); "
                                                r"got 2 generators instead.$"):
        check_generators(gens, "f", 3)
    with pytest.raises(InvalidInputError, match="got an object of type int at index 1"):
        check_generators([gens[0], 5], "f")
