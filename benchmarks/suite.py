"""What every benchmark case is made of: seeded inputs, the peers' calls and the Case class.

A case is a class in one of the family files (``bench_algebra.py``, ``bench_rotation.py``,
...) laid out as asv lays out a benchmark: ``params`` and ``param_names`` (N, dtype),
``setup(n, dtype)`` and ``time_*`` methods, so that ``asv run`` can time it on its own.
The class also names what the main job (``python -m benchmarks.run``) pairs it with: the
quatkit ufunc, the pure-NumPy baseline, the SciPy and numpy-quaternion peers, and which
project target applies (``benchmarks/targets.py``).

asv times every function or method whose name starts with ``time_``, ``track_``,
``mem_``, ``peakmem_`` or ``timeraw_`` in every module under benchmarks/, and skips
names starting with ``_`` and abstract classes; nothing else here may carry those
prefixes.
"""

from __future__ import annotations

import abc
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

try:
    from scipy.spatial.transform import Rotation
except ImportError:  # SciPy is optional: its peer calls are dropped
    Rotation = None

try:
    import quaternion as npq  # numpy-quaternion
except ImportError:
    npq = None

#: The batch sizes and dtypes of the full table (asv's parameter grid, the main job's default).
SIZES = [1, 10**2, 10**4, 10**6, 10**7]
DTYPES = ["float32", "float64"]


def as_tuple(result) -> tuple:
    """A ufunc's outputs as a tuple, whether it has one or several."""
    return result if isinstance(result, tuple) else (result,)


# --------------------------------------------------------------------------- inputs


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class Samples:
    """Seeded inputs for one batch size N and one dtype.

    Every array is drawn in float64 from np.random.default_rng((0, stream)), one
    stream per kind and slot, so float32 and float64 runs see the same values and a
    case's inputs do not depend on which other cases run. The draws and their casts
    are kept in `shared` (one dict per N, shared by all cases and both dtypes), and
    above UNIQUE_DRAWS elements the first UNIQUE_DRAWS repeat: a period of 10⁶
    elements (tens of MB) is far beyond what caches or branch predictors could
    exploit, and drawing each element afresh would cost more than timing the kernels.

    Inputs made with a family's baselines (rotation matrices, smooth track keys) are
    drawn in that family's file through `array`: this module, which every family
    imports, imports none of them.
    """

    UNIQUE_DRAWS = 10**6

    def __init__(self, n: int, dtype, shared: dict | None = None):
        self.n, self.dtype = n, np.dtype(dtype)
        self.shared = {} if shared is None else shared

    def array64(self, kind: str, slot: int, draw: Callable[[np.random.Generator, int], np.ndarray], batch=True):
        """The float64 `kind` array of `slot`, drawn once by draw(rng, count) with
        count = min(N, UNIQUE_DRAWS). `batch=False` for a single element (its shape
        does not depend on N)."""
        key = (kind, slot)
        if key not in self.shared:
            stream = zlib.crc32(f"{kind} {slot}".encode())
            array = draw(np.random.default_rng((0, stream)), min(self.n, self.UNIQUE_DRAWS))
            if batch and self.n > self.UNIQUE_DRAWS:
                array = np.resize(array, (self.n,) + array.shape[1:])  # repeats whole elements
            self.shared[key] = array
        return self.shared[key]

    def array(self, kind: str, slot: int, draw, batch=True):
        """The `kind` array of `slot` in this dtype: array64's, cast once."""
        typed_key = (kind, slot, self.dtype.str)
        if typed_key not in self.shared:
            self.shared[typed_key] = self.array64(kind, slot, draw, batch).astype(self.dtype, copy=False)
        return self.shared[typed_key]

    def quaternions(self, slot=0):
        """N unit quaternions, uniform over rotations (normalized Gaussians), either sign."""
        return self.array("unit quaternions", slot, lambda rng, n: _unit(rng.standard_normal((n, 4))))

    def one_quaternion(self, slot=0):
        """A single unit quaternion, shape (4,), broadcast against N points."""
        return self.array("one quaternion", slot, lambda rng, n: _unit(rng.standard_normal(4)), batch=False)

    def general_quaternions(self, slot=0):
        """Non-unit quaternions (Gaussian components) for the algebra of exp and log."""
        return self.array("general quaternions", slot, lambda rng, n: rng.standard_normal((n, 4)))

    def points(self, slot=0):
        return self.array("points", slot, lambda rng, n: rng.standard_normal((n, 3)))

    def one_point(self, slot=0):
        return self.array("one point", slot, lambda rng, n: rng.standard_normal(3), batch=False)

    def unit_vectors(self, slot=0):
        return self.array("unit vectors", slot, lambda rng, n: _unit(rng.standard_normal((n, 3))))

    def uniform(self, low, high, slot=0):
        return self.array(f"uniform {low} {high}", slot, lambda rng, n: rng.uniform(low, high, n))

    def rotation_vectors(self, slot=0):
        """Unit axis times an angle in (0, π): the rotation vectors both libraries agree on."""
        def draw(rng, n):
            return _unit(rng.standard_normal((n, 3))) * rng.uniform(0, np.pi, (n, 1))
        return self.array("rotation vectors", slot, draw)

    def euler_angles(self, slot=0):
        """(roll, pitch, yaw) in (−π, π) × (−π/2, π/2) × (−π, π): to_euler's own ranges."""
        def draw(rng, n):
            return np.stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi / 2, np.pi / 2, n),
                             rng.uniform(-np.pi, np.pi, n)], axis=-1)
        return self.array("euler angles", slot, draw)


# --------------------------------------------------------------------------- peers


