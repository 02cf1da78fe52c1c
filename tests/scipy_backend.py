"""SciPy's ``Rotation`` backend interface, computed by quatkit.

``scipy.spatial.transform.Rotation`` keeps its rotations as an array of
quaternions ``[x, y, z, w]`` and hands every numerical step to a backend module
chosen by ``_rotation.select_backend(xp, cython_compatible)``: the compiled
``_rotation_cy`` for numpy arrays of at most two dimensions, the array-API
``_rotation_xp`` otherwise. :func:`install` makes quatkit that backend for
numpy arrays of any shape, replaces ``Rotation.create_group`` by
:func:`create_group` (``quatkit.rotation_group``) and ``RotationSpline`` by
:class:`RotationSpline` (``quatkit.interpolate(method="cubic")``), so SciPy's
own tests of ``Rotation``, ``Slerp``, ``RotationSpline`` and the symmetry groups
check quatkit's numbers.

Each function below has the signature the ``Rotation`` class calls it with.
Its numbers come from one quatkit function; the function itself only reorders
arguments, converts degrees, reshapes, and raises the errors and warnings
SciPy's ``Rotation`` raises, with the fragments of SciPy's messages that SciPy's
tests match. Conventions that differ and are pure conventions (a quaternion's
sign, SciPy's shorter-rotation reading of a quaternion) are converted here, each
where it arises.
"""

from __future__ import annotations

import functools
import json
import sys
import warnings
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np

import quatkit as qk

# Rotation calls these names on its backend (the functions ``_rotation_cy`` and
# ``_rotation_xp`` both define, plus ``identity`` and ``random``, which Rotation
# takes from ``_rotation_cy`` directly).
BACKEND_FUNCTIONS = (
    "from_quat", "from_matrix", "from_rotvec", "from_euler", "from_davenport",
    "from_mrp", "as_quat", "as_matrix", "as_rotvec", "as_euler", "as_davenport",
    "as_mrp", "inv", "magnitude", "approx_equal", "mean", "reduce", "apply",
    "setitem", "align_vectors", "pow", "compose_quat", "identity", "random",
)

# The quatkit functions the adapters call; install() refuses to run without any.
QUATKIT_FUNCTIONS = (
    "normalize", "magnitude", "canonical", "conjugate", "multiply", "power",
    "from_matrix", "to_matrix", "from_rotvec", "to_rotvec", "from_euler", "to_euler",
    "from_davenport", "to_davenport", "from_mrp", "to_mrp", "angular_distance",
    "mean", "reduce", "rotate", "align_vectors", "identity", "random",
    "rotation_group", "interpolate",
)

# SciPy reports gimbal lock when the middle angle is within this of its
# singular values (0 or π for proper sequences, ±π/2 for Tait–Bryan ones).
GIMBAL_LOCK_TOLERANCE = 1e-7
# Consecutive Davenport axes count as orthogonal when their unit vectors' dot
# product is at most this (SciPy's test).
ORTHOGONALITY_TOLERANCE = 1e-7

_AXES = "xyz"


def _rad(values: np.ndarray, degrees: bool) -> np.ndarray:
    return np.deg2rad(values) if degrees else values


def _deg(values: np.ndarray, degrees: bool) -> np.ndarray:
    return np.rad2deg(values) if degrees else values


def _check_seq(seq: str, *, three: bool) -> bool:
    """Check an Euler sequence (3 axes, or 1 to 3) as SciPy does; True if it is intrinsic."""
    if three and len(seq) != 3:
        raise ValueError(f"Expected 3 axes, got {seq}.")
    if not 1 <= len(seq) <= 3:
        raise ValueError(f"Expected axis specification to be a string of 1 to 3 axes, got {seq}")
    if not (set(seq) <= set(_AXES) or set(seq) <= set(_AXES.upper())):
        raise ValueError(
            f"Expected axes from `seq` to be from ['x', 'y', 'z'] or ['X', 'Y', 'Z'], got {seq}"
        )
    if any(a == b for a, b in zip(seq, seq[1:])):
        raise ValueError(f"Expected consecutive axes to be different, got {seq}")
    return seq.isupper()


