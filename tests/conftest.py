"""Shared samplers, tolerances and comparison helpers for the quatkit tests.

Test modules import the plain helpers (``from conftest import ...``) and take the
fixtures (``rng``, ``dtype``, ``tol``) by name. Everything random is seeded.

REGISTRY is the one registry of the public array functions (their argument names and
core shapes read from the extension at import) and ``valid_args`` its one sampler of
valid arguments. Every row is swept by each contract's owner file (test_shapes_and_errors,
test_dtypes, test_broadcasting_and_out, test_nan_and_empty) and by test_ufunc_machinery
and test_memory; what a sweep expects of a row (shapes, special values, casts) is read
from the row, with the few facts about valid values in SAMPLERS, UNBATCHED,
NON_NEGATIVE and SCALAR_ALONG_N, so that a new kernel needs no new table entry.
"""

from __future__ import annotations

import faulthandler
import importlib.util
import inspect
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import quatkit
from quatkit import _core, _dispatch
from quatkit._dispatch import _core_shapes

# Modest, deterministic-enough hypothesis runs: the whole suite stays well under a
# minute, and no example database is written outside tests/.
settings.register_profile(
    "quatkit",
    max_examples=60,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
# CI replays the same examples every run (a new counterexample shows up in a developer's
# randomised runs, not as a flaky submission).
settings.register_profile("quatkit-ci", settings.get_profile("quatkit"), derandomize=True)
settings.load_profile("quatkit-ci" if os.environ.get("CI") else "quatkit")

DTYPES = (np.float32, np.float64)

#: (rtol, atol) for unit-scale data, per dtype of the computation.
TOLERANCES = {
    np.dtype(np.float32): (2e-5, 2e-5),
    np.dtype(np.float64): (1e-12, 1e-12),
}

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])

#: A batch large enough to be split over the thread pool's workers.
LARGE = 300_000

def ufunc_spec(name: str) -> tuple[dict, list]:
    """The ufunc ``quatkit._core.<name>``'s argument names with their core shapes, and
    its outputs' core shapes, as the extension registers them (a length shared by
    operands is a string: ``("n", 4)``)."""
    ufunc = getattr(_core, name)
    inputs, outputs = _core_shapes(ufunc.signature)
    return dict(zip(_core.ARGUMENTS[name], inputs)), list(outputs)


#: The public functions that are one ufunc of their own name (``quatkit.ufuncs.<name>``),
#: in ``quatkit.__all__``'s order: the raw-ufunc tests are driven by them. The other
#: public array functions (a name over several compiled variants, a track) have rows
#: of their own in VARIANTS.
FUNCTIONS = tuple(name for name in quatkit.__all__ if isinstance(getattr(_core, name, None), np.ufunc))

#: Each function's façade argument names and their core shapes.
SIGNATURES = {name: ufunc_spec(name)[0] for name in FUNCTIONS}

#: Core shapes of the outputs.
OUTPUTS = {name: ufunc_spec(name)[1] for name in FUNCTIONS}


# ------------------------------------------------------------------- samplers