@dataclass(frozen=True)
class Peer:
    """Another library's way to do a case's operation.

    `run` is timed on the output of `prepare`, which is not: `prepare` turns our
    [x, y, z, w] arrays into the storage the library's users already hold (for
    numpy-quaternion its own quaternion dtype, scalar first, float64 only). Work a
    user of the library must do on every call with arrays (building SciPy's Rotation
    object, converting back to an array) is inside `run` and is timed. `result` turns
    the output back into ours for the comparison with the baseline (untimed).

    `float64_only`: the library computes in float64 whatever it is given, so the main
    job times it once per N (on float64 inputs), and that time stands for both dtypes.
    """

    name: str
    run: Callable
    prepare: Callable = lambda *args: args
    result: Callable = lambda out: out
    float64_only: bool = True

    @property
    def method(self) -> str:
        """The case's asv method that times this peer: time_scipy, time_numpy_quaternion."""
        return "time_" + self.name.replace("-", "_")


def scipy_peer(run) -> list[Peer]:
    """SciPy's Rotation, scalar-last like us (its default); from_quat normalizes and is
    part of the timed call, as it is for any user starting from an array."""
    return [Peer("scipy", run)] if Rotation is not None else []


def to_npq(a):
    """[x, y, z, w] float arrays as numpy-quaternion's quaternion dtype ([w, x, y, z])."""
    return npq.as_quat_array(np.ascontiguousarray(np.asarray(a, dtype=np.float64)[..., [3, 0, 1, 2]]))


def from_npq(a):
    return npq.as_float_array(a)[..., [1, 2, 3, 0]]


def npq_peer(run, quaternion_args=(0,), quaternion_result=True, result=None) -> list[Peer]:
    """numpy-quaternion, on inputs already in its quaternion dtype (the arguments at
    `quaternion_args`; the others as float64, its only precision). `result` overrides
    the conversion of its output for the comparison."""
    if npq is None:
        return []

    def prepare(*args):
        return tuple(to_npq(a) if i in quaternion_args else np.asarray(a, dtype=np.float64)
                     for i, a in enumerate(args))

    if result is None:
        result = from_npq if quaternion_result else (lambda out: out)
    return [Peer("numpy-quaternion", run, prepare, result)]


# --------------------------------------------------------------------------- cases


def _peer_timer(index: int):
    def timer(self, n, dtype):
        peer = self.peers[index]
        peer.run(*self.prepared[peer.name])
    return timer


class Case(abc.ABC):
    """One row family of the table: a quatkit kernel on one kind of input.

    A subclass sets the class attributes below and `inputs`; every peer it lists gets
    an asv method of its own (Peer.method). asv calls setup(n, dtype) and then the
    time_* methods; the main job reads the same attributes and does its own sampling
    (benchmarks/harness.py), pairing quatkit with the copy limit, the baseline and the
    peers.
    """

    params = [SIZES, DTYPES]
    param_names = ["N", "dtype"]

    #: Row label in the table, unique: the op, then what sets the case apart in brackets.
    name: str
    #: The ufunc's name in quatkit.ufuncs (and the façade function's).
    kernel: str
    #: The pure-NumPy version, same arguments as the ufunc (a staticmethod).
    baseline: Callable
    #: "NumPy, unit inputs": the lean version someone who knows the inputs are valid
    #: (unit quaternions where the kernel takes rotations) would write, none of the
    #: baseline's care for zero, tiny angles or scale (a staticmethod), or None.
    unit_baseline: Callable | None = None
    peers: list[Peer] = []
    #: Quaternion outputs that stand for a rotation (constructors) are compared up to
    #: sign; the algebra's outputs have a defined sign and are compared as they are.
    rotation_valued = False
    #: Which of the project's targets applies: "memory" (a fraction of the copy limit),
    #: "transcendental" (speed-ups over NumPy and the best peer), "skinning" (the
    #: speed-up over NumPy), "scipy" (the speed-up over SciPy) or None.
    target: str | None = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for index, peer in enumerate(cls.peers):
            setattr(cls, peer.method, _peer_timer(index))

    @abc.abstractmethod
    def inputs(self, samples: Samples) -> tuple:
        """The ufunc's arguments, drawn from `samples`."""

    @property
    def op(self) -> str:
        """The name without the bracketed detail: "rotate" for "rotate (one q)"."""
        return self.name.split(" (")[0]

    def facade(self, facade) -> Callable | None:
        """The façade's call on the ufunc's arguments (`inputs`), or None where the façade
        has none: by default its function of the ufunc's name."""
        return getattr(facade, self.kernel, None)

    def ufunc(self):
        """quatkit's ufunc; NotImplementedError (asv: skip) where quatkit lacks it."""
        from quatkit import ufuncs

        if not hasattr(ufuncs, self.kernel):
            raise NotImplementedError(f"quatkit has no ufunc {self.kernel}")
        return getattr(ufuncs, self.kernel)

    def setup(self, n, dtype):
        self.kernel_ufunc = self.ufunc()
        self.args = self.inputs(Samples(n, dtype))
        self.out = tuple(np.empty_like(o) for o in as_tuple(self.kernel_ufunc(*self.args)))
        self.prepared = {peer.name: peer.prepare(*self.args) for peer in self.peers}

    def time_quatkit(self, n, dtype):
        """Into preallocated outputs (out=): the kernel's own throughput."""
        self.kernel_ufunc(*self.args, out=self.out)

    def time_quatkit_allocating(self, n, dtype):
        """Allocating its result, as a user's call does (and the baseline and peers do)."""
        self.kernel_ufunc(*self.args)

    def time_numpy(self, n, dtype):
        self.baseline(*self.args)