def _check_order(order: str) -> str:
    if order in ("e", "extrinsic"):
        return "extrinsic"
    if order in ("i", "intrinsic"):
        return "intrinsic"
    raise ValueError(
        "order should be 'e'/'extrinsic' for extrinsic sequences or "
        f"'i'/'intrinsic' for intrinsic sequences, got {order}"
    )


def _broadcastable(*shapes: tuple[int, ...]) -> bool:
    try:
        np.broadcast_shapes(*shapes)
    except ValueError:
        return False
    return True


def _axis_offset(axes: np.ndarray, extrinsic: bool) -> np.ndarray:
    """λ: the angle from the first-applied axis to the last-applied one about the middle one.

    Gimbal lock is where the middle angle plus ``|λ|`` (its sign taken from λ's) is
    a multiple of π: 0 for proper sequences, ``±π/2`` for Tait–Bryan ones.
    """
    unit = _unit(axes)
    first, middle, last = unit[..., 0, :], unit[..., 1, :], unit[..., 2, :]
    if not extrinsic:
        first, last = last, first
    return np.arctan2(
        np.sum(np.cross(first, middle) * last, axis=-1), np.sum(first * last, axis=-1)
    )


def _warn_gimbal_lock(middle: np.ndarray, offset: np.ndarray) -> None:
    """Warn as SciPy does when any middle angle (radians) is within its tolerance of lock."""
    turned = np.mod(np.where(offset < 0, -middle, middle) + np.abs(offset), np.pi)
    if np.any(np.minimum(turned, np.pi - turned) <= GIMBAL_LOCK_TOLERANCE):
        warnings.warn(
            "Gimbal lock detected. Setting third angle to zero since it is not "
            "possible to uniquely determine all angles.",
            UserWarning,
            stacklevel=4,
        )


# -- signs ----------------------------------------------------------------------
# quatkit's constructors return the representative with w >= 0; SciPy's keep the
# sign their formula gives. Both are the same rotation; SciPy's tests compare
# quaternion components, so the adapters below give SciPy's representative.


def _with_w_sign(quat: np.ndarray, sign_of_w: np.ndarray) -> np.ndarray:
    """``±quat`` whose w has the sign of ``sign_of_w`` (unchanged where either is 0)."""
    return np.where((quat[..., 3:] * sign_of_w[..., None]) < 0, -quat, quat)


def _largest_component_positive(quat: np.ndarray) -> np.ndarray:
    """``±quat`` whose component of largest magnitude (the first such) is positive.

    SciPy's conversion from a rotation matrix divides by that component
    (Shoemake's method), so its results have this sign.
    """
    largest = np.take_along_axis(quat, np.argmax(np.abs(quat), axis=-1)[..., None], axis=-1)
    return np.where(largest < 0, -quat, quat)


# -- constructors ---------------------------------------------------------------


def from_quat(
    quat: np.ndarray, normalize: bool = True, copy: bool = True, *, scalar_first: bool = False
) -> np.ndarray:
    if scalar_first:
        quat = np.roll(quat, -1, axis=-1)
    if not normalize:
        return np.array(quat, copy=True) if copy else quat
    if np.any(qk.magnitude(quat) == 0):
        raise ValueError("Found zero norm quaternions in `quat`.")
    return qk.normalize(quat)


def from_matrix(matrix: np.ndarray, assume_valid: bool = False) -> np.ndarray:
    if matrix.shape[-2:] != (3, 3):
        raise ValueError(
            f"Expected `matrix` to have shape (3, 3) or (N, 3, 3), got {matrix.shape}"
        )
    # quatkit's from_matrix is the nearest rotation to any matrix with a positive
    # determinant, orthonormal or not, so `assume_valid` needs no branch; a
    # non-positive determinant gives NaN, where SciPy raises.
    with np.errstate(invalid="ignore"):
        quat = qk.from_matrix(matrix)
    refused = np.isnan(quat).any(axis=-1) & np.isfinite(matrix).all(axis=(-2, -1))
    if not assume_valid and np.any(refused):
        index = np.argwhere(refused)[0]
        raise ValueError(
            "Non-positive determinant (left-handed or null coordinate frame) in "
            f"rotation matrix {tuple(index)}: {matrix[tuple(index)]}."
        )
    return _largest_component_positive(quat)