def unit_quats(rng: np.random.Generator, n: int | tuple[int, ...]) -> np.ndarray:
    """Uniformly distributed unit quaternions (normalized 4-D Gaussians), both signs of w."""
    shape = (n,) if isinstance(n, int) else tuple(n)
    q = rng.standard_normal(shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quats(rng: np.random.Generator, n: int | tuple[int, ...], low: float = 0.3, high: float = 3.0) -> np.ndarray:
    """Non-unit quaternions with magnitudes spread over [low, high] (never near zero)."""
    shape = (n,) if isinstance(n, int) else tuple(n)
    scale = rng.uniform(low, high, size=shape + (1,))
    return unit_quats(rng, shape) * scale


def vectors(rng: np.random.Generator, n: int | tuple[int, ...], scale: float = 1.0) -> np.ndarray:
    """Gaussian 3-vectors."""
    shape = (n,) if isinstance(n, int) else tuple(n)
    return scale * rng.standard_normal(shape + (3,))


def unit_vectors(rng: np.random.Generator, n: int | tuple[int, ...]) -> np.ndarray:
    v = vectors(rng, n)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def near_half_turns(rng: np.random.Generator, n: int, eps: float = 1e-7) -> np.ndarray:
    """Unit quaternions of rotations by π − δ (0 ≤ δ ≤ eps), w of either sign.

    These are where ``glm::quat_cast``-style conversions pick ``w < 0`` or lose the
    axis; they include exact half turns (``w == 0``).
    """
    axis = unit_vectors(rng, n)
    delta = rng.uniform(0, eps, size=n)
    delta[: max(1, n // 4)] = 0.0
    half = (np.pi - delta) / 2
    q = np.concatenate([axis * np.sin(half)[:, None], np.cos(half)[:, None]], axis=-1)
    sign = rng.choice([-1.0, 1.0], size=(n, 1))
    return q * sign


def sample_args(rng: np.random.Generator, name: str, n: int | tuple[int, ...] = 8) -> list[np.ndarray]:
    """Valid float64 arguments of the function ``name``, with leading shape ``n``:
    ``valid_args`` of its REGISTRY row."""
    shape = (n,) if isinstance(n, int) else tuple(n)
    return valid_args(rng, REGISTRY[name], shape)


def to_matrix_np(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions via SciPy (an independent sampler of matrices)."""
    from scipy.spatial.transform import Rotation

    q = np.asarray(q, dtype=np.float64)
    flat = Rotation.from_quat(q.reshape(-1, 4)).as_matrix()
    return flat.reshape(q.shape[:-1] + (3, 3))


# ------------------------------------------------------------------ comparing


def tolerance(dtype) -> tuple[float, float]:
    return TOLERANCES[np.dtype(dtype)]


def assert_close(actual, expected, dtype=np.float64, scale: float = 1.0, err_msg: str = "") -> None:
    """assert_allclose with the dtype's (rtol, atol), atol multiplied by ``scale``."""
    rtol, atol = tolerance(dtype)
    np.testing.assert_allclose(
        np.asarray(actual, dtype=np.float64), expected, rtol=rtol, atol=atol * scale, err_msg=err_msg
    )


def sign_aligned(q, reference) -> np.ndarray:
    """``±q``, whichever is nearer to ``reference`` (element-wise over leading axes)."""
    q = np.asarray(q, dtype=np.float64)
    reference = np.asarray(reference, dtype=np.float64)
    flip = np.sum(q * reference, axis=-1, keepdims=True) < 0
    return np.where(flip, -q, q)


def assert_same_quat_up_to_sign(actual, expected, dtype=np.float64, scale: float = 1.0) -> None:
    """``actual == ±expected`` element by element (the double cover)."""
    assert_close(sign_aligned(actual, expected), expected, dtype, scale)


def call(name, *args, **kwargs):
    """``quatkit.<name>(*args, **kwargs)``."""
    return getattr(quatkit, name)(*args, **kwargs)


def as_tuple(result):
    """A function's outputs as a tuple (one output or several)."""
    return result if isinstance(result, tuple) else (result,)


def assert_same_results(a, b, dtype=np.float64):
    """Equal up to a couple of rounding errors (a fast path may reorder nothing else)."""
    a, b = as_tuple(a), as_tuple(b)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        x, y = np.asarray(x), np.asarray(y)
        assert x.shape == y.shape and x.dtype == y.dtype
        e = np.finfo(dtype).eps
        np.testing.assert_allclose(x, y, rtol=4 * e, atol=4 * e)



def eps(dtype) -> float:
    return float(np.finfo(dtype).eps)


# ------------------------------------------------------------------- fixtures


# When a hypothesis test fails, hypothesis's report hook touches
# ``mypy_extensions.TypedDict`` (where that package is installed), whose
# DeprecationWarning the pyproject's ``filterwarnings = ["error"]`` turns into an
# INTERNALERROR that aborts the whole session instead of reporting the failure.
# Only that one third-party warning is let through; everything else stays an error.
_THIRD_PARTY_WARNING = "ignore:mypy_extensions.TypedDict is deprecated:DeprecationWarning"


def pytest_collection_modifyitems(items):
    for item in items:
        item.add_marker(pytest.mark.filterwarnings(_THIRD_PARTY_WARNING))



@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)


@pytest.fixture(params=DTYPES, ids=lambda d: np.dtype(d).name)
def dtype(request) -> type:
    return request.param


@pytest.fixture
def tol(dtype) -> tuple[float, float]:
    return tolerance(dtype)


# ------------------------------------------------------------ hypothesis data

from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402


def quaternion_strategy(bound: float = 2.0, min_norm: float = 0.1):
    """Single quaternions with components in [-bound, bound] and |q| >= min_norm."""
    elements = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    return hnp.arrays(np.float64, (4,), elements=elements).filter(lambda q: np.linalg.norm(q) >= min_norm)


def vector_strategy(bound: float = 10.0):
    elements = st.floats(-bound, bound, allow_nan=False, allow_infinity=False)
    return hnp.arrays(np.float64, (3,), elements=elements)


dtype_strategy = st.sampled_from(DTYPES)


# ------------------------------------------------- the public surface, for sweeps


class Public(NamedTuple):
    """One public array function as the reliability sweeps call it.

    ``arguments`` maps each array argument's name to its core shape and ``outputs``
    lists the output core shapes, as in SIGNATURES and OUTPUTS; a core dimension
    given as a string (``("n", 4)``) is a sequence length, free per call.
    ``options`` are the keyword options fixed for this row (an Euler sequence, a
    frame), so that one function with several compiled variants gets several rows.
    """

    name: str
    arguments: dict
    outputs: list
    options: dict

    def __call__(self, *args, **kwargs):
        # Arguments in ``arguments``' order; those the façade takes by keyword only
        # (``slerp``'s ``spins``) are passed by name.
        function = getattr(quatkit, self.name)
        names = list(self.arguments)[: len(args)]
        keyword = {n for n in names if _keyword_only(function, n)}
        positional = [a for n, a in zip(names, args) if n not in keyword]
        named = {n: a for n, a in zip(names, args) if n in keyword}
        return function(*positional, **named, **self.options, **kwargs)


def _keyword_only(function, name: str) -> bool:
    parameter = inspect.signature(function).parameters.get(name)
    return parameter is not None and parameter.kind is inspect.Parameter.KEYWORD_ONLY


def _row(function: str, ufunc: str, options: dict) -> Public:
    """The row of ``quatkit.<function>`` running ``_core.<ufunc>``: that ufunc's spec,
    restricted to the arguments the façade function takes (a track's control points
    are the façade's own work)."""
    arguments, outputs = ufunc_spec(ufunc)
    parameters = inspect.signature(getattr(quatkit, function)).parameters
    return Public(function, {a: core for a, core in arguments.items() if a in parameters}, outputs, options)


def _variant_rows() -> dict[str, Public]:
    """The rows beyond FUNCTIONS', from the façade's option tables
    (``quatkit._dispatch.VARIANTS``): a row for each value whose ufunc is not the
    function's own (of a table over more than four values, Euler's 24 sequences, the
    first, the middle and the last value), then for each keyword-only flag that is False by default
    (``degrees``) a row with it set, on the function's first row. ``...`` in a table is
    an array argument (``slerp``'s ``spins``), passed with the others."""
    rows: dict[str, Public] = {}
    for function, table in _dispatch.VARIANTS.items():
        values = list(table)
        for value in values if len(values) <= 4 else [values[0], values[len(values) // 2], values[-1]]:
            ufunc = table[value].__name__
            if ufunc != function:
                options = {} if value is ... else {table.option: value}
                rows[f"{function}-{table.option if value is ... else value}"] = _row(function, ufunc, options)
    for key, row in list(rows.items()):
        for name, parameter in inspect.signature(getattr(quatkit, row.name)).parameters.items():
            flag = parameter.kind is inspect.Parameter.KEYWORD_ONLY and parameter.default is False
            if flag and not name.startswith("return_") and not any(r.name == row.name and name in r.options for r in rows.values()):
                rows[f"{key}-{name}"] = row._replace(options={**row.options, name: True})
    return rows


#: The rows beyond FUNCTIONS': a function whose options (or a keyword-only argument)
#: select among compiled variants gets rows of those variants, read from the façade.
VARIANTS = _variant_rows()

#: The public names that are no array function of the registry, each for a reason:
#: a constructor from a shape (``identity``, ``random``: their own tests) or from a name
#: (``rotation_group``: test_groups.py), the thread pool's setters and their bound (the
#: threads contract's own tests), the version and the raw ufuncs.
NOT_ARRAY_FUNCTIONS = frozenset(
    {
        "__version__",
        "ufuncs",
        "identity",
        "random",
        "rotation_group",
        "set_num_threads",
        "get_num_threads",
        "MAX_NUM_THREADS",
    }
)

#: Every public array function: SIGNATURES' rows (no options) and VARIANTS' rows. The
#: contract sweeps run over all of it; every name of ``quatkit.__all__`` is a row's
#: function or in NOT_ARRAY_FUNCTIONS.
#: Options under which a function's call is its ufunc's gufunc call: ``mean_pose``
#: averages over every batch axis by default (SciPy's rule), and over the last one, as
#: its ufunc's sequence axis n, with ``axis=-1``; ``make_continuous`` runs along axis 0
#: by default, along its ufunc's n with ``axis=-2``.
AS_GUFUNC = {"mean_pose": {"axis": -1}, "make_continuous": {"axis": -2}}

REGISTRY = {name: Public(name, SIGNATURES[name], OUTPUTS[name], AS_GUFUNC.get(name, {})) for name in SIGNATURES}
REGISTRY.update(VARIANTS)

#: Length given to a sequence core dimension (a string in a core shape) by default.
SEQUENCE_LENGTH = 5


def concrete(core: tuple, length: int = SEQUENCE_LENGTH) -> tuple[int, ...]:
    """``core`` with its sequence dimensions (strings) set to ``length``."""
    return tuple(length if isinstance(d, str) else d for d in core)


def _track(rng: np.random.Generator, lead: tuple[int, ...]) -> list:
    """A keyframe track: strictly increasing ``times`` (n), ``keys`` (n, 4), and
    queries ``t`` of shape ``lead`` inside and outside [times[0], times[-1]]."""
    times = np.cumsum(rng.uniform(0.5, 1.5, SEQUENCE_LENGTH))
    return [times, quats(rng, SEQUENCE_LENGTH), rng.uniform(0.0, times[-1] + 1.0, size=lead)]


def _pose_track(rng: np.random.Generator, lead: tuple[int, ...]) -> list:
    """A keyframe track of poses: _track's times, keys and queries, with translation
    keys (n, 3) after the rotation keys."""
    times, keys, t = _track(rng, lead)
    return [times, keys, vectors(rng, SEQUENCE_LENGTH), t]


def _sampled_track(rng: np.random.Generator, lead: tuple[int, ...]) -> list:
    """A sampled attitude history: strictly increasing sample ``times`` (n), one for
    the whole batch, and orientations ``q`` (lead, n, 4) of any norms and signs."""
    return [np.cumsum(rng.uniform(0.5, 1.5, SEQUENCE_LENGTH)), quats(rng, lead + (SEQUENCE_LENGTH,))]


def _skinning(rng: np.random.Generator, lead: tuple[int, ...]) -> list:
    """A table of SEQUENCE_LENGTH bone poses ``q`` (b, 4), ``t`` (b, 3), and vertices of
    shape ``lead``, each with SEQUENCE_LENGTH integer ``bones`` indexing the table,
    non-negative ``weights`` and a rest point."""
    b = k = SEQUENCE_LENGTH
    return [
        quats(rng, b),
        vectors(rng, b),
        rng.integers(0, b, size=lead + (k,)),
        rng.uniform(0.0, 2.0, size=lead + (k,)),
        vectors(rng, lead),
    ]


def _groups(rng: np.random.Generator, lead: tuple[int, ...]) -> list:
    """Rotations ``q`` of shape ``lead`` and two sets of unit quaternions to reduce them
    by, ``left`` of SEQUENCE_LENGTH and ``right`` of one fewer (each one set for all)."""
    return [quats(rng, lead), unit_quats(rng, SEQUENCE_LENGTH), unit_quats(rng, SEQUENCE_LENGTH - 1)]


def davenport_axes(rng: np.random.Generator) -> np.ndarray:
    """A valid set of Davenport axes (rows): a random middle axis n2, a first axis n1
    perpendicular to it, a last one n1 turned about n2 by a random angle in (0, π), each
    row of a random length; neither unit nor mutually perpendicular."""
    n2 = unit_vectors(rng, 1)[0]
    n1 = np.cross(n2, unit_vectors(rng, 1)[0])
    n1 /= np.linalg.norm(n1)
    angle = rng.uniform(0.1, np.pi - 0.1)
    n3 = np.cos(angle) * n1 + np.sin(angle) * np.cross(n2, n1)
    return np.stack([n1, n2, n3]) * rng.uniform(0.5, 2.0, size=(3, 1))


#: Samplers of valid arguments for functions that need more than the generic ones
#: below (increasing times, points in a disk, indices into a table, ...): ``name ->
#: f(rng, lead) -> list``. An integer sample (indices) stays integer in every dtype.
SAMPLERS: dict = {
    "interpolate": _track,
    "interpolate_poses": _pose_track,
    "skin": _skinning,
    "reduce": _groups,
    "angular_velocity_of_track": _sampled_track,
    "from_davenport": lambda rng, lead: [vectors(rng, lead), davenport_axes(rng)],
    "to_davenport": lambda rng, lead: [quats(rng, lead), davenport_axes(rng)],
}

#: Arguments that are one value for the whole call, not a batch: a keyframe track is
#: one track for all its queries, so only ``t`` carries the leading shape; a skinned
#: mesh has one bone table for all its vertices; a reduction, one pair of groups; Davenport
#: angles are read about one set of axes (batched axes have tests of their own, in
#: test_davenport.py).
UNBATCHED = {
    "interpolate": frozenset({"times", "keys"}),
    "interpolate_poses": frozenset({"times", "q_keys", "t_keys"}),
    "skin": frozenset({"q", "t"}),
    "reduce": frozenset({"left", "right"}),
    "angular_velocity_of_track": frozenset({"times"}),
    "from_davenport": frozenset({"axes"}),
    "to_davenport": frozenset({"axes"}),
}


#: UNBATCHED arguments that may also carry leading axes, broadcast against the batch:
#: sample times shared by every track, or one row of times per track.
LEADING_AXES_TOO = {"angular_velocity_of_track": frozenset({"times"})}


def batched(row: Public) -> list[int]:
    """The indices of ``row``'s arguments that carry the batch: all but the UNBATCHED."""
    return [i for i, arg in enumerate(row.arguments) if arg not in UNBATCHED.get(row.name, ())]


def spoilable(row: Public) -> list[int]:
    """The batched arguments that may hold NaN and extreme values: all but INDICES."""
    return [i for i in batched(row) if not is_index(row, i)]


#: Functions whose result over no items is defined, not NaN (their family tests check
#: it): a vertex with no bone influences is skinned to where it is.
DEFINED_WHEN_EMPTY = frozenset({"skin"})


#: Arguments that are integer indices (into a table another argument holds): sampled
#: valid by the function's SAMPLERS entry, kept integer whatever the dtype swept, never
#: spoiled with floats, NaN or extreme values, and refused with a TypeError of their own
#: (``index_dtype_message``) when not of an integer dtype.
INDICES = {"skin": frozenset({"bones"})}


def is_index(row: "Public", arg: str | int) -> bool:
    """Whether argument ``arg`` (a name or a position) of ``row`` is one of INDICES."""
    name = arg if isinstance(arg, str) else list(row.arguments)[arg]
    return name in INDICES.get(row.name, ())


def index_dtype_message(row: "Public", arg: str, shown: str) -> str:
    """The TypeError's message for index argument ``arg`` of dtype ``shown``."""
    return f"{row.name}: `{arg}` must be an integer array (bone indices), got {shown}"


def filled(row: "Public", arg: str | int, shape: tuple[int, ...], value: float = 1.0) -> np.ndarray:
    """An array of ``shape`` full of ``value``: integer for INDICES (bone 0 for 1.0)."""
    return np.full(shape, int(value) if is_index(row, arg) else value)


def cast_args(row: "Public", args: list, dtype) -> list:
    """``args`` cast to ``dtype``, but for INDICES, which stay as they are."""
    return [a if is_index(row, i) else np.asarray(a).astype(dtype) for i, a in enumerate(args)]


#: Arguments whose valid values are non-negative: the generic sampler's values of
#: these names are taken in absolute value.
NON_NEGATIVE = frozenset({"weights"})

#: Arguments of which one item per sequence may be infinite (align_vectors' weight that
#: makes its pair a constraint), but no more: an infinity in every item is refused with
#: a ValueError naming the argument.
ONE_INFINITE = {"align_vectors": frozenset({"weights"})}

def load_generator():
    """scripts/generate.py as a module: the generated files and the façade facts they
    are generated from."""
    spec = importlib.util.spec_from_file_location("generate", Path(__file__).parents[1] / "scripts" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: Sequence arguments that may also be one scalar, the value of every item (one step
#: length for all the steps of a path): the façade's, as the stubs type them.
SCALAR_ALONG_N = frozenset().union(*load_generator().SCALAR_TOO.values())


def defaults_to_none(public: Public, arg: str) -> bool:
    """Whether ``arg`` is optional, ``None`` standing for its default (unit weights,
    no extra spins)."""
    parameter = inspect.signature(getattr(quatkit, public.name)).parameters.get(arg)
    return parameter is not None and parameter.default is None


def homogeneous_matrices(rng: np.random.Generator, lead: tuple[int, ...]) -> np.ndarray:
    """Homogeneous matrices [R t; 0 1] of random rotations (SciPy's matrices) and
    Gaussian translations."""
    m = np.zeros(lead + (4, 4))
    m[..., :3, :3] = to_matrix_np(unit_quats(rng, lead))
    m[..., :3, 3] = vectors(rng, lead)
    m[..., 3, 3] = 1.0
    return m


def valid_args(rng: np.random.Generator, public: Public, lead: tuple[int, ...] = (), dtype=np.float64) -> list:
    """Valid arguments of ``public`` with leading shape ``lead``, in ``dtype``.

    By core shape: (…, 4) non-unit quaternions, (3, 3) rotation matrices, (4, 4)
    homogeneous matrices of poses, (8) dual quaternions (a non-unit real part, a
    Gaussian dual part), (…, 3) Gaussian vectors (angles for Euler rows), other shapes
    (scalars, 2-D points) uniform in [-2, 2] (in [0, 2] for NON_NEGATIVE names).
    """
    if public.name in SAMPLERS:
        return [a if a.dtype.kind in "iu" else a.astype(dtype) for a in map(np.asarray, SAMPLERS[public.name](rng, lead))]
    args = []
    for name, core in public.arguments.items():
        core = concrete(core)
        if core == (3, 3):
            a = to_matrix_np(unit_quats(rng, lead))
        elif core == (4, 4):
            a = homogeneous_matrices(rng, lead)
        elif core == (8,):
            a = np.concatenate([quats(rng, lead), rng.standard_normal(lead + (4,))], axis=-1)
        elif core and core[-1] == 4:
            a = quats(rng, lead + core[:-1])
        elif core and core[-1] == 3:
            a = vectors(rng, lead + core[:-1])
        else:
            a = rng.uniform(-2.0, 2.0, size=lead + core)
        if name in NON_NEGATIVE:
            a = np.abs(a)
        args.append(np.asarray(a, dtype))
    return args


# ------------------------------------------------------- helpers of the sweeps


def with_arg(args: list, index: int, value) -> list:
    """``args`` with the argument at ``index`` replaced by ``value``."""
    args = list(args)
    args[index] = value
    return args


def out_shapes(public: Public, lead: tuple[int, ...]) -> list[tuple[int, ...]]:
    """The shapes of ``public``'s outputs for a call with leading shape ``lead``."""
    return [lead + concrete(c) for c in public.outputs]


def one_or_tuple(outs: tuple):
    """``out=`` as a function takes it: the array for one output, a tuple for several."""
    return outs if len(outs) > 1 else outs[0]


def sentinel_outs(public: Public, lead: tuple[int, ...], dtype, fill: float = 7.0) -> tuple:
    """``out=`` arrays of the right shapes, filled with ``fill``."""
    return tuple(np.full(s, fill, dtype) for s in out_shapes(public, lead))


def assert_untouched(outs, fill: float = 7.0) -> None:
    for o in outs:
        assert (np.asarray(o) == fill).all(), o


def spoiled(public: Public, args: list, index: int, value, mode: str) -> list:
    """``args`` with components of argument ``index`` set to ``value``: all of them
    (``mode="all"``), or the first of each element of the batch (``"one"``); but its
    CHECKED part, which stays valid."""
    a = args[index].copy()
    if mode == "all":
        a[...] = value
    else:
        lead = a.ndim - len(list(public.arguments.values())[index])
        a.reshape(a.shape[:lead] + (-1,))[..., 0] = value
    return with_arg(args, index, keep_checked(public, index, a, args[index]))


def emptied(public: Public, args: list) -> list:
    """``args`` with the sequence length 0 in every argument that has one (an empty
    path, sequence or track)."""
    empty = []
    for a, core in zip(args, public.arguments.values()):
        for axis, d in enumerate(core, start=a.ndim - len(core)):
            if isinstance(d, str):
                a = a[(slice(None),) * axis + (slice(0, 0),)]
        empty.append(a)
    return empty


def overlapping_layouts(public: Public, index: int, k: int, n: int, dtype, rng: np.random.Generator):
    """(label, args, out) with output ``k`` a view sharing memory with input ``index``
    in a non-elementwise way, or exactly (in place, when the shapes allow): shifted by
    one scalar, reversed, or either against a reversed input."""
    args = valid_args(rng, public, (n,), dtype)
    in_shape = args[index].shape
    out_shape = out_shapes(public, (n,))[k]
    in_size, out_size = args[index].size, int(np.prod(out_shape))
    for label, shift, rev_in, rev_out in [
        ("same start", 0, False, False),
        ("shifted by one scalar", 1, False, False),
        ("shifted back by one scalar", -1, False, False),
        ("out reversed", 0, False, True),
        ("input reversed", 0, True, False),
        ("out reversed, shifted", 3, False, True),
    ]:
        buf = np.zeros(max(in_size, out_size) + 16, dtype)
        region = buf[4 : 4 + in_size].reshape(in_shape)
        if rev_in:  # the values stored back to front, read through a reversed view
            region[...] = args[index][::-1]
            inp = region[::-1]
        else:
            region[...] = args[index]
            inp = region
        out = buf[4 + shift : 4 + shift + out_size].reshape(out_shape)
        yield label, with_arg(args, index, inp), out[::-1] if rev_out else out


@pytest.fixture
def watchdog():
    """A hang fails the run (with every thread's traceback) instead of blocking CI."""
    faulthandler.dump_traceback_later(180, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()

#: Parts of arguments that their function checks rather than computes with, as an
#: index into one element (its core): a homogeneous matrix's last row must be exactly
#: [0, 0, 0, 1], any other value there being refused with a ValueError (test_pose.py).
#: The sweeps that spoil arguments with NaN, infinities and extreme values leave these
#: parts as valid_args made them (``keep_checked``).
CHECKED = {("pose_from_matrix", "m"): (3, slice(None))}

#: Parts of outputs that are the same for every input, NaN included (the last row of a
#: homogeneous matrix): ``(function, output index) -> index into one element``.
CONSTANT = {("pose_to_matrix", 0): (3, slice(None))}


def keep_checked(public: Public, index: int, spoilt: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """``spoilt``, argument ``index`` of ``public``, with its CHECKED part (if it has one)
    set back to ``valid``'s."""
    part = CHECKED.get((public.name, list(public.arguments)[index]))
    if part is not None:
        spoilt[(Ellipsis,) + part] = valid[(Ellipsis,) + part]
    return spoilt


def varying(public: Public, k: int, element: np.ndarray) -> np.ndarray:
    """The components of one element of output ``k`` of ``public`` that depend on the
    input: all but its CONSTANT part."""
    part = CONSTANT.get((public.name, k))
    if part is None:
        return element
    keep = np.ones(np.shape(element), bool)
    keep[part] = False
    return np.asarray(element)[keep]
