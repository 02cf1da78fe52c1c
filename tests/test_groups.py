"""rotation_group and reduce (quatkit.groups).

References: SciPy's Rotation.create_group and Rotation.reduce, the polyhedra whose
symmetries the groups are (their vertices, rotated by SciPy's matrices), and a
pure-NumPy reduction over the whole (l, r) grid (reference.multiply, np.argmax).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
from conftest import LARGE, assert_close, quats, to_matrix_np, unit_quats
from reference import multiply, normalize

NAMES = ["I", "O", "T"] + [f"C{n}" for n in range(1, 13)] + [f"D{n}" for n in range(1, 13)]
SIZES = dict(zip(NAMES, [60, 24, 12] + list(range(1, 13)) + [2 * n for n in range(1, 13)]))
AXES = ("X", "Y", "Z")


def same_rotation(p, q, atol=1e-12):
    """Whether p = ±q, element by element."""
    p, q = np.asarray(p, np.float64), np.asarray(q, np.float64)
    return np.minimum(np.abs(p - q).max(axis=-1), np.abs(p + q).max(axis=-1)) < atol


def contains(group, q, atol=1e-12):
    """Whether each q (..., 4) is an element of ``group`` (k, 4), up to sign."""
    return same_rotation(np.asarray(q)[..., None, :], group, atol).any(axis=-1)


# ------------------------------------------------------------- rotation_group


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("name", NAMES)
def test_rotation_group_is_scipys_group_in_its_order_and_signs(name, axis):
    expected = Rotation.create_group(name, axis).as_quat(canonical=False)
    np.testing.assert_allclose(qk.rotation_group(name, axis), expected, rtol=0, atol=4e-16)


@pytest.mark.parametrize("name", NAMES)
def test_rotation_group_has_its_size_unit_elements_and_no_duplicates(name):
    g = qk.rotation_group(name)
    assert g.shape == (SIZES[name], 4) and g.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(g, axis=-1), 1.0, rtol=0, atol=1e-15)
    pairs = same_rotation(g[:, None], g[None, :], 1e-6)
    assert (pairs == np.eye(len(g), dtype=bool)).all()
    assert contains(g, [0.0, 0.0, 0.0, 1.0])  # the identity is an element (the first of C<n>, D<n>)
    if name[0] in "CD":
        np.testing.assert_array_equal(g[0], [0.0, 0.0, 0.0, 1.0])


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("name", NAMES)
def test_rotation_group_is_closed_under_products_and_inverses(name, axis):
    g = qk.rotation_group(name, axis)
    assert contains(g, multiply(g[:, None], g[None, :])).all()
    assert contains(g, g * [-1.0, -1.0, -1.0, 1.0]).all()


def _invariant(points, group):
    """Whether every element of ``group`` maps the point set onto itself."""
    for m in to_matrix_np(group):
        moved = points @ m.T
        if not (np.abs(moved[:, None] - points[None]).max(axis=-1).min(axis=-1) < 1e-12).all():
            return False
    return True


def test_polyhedral_groups_fix_their_polyhedra():
    phi = (1 + np.sqrt(5)) / 2
    rectangle = np.array([[0, s, t * phi] for s in (-1, 1) for t in (-1, 1)], float)
    icosahedron = np.concatenate([np.roll(rectangle, i, axis=1) for i in range(3)])
    octahedron = np.concatenate([np.eye(3), -np.eye(3)])
    tetrahedron = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    assert _invariant(icosahedron, qk.rotation_group("I"))
    assert _invariant(octahedron, qk.rotation_group("O"))
    assert _invariant(tetrahedron, qk.rotation_group("T"))
    assert not _invariant(tetrahedron, qk.rotation_group("O"))  # O is T's double


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("n", [1, 2, 5, 12])
def test_cyclic_and_dihedral_groups_fix_their_pyramid_and_prism(n, axis):
    main = "XYZ".index(axis)
    theta = 2 * np.pi * np.arange(n) / n
    ring = np.roll(np.stack([np.zeros(n), np.cos(theta), np.sin(theta)], axis=-1), main, axis=1)
    apex = np.roll([1.0, 0.0, 0.0], main)
    up = np.roll([1.0, 0.0, 0.0], main)
    assert _invariant(np.concatenate([ring, [apex]]), qk.rotation_group(f"C{n}", axis))
    assert _invariant(np.concatenate([ring + up, ring - up]), qk.rotation_group(f"D{n}", axis))


def test_rotation_group_axis_may_be_lower_case_and_dtype_float32():
    np.testing.assert_array_equal(qk.rotation_group("D5", "y"), qk.rotation_group("D5", "Y"))
    np.testing.assert_array_equal(qk.rotation_group("I", "x"), qk.rotation_group("I"))
    g = qk.rotation_group("O", dtype=np.float32)
    assert g.dtype == np.float32
    np.testing.assert_array_equal(g, qk.rotation_group("O").astype(np.float32))
    assert qk.rotation_group("C1000").shape == (1000, 4)
    np.testing.assert_array_equal(qk.rotation_group("C007"), qk.rotation_group("C7"))


@pytest.mark.parametrize("group", [-1, None, True, 3.0, np.array(["C3"]), b"C3"])
def test_rotation_group_refuses_a_group_that_is_no_string(group):
    message = "rotation_group: `group` must be a string ('I', 'O', 'T', 'Dn', 'Cn'), got " + repr(group)
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.rotation_group(group)


@pytest.mark.parametrize("group", ["Q", "", " ", "c4", "d2", "i", "CA", "C ", "C1.5", "C-2", "C+2", "D", "I2", "C٣"])
def test_rotation_group_refuses_an_unknown_name(group):
    message = f"rotation_group: `group` must be one of 'I', 'O', 'T', 'Dn', 'Cn', n a positive integer, got {group!r}"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.rotation_group(group)


@pytest.mark.parametrize("group", ["C0", "D0", "D00"])
def test_rotation_group_refuses_order_zero(group):
    message = f"rotation_group: `group` must have n >= 1 in 'Cn' or 'Dn' (Group order must be positive), got {group!r}"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.rotation_group(group)


@pytest.mark.parametrize("axis", ["W", "A", "b", "", "XY", 0, 2, None, False])
@pytest.mark.parametrize("group", ["C3", "I"])
def test_rotation_group_refuses_an_unknown_axis(group, axis):
    message = f"rotation_group: `axis` must be one of 'X', 'Y', 'Z' (or lower case), got {axis!r}"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.rotation_group(group, axis)


def test_rotation_group_refuses_other_dtypes():
    with pytest.raises(TypeError, match="^rotation_group: `dtype`"):
        qk.rotation_group("T", dtype=np.int64)


# ----------------------------------------------------------------------- reduce


def reduce_reference(q, left, right):
    """The reduction over the whole grid: |w| of l ⊗ q ⊗ r for every (l, r), normalized
    groups, np.argmax over (l, r) flattened l major."""
    q = np.asarray(q, np.float64)
    left, right = normalize(np.asarray(left, np.float64)), normalize(np.asarray(right, np.float64))
    products = multiply(multiply(left[:, None, None], q[None, None]), right[None, :, None])  # (L, R, N, 4)
    scores = np.abs(products[..., 3]).reshape(len(left) * len(right), -1)
    best = np.argmax(scores, axis=0)
    i, j = best // len(right), best % len(right)
    return multiply(multiply(left[i], q), right[j]), i, j


def grid_scores(q, left, right):
    """|w| of the normalized l ⊗ q ⊗ r, (N, L, R), and whether each q's best pair is
    clear of the others by more than rounding. Re(l ⊗ q ⊗ r) = Re(r ⊗ l ⊗ q): pairs of
    the same r ⊗ l tie exactly, as they do whenever both sides are groups; rounding then
    picks one (in SciPy as here), so only the clear rows have one right answer."""
    q = normalize(np.asarray(q, np.float64).reshape(-1, 4))
    left, right = normalize(np.asarray(left, np.float64)), normalize(np.asarray(right, np.float64))
    products = multiply(multiply(left[None, :, None], q[:, None, None]), right[None, None, :])
    scores = np.abs(products[..., 3])
    top = np.sort(scores.reshape(len(q), -1), axis=-1)
    return scores, top[:, -1] - (top[:, -2] if top.shape[1] > 1 else 0.0) > 1e-9


def assert_chosen_pairs_are_best(q, left, right, i, j):
    """The pairs (i, j) reach the largest score, and each is the first pair (l major)
    whose score is that largest within rounding: exact ties go to the first pair. Where
    the best pair is clear of the others (grid_scores), it is the one np.argmax picks."""
    scores, clear = grid_scores(q, left, right)
    i, j = np.ravel(i), np.ravel(j)
    flat = scores.reshape(len(scores), -1)
    assert_close(flat[np.arange(len(flat)), i * scores.shape[2] + j], flat.max(axis=-1))
    first = np.argmax(flat >= flat.max(axis=-1, keepdims=True) - 1e-9, axis=-1)
    np.testing.assert_array_equal(i * scores.shape[2] + j, first)
    np.testing.assert_array_equal(first[clear], np.argmax(flat, axis=-1)[clear])
    return clear


GROUPS = ["O", "D3", "I", "C5", "random"]


def group_named(name, rng, dtype):
    return (unit_quats(rng, 7) if name == "random" else qk.rotation_group(name)).astype(dtype)


@pytest.mark.parametrize("sides", ["left", "right", "both"])
@pytest.mark.parametrize("name", GROUPS)
def test_reduce_matches_scipy(name, sides, rng):
    g = group_named(name, rng, np.float64)
    h = qk.rotation_group("T") if sides == "both" else None
    left, right = (g, h) if sides == "both" else (g, None) if sides == "left" else (None, g)
    p = Rotation.random(200, rng=rng)
    q = p.as_quat(canonical=False)
    expected, i, j = p.reduce(
        None if left is None else Rotation.from_quat(left),
        None if right is None else Rotation.from_quat(right),
        return_indices=True,
    )
    got, gi, gj = qk.reduce(q, left, right, return_indices=True)
    assert (gi is None) == (i is None) and (gj is None) == (j is None)
    gi_, gj_ = (np.zeros(len(q), np.intp) if k is None else k for k in (gi, gj))
    i_, j_ = (np.zeros(len(q), np.intp) if k is None else k for k in (i, j))
    clear = assert_chosen_pairs_are_best(q, _or_identity(left), _or_identity(right), gi_, gj_)
    assert clear.all() if sides != "both" else True
    # Where the best pair is clear, SciPy's pair and product, sign included (the product as it comes).
    np.testing.assert_array_equal(gi_[clear], i_[clear])
    np.testing.assert_array_equal(gj_[clear], j_[clear])
    assert_close(got[clear], expected.as_quat(canonical=False)[clear])
    # Elsewhere a product of the same (smallest) angle.
    assert_close(qk.angular_distance(qk.identity(), got), expected.magnitude())
    assert all(k.dtype == np.intp for k in (gi, gj) if k is not None)
    np.testing.assert_array_equal(qk.reduce(q, left, right), got)


def _or_identity(group):
    return np.array([[0.0, 0.0, 0.0, 1.0]]) if group is None else group


@pytest.mark.parametrize("name", GROUPS)
def test_reduce_matches_the_whole_grid_in_both_dtypes(name, rng, dtype):
    left = group_named(name, rng, dtype)
    right = qk.rotation_group("O", dtype=dtype)
    q = quats(rng, (50, 3)).astype(dtype)
    got, i, j = qk.reduce(q, left, right, return_indices=True)
    assert got.dtype == dtype and got.shape == (50, 3, 4) and i.shape == j.shape == (50, 3)
    # The product of the chosen pair, a pair of the smallest angle, and where that pair is
    # clear of the others (float64: float32 rounding may reorder pairs within ~1e-7),
    # np.argmax's.
    chosen = multiply(multiply(normalize(left[i]), q), normalize(right[j]))
    assert_close(got, chosen, dtype, scale=4)
    if dtype == np.float64:
        assert_chosen_pairs_are_best(q, left, right, i, j)
    else:
        scores, _ = grid_scores(q, left, right)
        rows = np.arange(len(scores))
        assert_close(scores[rows, i.ravel(), j.ravel()], scores.max(axis=(1, 2)), dtype, scale=4)


def test_reduce_maps_a_group_onto_the_identity():
    for name in ("I", "O", "D7", "C9"):
        g = qk.rotation_group(name)
        got, i, _ = qk.reduce(g, g, return_indices=True)
        assert same_rotation(got, [0.0, 0.0, 0.0, 1.0], 1e-15).all()
        assert same_rotation(multiply(g[i], g), [0.0, 0.0, 0.0, 1.0], 1e-15).all()


def test_reduce_without_groups_is_the_identity_product_and_gives_no_indices(rng):
    q = quats(rng, 5)
    got, i, j = qk.reduce(q, return_indices=True)
    assert i is None and j is None
    np.testing.assert_array_equal(got, q)
    np.testing.assert_array_equal(qk.reduce(q), q)


def test_reduce_breaks_ties_by_the_first_index(rng):
    # Exact ties: the same rotation several times (both signs) scores the same bits.
    e, minus_e, x = [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, -1.0], [1.0, 0.0, 0.0, 0.0]
    q = unit_quats(rng, 6)
    got, i, j = qk.reduce(q, [e, minus_e, e], [minus_e, e], return_indices=True)
    assert (i == 0).all() and (j == 0).all()
    np.testing.assert_array_equal(got, -q)  # e ⊗ q ⊗ (−e): the product as it comes
    _, i, j = qk.reduce(e, [x, e, minus_e], [e, e], return_indices=True)  # the first l, then the first r
    assert (int(i), int(j)) == (1, 0)
    _, i, j = qk.reduce(e, [x, x], [e, x, e], return_indices=True)  # x ⊗ e ⊗ x = −1
    assert (int(i), int(j)) == (0, 1)


def test_reduce_keeps_the_norm_of_q_and_normalizes_the_groups(rng):
    g = unit_quats(rng, 9)  # no ties (a group on each side would have them)
    q = quats(rng, 40)
    got, i, j = qk.reduce(q, g, g, return_indices=True)
    unit, ui, uj = qk.reduce(q / np.linalg.norm(q, axis=-1, keepdims=True), g, g, return_indices=True)
    np.testing.assert_array_equal(i, ui)
    np.testing.assert_array_equal(j, uj)
    assert_close(got, unit * np.linalg.norm(q, axis=-1, keepdims=True))
    scaled, si, sj = qk.reduce(q, 3.0 * g, -0.5 * g, return_indices=True)
    np.testing.assert_array_equal(si, i)
    assert_close(scaled, -got)


def test_reduce_broadcasts_q_against_one_pair_of_groups(rng):
    q = unit_quats(rng, (4, 3))
    g = qk.rotation_group("D4")
    got, i, j = qk.reduce(q[:, None], g, g, return_indices=True)
    assert got.shape == (4, 1, 3, 4) and i.shape == j.shape == (4, 1, 3)
    np.testing.assert_array_equal(got[:, 0], qk.reduce(q, g, g))
    assert qk.reduce(q[0, 0], g).shape == (4,)
    _, i, j = qk.reduce(q[0, 0], g, g, return_indices=True)
    assert i.shape == j.shape == () and i.dtype == np.intp


def test_raw_ufunc_takes_a_group_per_rotation(rng):
    # quatkit.ufuncs.reduce is a gufunc over the groups too (the façade passes one pair).
    q = unit_quats(rng, (3, 40))
    groups = np.stack([qk.rotation_group(name) for name in ("O", "D12", "C24")])[:, None]  # 24 each
    identity = np.array([[0.0, 0.0, 0.0, 1.0]])
    got, i, j = qk.ufuncs.reduce_indices(q, groups, identity)
    for k, name in enumerate(("O", "D12", "C24")):
        expected, ei, _ = qk.reduce(q[k], qk.rotation_group(name), return_indices=True)
        np.testing.assert_array_equal(got[k], expected)
        np.testing.assert_array_equal(i[k], ei)
    assert (j == 0).all()
    np.testing.assert_array_equal(qk.ufuncs.reduce(q, groups, identity), got)


def test_reduce_of_an_empty_group_is_nan_and_index_minus_one(rng):
    q = unit_quats(rng, 3)
    got, i, j = qk.reduce(q, np.zeros((0, 4)), qk.rotation_group("T"), return_indices=True)
    assert np.isnan(got).all() and (i == -1).all() and (j == -1).all()
    assert qk.reduce(np.zeros((0, 4)), qk.rotation_group("T")).shape == (0, 4)


def test_reduce_of_nan_is_nan_at_the_first_pair(rng):
    q = unit_quats(rng, 3)
    q[1] = np.nan
    got, i, j = qk.reduce(q, qk.rotation_group("O"), qk.rotation_group("T"), return_indices=True)
    assert np.isnan(got[1]).all() and (i[1], j[1]) == (0, 0)
    assert not np.isnan(got[[0, 2]]).any()


def test_reduce_keeps_float32_with_default_groups(rng):
    q = unit_quats(rng, 4).astype(np.float32)
    assert qk.reduce(q).dtype == np.float32
    assert qk.reduce(q, right=qk.rotation_group("O", dtype=np.float32)).dtype == np.float32
    assert qk.reduce(q, qk.rotation_group("O")).dtype == np.float64  # a float64 group: float64, as numpy casts


def test_reduce_takes_out_and_dtype(rng):
    q = unit_quats(rng, 8)
    g = qk.rotation_group("O")
    expected = qk.reduce(q, g, g, return_indices=True)
    outs = (np.empty((8, 4)), np.empty(8, np.intp), np.empty(8, np.intp))
    got = qk.reduce(q, g, g, return_indices=True, out=outs)
    assert all(a is b for a, b in zip(got, outs))
    for a, b in zip(got, expected):
        np.testing.assert_array_equal(a, b)
    out = np.empty((8, 4))
    assert qk.reduce(q, g, out=out) is out
    assert qk.reduce(q, g, dtype=np.float32).dtype == np.float32


def test_reduce_names_the_argument_of_a_wrong_shape():
    q, g = np.array([0.0, 0.0, 0.0, 1.0]), qk.rotation_group("T")
    with pytest.raises(ValueError, match=re.escape("reduce: `left` must have shape (L, 4), got (12, 3)")):
        qk.reduce(q, g[:, :3])
    with pytest.raises(ValueError, match=re.escape("reduce: `right` must have shape (R, 4), got (4,)")):
        qk.reduce(q, g, g[0])
    with pytest.raises(ValueError, match=re.escape("reduce: `right` must have shape (R, 4), got (2, 12, 4)")):
        qk.reduce(q, right=np.stack([g, g]))  # one group for every q
    with pytest.raises(ValueError, match="^reduce: `left` must be an array of numbers"):
        qk.reduce(q, [[0.0, 0.0, 0.0, 1.0], [1.0]])
    with pytest.raises(ValueError, match=re.escape("reduce: `q` must have shape (..., 4), got (3,)")):
        qk.reduce(q[:3], g)
    with pytest.raises(TypeError, match="^reduce: `left` must be a real number array"):
        qk.reduce(q, g.astype(complex))


def test_reduce_splits_a_large_batch_over_threads_alike(rng):
    q = unit_quats(rng, LARGE)
    g = qk.rotation_group("O")
    got, i, _ = qk.reduce(q, g, return_indices=True)
    expected, ei, _ = reduce_reference(q, g, [[0.0, 0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(i, ei)
    assert_close(got, expected)


def test_reduce_of_dask_arrays_is_lazy_and_equal(rng):
    da = pytest.importorskip("dask.array")
    q = unit_quats(rng, (30, 2))
    g = qk.rotation_group("O")
    lazy = qk.reduce(da.from_array(q, chunks=(7, 2, 4)), g, right=g, return_indices=True)
    assert all(isinstance(a, da.Array) for a in lazy)
    for a, b in zip(da.compute(*lazy), qk.reduce(q, g, g, return_indices=True)):
        np.testing.assert_array_equal(a, b)
    one = qk.reduce(da.from_array(q, chunks=(7, 2, 4)), da.from_array(g, chunks=(5, 4)))
    assert isinstance(one, da.Array)
    np.testing.assert_array_equal(one.compute(), qk.reduce(q, g))