def from_rotvec(rotvec: np.ndarray, degrees: bool = False) -> np.ndarray:
    if rotvec.shape[-1:] != (3,):
        raise ValueError(f"Expected `rot_vec` to have shape (..., 3), got {rotvec.shape}")
    rotvec = _rad(rotvec, degrees)
    # SciPy's [r̂ sin(|r|/2), cos(|r|/2)] has w < 0 for |r| beyond π (mod 4π).
    return _with_w_sign(qk.from_rotvec(rotvec), np.cos(0.5 * np.linalg.norm(rotvec, axis=-1)))


def from_mrp(mrp: np.ndarray) -> np.ndarray:
    if mrp.shape[-1:] != (3,):
        raise ValueError(f"Expected `mrp` to have shape (..., 3), got {mrp.shape}")
    # SciPy's [2p, 1 − |p|²] / (1 + |p|²) has w < 0 for |p| > 1.
    return _with_w_sign(qk.from_mrp(mrp), 1.0 - np.sum(mrp * mrp, axis=-1))


def _pad_to_three(angles: np.ndarray, count: int) -> np.ndarray:
    """Angles for ``count`` axes as three, the missing ones zero."""
    padded = np.zeros(angles.shape[:-1] + (3,), dtype=angles.dtype)
    padded[..., :count] = angles
    return padded


def from_euler(seq: str, angles: np.ndarray, degrees: bool = False) -> np.ndarray:
    intrinsic = _check_seq(seq, three=False)
    angles = np.atleast_1d(angles)
    if angles.shape[-1] != len(seq):
        raise ValueError(
            "Expected last dimension of `angles` to match number of sequence axes "
            f"specified, got {angles.shape[-1]}."
        )
    # One or two axes: quatkit's three-axis sequence with zero angles last (the
    # identity), the padding axes chosen so that no axis repeats consecutively.
    full = seq
    while len(full) < 3:
        nxt = next(a for a in _AXES if a != full[-1].lower())
        full += nxt.upper() if intrinsic else nxt
    return qk.from_euler(_pad_to_three(angles, len(seq)), full, degrees=degrees)


def _unit(vectors: np.ndarray) -> np.ndarray:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def _check_davenport_axes(axes: np.ndarray, *, three: bool) -> np.ndarray:
    """Davenport axes (three, or one to three) checked as SciPy checks them, as unit vectors."""
    if three and (axes.ndim < 2 or axes.shape[-2] != 3):
        raise ValueError(f"Expected 3 axes, got {axes.shape}.")
    if axes.shape[-1] != 3:
        raise ValueError("Axes must be vectors of length 3.")
    axes = np.atleast_2d(axes)
    if not 1 <= axes.shape[-2] <= 3:
        raise ValueError(f"Expected up to 3 axes, got {axes.shape[-2]}")
    unit = _unit(axes)
    dots = np.abs(np.sum(unit[..., :-1, :] * unit[..., 1:, :], axis=-1))
    if np.any(dots > ORTHOGONALITY_TOLERANCE):
        raise ValueError("Consecutive axes must be orthogonal.")
    return unit


def _complete_davenport_axes(axes: np.ndarray) -> np.ndarray:
    """Three unit axes from one or two, the middle one perpendicular to the others.

    The added axes carry zero angles: ``[a0]`` becomes ``[a0, a0 × e, a0]`` for a
    coordinate axis ``e`` not parallel to ``a0``, ``[a0, a1]`` becomes ``[a0, a1, a0]``.
    """
    if axes.shape[-2] == 3:
        return axes
    first = axes[..., 0, :]
    if axes.shape[-2] == 2:
        middle = axes[..., 1, :]
    else:
        least = np.argmin(np.abs(first), axis=-1)
        middle = _unit(np.cross(first, np.eye(3)[least]))
    return np.stack(np.broadcast_arrays(first, middle, first), axis=-2)


def from_davenport(
    axes: np.ndarray, order: str, angles: np.ndarray, degrees: bool = False
) -> np.ndarray:
    order = _check_order(order)
    axes = _check_davenport_axes(axes, three=False)
    angles = np.atleast_1d(angles)
    count = axes.shape[-2]
    if not _broadcastable(axes.shape[:-1], angles.shape) or angles.shape[-1] != count:
        raise ValueError(
            f"Expected `angles` to match number of axes, got {angles.shape} angles "
            f"and {axes.shape} axes."
        )
    return qk.from_davenport(
        _pad_to_three(angles, count), _complete_davenport_axes(axes), order, degrees=degrees
    )


def identity(num: int | None = None, shape: Any = None) -> np.ndarray:
    if num is not None and shape is not None:
        raise ValueError("Only one of `num` or `shape` can be specified.")
    return qk.identity(_leading_shape(num, shape))


def random(num: int | None = None, rng: Any = None, shape: Any = None) -> np.ndarray:
    if num is not None and shape is not None:
        raise ValueError("Only one of `num` or `shape` can be specified.")
    size = _leading_shape(num, shape)
    if isinstance(rng, np.random.RandomState):
        # SciPy still accepts a legacy RandomState: seed quatkit's generator from it.
        rng = int(rng.randint(2**31))
    return qk.random(size, rng=rng)


def _leading_shape(num: int | None, shape: Any) -> tuple[int, ...]:
    if num is not None:
        return (int(num),)
    if shape is None:
        return ()
    if isinstance(shape, (int, np.integer)):
        return (int(shape),)
    if isinstance(shape, tuple) and all(isinstance(n, (int, np.integer)) for n in shape):
        return tuple(int(n) for n in shape)
    raise ValueError(f"`shape` must be an int or a tuple of ints, got {shape!r}.")


# -- representations ------------------------------------------------------------


def as_quat(quat: np.ndarray, canonical: bool = False, *, scalar_first: bool = False) -> np.ndarray:
    if canonical:
        quat = qk.canonical(quat)
    if scalar_first:
        quat = np.roll(quat, 1, axis=-1)
    return quat


def as_matrix(quat: np.ndarray) -> np.ndarray:
    return qk.to_matrix(quat)


def as_rotvec(quat: np.ndarray, degrees: bool = False) -> np.ndarray:
    return _deg(qk.to_rotvec(quat), degrees)


def as_mrp(quat: np.ndarray) -> np.ndarray:
    return qk.to_mrp(quat)


def as_euler(
    quat: np.ndarray, seq: str, degrees: bool = False, *, suppress_warnings: bool = False
) -> np.ndarray:
    intrinsic = _check_seq(seq, three=True)
    angles = qk.to_euler(quat, seq)
    if not suppress_warnings:
        axes = np.eye(3)[[_AXES.index(a) for a in seq.lower()]]
        _warn_gimbal_lock(angles[..., 1], _axis_offset(axes, not intrinsic))
    return _deg(angles, degrees)


def as_davenport(
    quat: np.ndarray,
    axes: np.ndarray,
    order: str,
    degrees: bool = False,
    *,
    suppress_warnings: bool = False,
) -> np.ndarray:
    order = _check_order(order)
    axes = _check_davenport_axes(axes, three=True)
    if not _broadcastable(axes.shape[:-2], quat.shape[:-1]):
        raise ValueError(
            f"Expected `axes` to match number of rotations, got {axes.shape} axes "
            f"and {quat.shape} rotations."
        )
    angles = qk.to_davenport(quat, axes, order)
    if not suppress_warnings:
        _warn_gimbal_lock(angles[..., 1], _axis_offset(axes, order == "extrinsic"))
    return _deg(angles, degrees)


# -- operations -----------------------------------------------------------------


def inv(quat: np.ndarray) -> np.ndarray:
    return qk.conjugate(quat)


def magnitude(quat: np.ndarray) -> np.ndarray:
    # The rotation angle in [0, π]: the angular distance from the identity.
    return qk.angular_distance(qk.identity(), quat)


def compose_quat(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return qk.multiply(p, q)


def apply(quat: np.ndarray, points: np.ndarray, inverse: bool = False) -> np.ndarray:
    if not _broadcastable(quat.shape[:-1], points.shape[:-1]):
        raise ValueError(
            f"Cannot broadcast {quat.shape[:-1]} rotations to {points.shape[:-1]} vectors."
        )
    return qk.rotate(qk.conjugate(quat) if inverse else quat, points)


def approx_equal(
    quat: np.ndarray, other: np.ndarray, atol: float | None = None, degrees: bool = False
) -> np.ndarray:
    if atol is None:
        if degrees:
            warnings.warn(
                "atol must be set to use the degrees flag, defaulting to 1e-8 radians.",
                stacklevel=3,
            )
        atol = 1e-8
    elif degrees:
        atol = np.deg2rad(atol)
    if not _broadcastable(quat.shape, other.shape):
        raise ValueError(
            f"Expected broadcastable shapes in both rotations, got {quat.shape[:-1]} "
            f"rotations in first and {other.shape[:-1]} rotations in second object."
        )
    return qk.angular_distance(quat, other) < atol


def pow(quat: np.ndarray, n: Any) -> np.ndarray:  # noqa: A001 (the backend's name)
    if isinstance(n, np.ndarray):
        if n.shape == (1,):
            n = n[0]
        elif n.ndim != 0:
            raise ValueError("Array exponent must be a scalar")
    if n == 0:
        return qk.identity(quat.shape[:-1])
    if n == -1:
        return inv(quat)
    if n == 1:
        return np.array(quat, copy=True)
    # SciPy scales the shorter rotation (|angle| <= π) that ``±q`` describes;
    # quatkit's power(q, n) = exp(n log q) scales the one ``q`` itself describes,
    # so take the representative with w >= 0 first.
    return qk.power(qk.canonical(quat), n)


def mean(quat: np.ndarray, weights: Any = None, axis: Any = None) -> np.ndarray:
    if quat.shape[0] == 0:
        raise ValueError("Mean of an empty rotation set is undefined.")
    batch = quat.ndim - 1
    if axis is None:
        axis = tuple(range(batch))
    elif isinstance(axis, (int, np.integer)):
        axis = (int(axis),)
    if not isinstance(axis, tuple):
        raise ValueError("`axis` must be None, int, or tuple of ints.")
    if axis and (min(axis) < -batch or max(axis) > batch - 1):
        raise ValueError(f"axis {axis} is out of bounds for rotation with shape {quat.shape[:-1]}.")
    axis = tuple(sorted({a % batch for a in axis}))
    if weights is not None:
        weights = np.asarray(weights, dtype=quat.dtype)
        if np.any(weights < 0):
            raise ValueError("`weights` must be non-negative.")
        if not _broadcastable(quat.shape[:-1], weights.shape):
            raise ValueError(
                "Expected `weights` to be broadcastable to rotation shape, got shape "
                f"{weights.shape} for {quat.shape[:-1]} rotations."
            )
        weights = np.broadcast_to(weights, quat.shape[:-1])
    # quatkit averages over its core axis n: move the reduced axes there, as one.
    keep = tuple(a for a in range(batch) if a not in axis)
    order = keep + axis
    kept_shape = tuple(quat.shape[a] for a in keep)
    q = np.transpose(quat, order + (batch,)).reshape(kept_shape + (-1, 4))
    if weights is not None:
        weights = np.transpose(weights, order).reshape(kept_shape + (-1,))
    return qk.mean(q, weights)


def reduce(
    quat: np.ndarray, left: np.ndarray | None = None, right: np.ndarray | None = None
) -> tuple[np.ndarray, Any, Any]:
    if left is None and right is None:
        return quat, None, None
    reduced, left_index, right_index = qk.reduce(
        quat, np.atleast_2d(left) if left is not None else None,
        np.atleast_2d(right) if right is not None else None, return_indices=True
    )
    return reduced, left_index, right_index


def setitem(quat: np.ndarray, value: np.ndarray, indexer: Any) -> np.ndarray:
    quat = np.array(quat, copy=True)
    quat[indexer, ...] = value
    return quat


def align_vectors(
    a: np.ndarray,
    b: np.ndarray,
    weights: np.ndarray | None = None,
    return_sensitivity: bool = False,
) -> tuple[np.ndarray, float, np.ndarray | None]:
    a_in, b_in = a, b
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if a.shape[-1] != 3:
        raise ValueError(f"Expected input `a` to have shape (3,) or (N, 3), got {a_in.shape}")
    if b.shape[-1] != 3:
        raise ValueError(f"Expected input `b` to have shape (3,) or (N, 3), got {b_in.shape}")
    if a.shape != b.shape:
        raise ValueError(
            "Expected inputs `a` and `b` to have same shapes, got "
            f"{a_in.shape} and {b_in.shape} respectively."
        )
    if a.ndim > 2:
        raise ValueError(
            "Expected inputs `a` and `b` to have shape (3,) or (N, 3), got "
            f"{a_in.shape} and {b_in.shape} respectively."
        )
    n = a.shape[0]
    if weights is None:
        weights = np.ones(n)
    else:
        weights = np.asarray(weights, dtype=float)
        if weights.ndim != 1:
            raise ValueError(f"Expected `weights` to be 1 dimensional, got shape {weights.shape}.")
        if n > 1 and weights.shape[0] != n:
            raise ValueError(
                "Expected `weights` to have number of values equal to number of input "
                f"vectors, got {weights.shape[0]} values and {n} vectors."
            )
        if np.any(weights < 0):
            raise ValueError("`weights` may not contain negative values")
    infinite = np.isinf(weights)
    if np.count_nonzero(infinite) > 1:
        raise ValueError("Only one infinite weight is allowed")
    # One pair is aligned exactly, as an infinitely weighted pair is.
    exact = np.flatnonzero(infinite) if n > 1 else np.array([0])
    if exact.size and return_sensitivity:
        raise ValueError(
            "Cannot return sensitivity matrix with an infinite weight or one vector pair"
        )
    if exact.size and (
        np.linalg.norm(a[exact[0]]) == 0 or np.linalg.norm(b[exact[0]]) == 0
    ):
        raise ValueError("Cannot align zero length primary vectors")
    weights = np.broadcast_to(weights, (n,))
    if return_sensitivity:
        q, sensitivity = qk.align_vectors(a, b, weights, return_sensitivity=True)
    else:
        q, sensitivity = qk.align_vectors(a, b, weights), None
    if not exact.size:
        # SciPy solves with an SVD and converts the matrix to a quaternion.
        q = _largest_component_positive(q)
    # The root of the weighted sum of squared residuals, the exactly aligned pair
    # left out (its weight is infinite and its residual zero).
    counted = np.where(infinite, 0.0, weights)
    residual = a - qk.rotate(q, b)
    rssd = np.sqrt(np.sum(counted * np.sum(residual**2, axis=-1)))
    return q, rssd, sensitivity


# -- groups and splines ---------------------------------------------------------


def create_group(cls: Any, group: Any, axis: Any = "Z") -> Any:
    """``Rotation.create_group``: the rotations of a symmetry group, from quatkit."""
    if not isinstance(group, str):
        raise ValueError("`group` argument must be a string")
    permitted = ("x", "y", "z", "X", "Y", "Z")
    if not isinstance(axis, str) or axis not in permitted:
        raise ValueError("`axis` must be one of " + ", ".join(permitted))
    if group not in ("I", "O", "T") and not (group[:1] in ("C", "D") and group[1:].isdigit()):
        raise ValueError("`group` must be one of 'I', 'O', 'T', 'Dn', 'Cn'")
    if group[1:] and int(group[1:]) < 1:
        raise ValueError("Group order must be positive")
    return cls.from_quat(qk.rotation_group(group, axis=axis.upper()))


class RotationSpline:
    """SciPy's ``RotationSpline(times, rotations)``, evaluated by quatkit.

    ``spline(t, order)`` is ``quatkit.interpolate(times, keys, t, method="cubic",
    derivative=order)``: the rotations (a ``Rotation``) for ``order=0``, the body-frame
    angular rate for 1 and the angular acceleration for 2.
    """

    def __init__(self, times: Any, rotations: Any) -> None:
        from scipy.spatial.transform import Rotation

        if rotations.single:
            raise ValueError("`rotations` must be a sequence of rotations.")
        keys = np.asarray(rotations.as_quat())
        if keys.ndim > 2:
            raise ValueError("Rotations with more than 1 leading dimension are not supported.")
        if len(keys) == 1:
            raise ValueError("`rotations` must contain at least 2 rotations.")
        times = np.asarray(times, dtype=float)
        if times.ndim != 1:
            raise ValueError("`times` must be 1-dimensional.")
        if len(times) != len(keys):
            raise ValueError(
                "Expected number of rotations to be equal to number of timestamps given, "
                f"got {len(keys)} rotations and {len(times)} timestamps."
            )
        if np.any(np.diff(times) <= 0):
            raise ValueError("Values in `times` must be in a strictly increasing order.")
        self._rotation = Rotation
        self.times = times
        self.rotations = rotations
        self._keys = keys

    def __call__(self, times: Any, order: int = 0) -> Any:
        if order not in (0, 1, 2):
            raise ValueError("`order` must be 0, 1 or 2.")
        times = np.asarray(times, dtype=float)
        if times.ndim > 1:
            raise ValueError("`times` must be at most 1-dimensional.")
        result = qk.interpolate(self.times, self._keys, times, method="cubic", derivative=order)
        return self._rotation.from_quat(result) if order == 0 else result


# -- installation ---------------------------------------------------------------

# How often SciPy called each backend function, create_group and the spline, so a
# run can show that quatkit, not SciPy's own backend, computed its numbers.
CALLS: Counter[str] = Counter()
CALLS_PREFIX = "quatkit SciPy backend calls: "


def _counted(name: str, function: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(function)
    def counted(*args: Any, **kwargs: Any) -> Any:
        CALLS[name] += 1
        return function(*args, **kwargs)

    return counted


def install() -> None:
    """Make this module SciPy's Rotation backend for numpy arrays of every shape.

    Also replaces the group construction behind ``Rotation.create_group`` and the
    ``RotationSpline`` class where ``scipy.spatial.transform`` exports it, so a test
    module that imports them afterwards gets quatkit's. Refuses to install when
    quatkit lacks a function the adapters call or SciPy's backend has a function
    this module does not define.
    """
    import scipy.spatial.transform as transform
    from scipy.spatial.transform import _rotation, _rotation_cy, _rotation_spline, _rotation_xp

    missing = [name for name in QUATKIT_FUNCTIONS if not hasattr(qk, name)]
    if missing:
        raise RuntimeError(f"quatkit lacks {', '.join(missing)}, which the SciPy backend calls")
    public = {
        name
        for module in (_rotation_cy, _rotation_xp)
        for name, value in vars(module).items()
        if not name.startswith("_") and callable(value)
        and getattr(value, "__module__", module.__name__) == module.__name__
    }
    uncovered = public - set(BACKEND_FUNCTIONS)
    if uncovered:
        raise RuntimeError(f"SciPy's Rotation backend has functions this lacks: {sorted(uncovered)}")

    backend = sys.modules[__name__]
    for name in BACKEND_FUNCTIONS:
        setattr(backend, name, _counted(name, getattr(backend, name)))
    spline_call = _counted("RotationSpline", RotationSpline.__call__)
    RotationSpline.__call__ = spline_call  # type: ignore[method-assign]

    numpy_namespace = next(iter(_rotation.backend_registry))
    original_select = _rotation.select_backend

    def select_backend(xp: Any, cython_compatible: bool) -> Any:
        if xp is numpy_namespace or xp is np:
            return backend
        return original_select(xp, cython_compatible)

    _rotation.backend_registry[numpy_namespace] = backend
    _rotation.select_backend = select_backend
    _rotation.cython_backend = backend
    _rotation.create_group = _counted("create_group", create_group)
    transform.RotationSpline = RotationSpline
    _rotation_spline.RotationSpline = RotationSpline


def pytest_configure(config: Any) -> None:
    """As a pytest plugin (``-p scipy_backend``), install before any test module imports."""
    install()


def pytest_terminal_summary(terminalreporter: Any) -> None:
    terminalreporter.write_line(CALLS_PREFIX + json.dumps(dict(sorted(CALLS.items()))))
