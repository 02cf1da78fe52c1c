"""Type stubs for the compiled extension: every public name is a numpy gufunc.

Written by scripts/generate.py from the extension's registrations: do not edit.
Each ufunc is typed by its arity (``_GUFunc2to1``: two inputs, one output), with its
name and signature as literals, and calls typed as the façade's are: arrays of one
float dtype in, that dtype out (see quatkit._typing). The classes exist only for
type checking: at run time every ufunc is a plain numpy.ufunc.
"""

from typing import Any, Callable, Final, Generic, Literal, TypeVar, overload, type_check_only

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Unpack

from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

_Name = TypeVar("_Name", bound=str, covariant=True)
_Signature = TypeVar("_Signature", bound=str, covariant=True)

#: Argument names of each ufunc, as the façade names them in its errors.
ARGUMENTS: Final[dict[str, tuple[str, ...]]]

#: The most threads set_num_threads and QUATKIT_NUM_THREADS accept.
MAX_NUM_THREADS: Final[int]

def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...

_F = TypeVar("_F", bound=Callable[..., Any])

@type_check_only
class entry_point:  # a façade function's entry point (cpp/entry.hpp): it passes for the function
    def __call__(self, *args: Any, **kwargs: Any) -> Any: ...

def entry_point_for(
    function: _F, ufunc: np.ufunc, *, cores_only: bool = False, direct_only: bool = False, homogeneous: bool = False
) -> _F: ...
def entry_point_choosing(
    function: _F, table: dict[str, np.ufunc], *, default: str | None = None, axes_bound: float | None = None
) -> _F: ...
def direct_call(function: Callable[..., Any], /, *args: Any) -> Any: ...
def davenport_axes_fault(axes: ArrayLike, bound: float) -> tuple[str, int, float] | None: ...

# numpy.ufunc is final in numpy's stubs; numpy's own typed ufuncs subclass it all the
# same (numpy/_typing/_ufunc.pyi), and so do these.
@type_check_only
class _GUFunc(np.ufunc, Generic[_Name, _Signature]):  # type: ignore[misc]
    @property
    def __name__(self) -> _Name: ...
    @property
    def signature(self) -> _Signature: ...
    @property
    def ntypes(self) -> Literal[2]: ...
    @property
    def identity(self) -> None: ...

@type_check_only
class _TwoOutputs(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    """A gufunc that returns a pair of arrays."""

@type_check_only
class _GUFunc1to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[1]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[2]: ...
    @overload
    def __call__(self, x: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
    @overload
    def __call__(self, x: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...

@type_check_only
class _GUFunc2to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[2]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[3]: ...
    @overload
    def __call__(self, x1: NDArray[FloatT], x2: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
    @overload
    def __call__(self, x1: ArrayLike, x2: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...

@type_check_only
class _GUFunc3to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[3]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[4]: ...
    @overload
    def __call__(
        self, x1: NDArray[FloatT], x2: NDArray[FloatT], x3: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> NDArray[FloatT]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, x3: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> FloatArray: ...

@type_check_only
class _GUFunc4to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[4]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[5]: ...
    @overload
    def __call__(
        self,
        x1: NDArray[FloatT],
        x2: NDArray[FloatT],
        x3: NDArray[FloatT],
        x4: NDArray[FloatT],
        /,
        **kwargs: Unpack[KeepDtype],
    ) -> NDArray[FloatT]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, x3: ArrayLike, x4: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> FloatArray: ...

@type_check_only
class _GUFunc5to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[5]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[6]: ...
    @overload
    def __call__(
        self,
        x1: NDArray[FloatT],
        x2: NDArray[FloatT],
        x3: NDArray[FloatT],
        x4: NDArray[FloatT],
        x5: NDArray[FloatT],
        /,
        **kwargs: Unpack[KeepDtype],
    ) -> NDArray[FloatT]: ...
    @overload
    def __call__(
        self,
        x1: ArrayLike,
        x2: ArrayLike,
        x3: ArrayLike,
        x4: ArrayLike,
        x5: ArrayLike,
        /,
        **kwargs: Unpack[UFuncKeywords],
    ) -> FloatArray: ...

@type_check_only
class _GUFunc6to1(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[6]: ...
    @property
    def nout(self) -> Literal[1]: ...
    @property
    def nargs(self) -> Literal[7]: ...
    @overload
    def __call__(
        self,
        x1: NDArray[FloatT],
        x2: NDArray[FloatT],
        x3: NDArray[FloatT],
        x4: NDArray[FloatT],
        x5: NDArray[FloatT],
        x6: NDArray[FloatT],
        /,
        **kwargs: Unpack[KeepDtype],
    ) -> NDArray[FloatT]: ...
    @overload
    def __call__(
        self,
        x1: ArrayLike,
        x2: ArrayLike,
        x3: ArrayLike,
        x4: ArrayLike,
        x5: ArrayLike,
        x6: ArrayLike,
        /,
        **kwargs: Unpack[UFuncKeywords],
    ) -> FloatArray: ...

@type_check_only
class _GUFunc1to2(_TwoOutputs[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[1]: ...
    @property
    def nout(self) -> Literal[2]: ...
    @property
    def nargs(self) -> Literal[3]: ...
    @overload
    def __call__(
        self, x: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(self, x: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc2to2(_TwoOutputs[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[2]: ...
    @property
    def nout(self) -> Literal[2]: ...
    @property
    def nargs(self) -> Literal[4]: ...
    @overload
    def __call__(
        self, x1: NDArray[FloatT], x2: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> tuple[FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc3to2(_TwoOutputs[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[3]: ...
    @property
    def nout(self) -> Literal[2]: ...
    @property
    def nargs(self) -> Literal[5]: ...
    @overload
    def __call__(
        self, x1: NDArray[FloatT], x2: NDArray[FloatT], x3: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, x3: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> tuple[FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc4to2(_TwoOutputs[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[4]: ...
    @property
    def nout(self) -> Literal[2]: ...
    @property
    def nargs(self) -> Literal[6]: ...
    @overload
    def __call__(
        self,
        x1: NDArray[FloatT],
        x2: NDArray[FloatT],
        x3: NDArray[FloatT],
        x4: NDArray[FloatT],
        /,
        **kwargs: Unpack[KeepDtype],
    ) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, x3: ArrayLike, x4: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> tuple[FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc5to2(_TwoOutputs[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[5]: ...
    @property
    def nout(self) -> Literal[2]: ...
    @property
    def nargs(self) -> Literal[7]: ...
    @overload
    def __call__(
        self,
        x1: NDArray[FloatT],
        x2: NDArray[FloatT],
        x3: NDArray[FloatT],
        x4: NDArray[FloatT],
        x5: NDArray[FloatT],
        /,
        **kwargs: Unpack[KeepDtype],
    ) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self,
        x1: ArrayLike,
        x2: ArrayLike,
        x3: ArrayLike,
        x4: ArrayLike,
        x5: ArrayLike,
        /,
        **kwargs: Unpack[UFuncKeywords],
    ) -> tuple[FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc3to3(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[3]: ...
    @property
    def nout(self) -> Literal[3]: ...
    @property
    def nargs(self) -> Literal[6]: ...
    @overload
    def __call__(
        self, x1: NDArray[FloatT], x2: NDArray[FloatT], x3: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> tuple[NDArray[FloatT], NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, x3: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> tuple[FloatArray, FloatArray, FloatArray]: ...

@type_check_only
class _GUFunc2to4(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    @property
    def nin(self) -> Literal[2]: ...
    @property
    def nout(self) -> Literal[4]: ...
    @property
    def nargs(self) -> Literal[6]: ...
    @overload
    def __call__(
        self, x1: NDArray[FloatT], x2: NDArray[FloatT], /, **kwargs: Unpack[KeepDtype]
    ) -> tuple[NDArray[FloatT], NDArray[FloatT], NDArray[FloatT], NDArray[FloatT]]: ...
    @overload
    def __call__(
        self, x1: ArrayLike, x2: ArrayLike, /, **kwargs: Unpack[UFuncKeywords]
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]: ...

align_vectors: _GUFunc3to1[Literal["align_vectors"], Literal["(n,3),(n,3),(n)->(4)"]]
align_vectors_sensitivity: _GUFunc3to2[Literal["align_vectors_sensitivity"], Literal["(n,3),(n,3),(n)->(4),(3,3)"]]
angular_distance: _GUFunc2to1[Literal["angular_distance"], Literal["(4),(4)->()"]]
angular_velocity: _GUFunc3to1[Literal["angular_velocity"], Literal["(4),(4),()->(3)"]]
angular_velocity_body: _GUFunc3to1[Literal["angular_velocity_body"], Literal["(4),(4),()->(3)"]]
angular_velocity_of_track: _GUFunc2to1[Literal["angular_velocity_of_track"], Literal["(n),(n,4)->(n,3)"]]
angular_velocity_of_track_body: _GUFunc2to1[Literal["angular_velocity_of_track_body"], Literal["(n),(n,4)->(n,3)"]]
arcball: _GUFunc2to1[Literal["arcball"], Literal["(3),(3)->(4)"]]
arcball_point: _GUFunc1to1[Literal["arcball_point"], Literal["(2)->(3)"]]
canonical: _GUFunc1to1[Literal["canonical"], Literal["(4)->(4)"]]
compose_poses: _GUFunc4to2[Literal["compose_poses"], Literal["(4),(3),(4),(3)->(4),(3)"]]
conjugate: _GUFunc1to1[Literal["conjugate"], Literal["(4)->(4)"]]
dot: _GUFunc2to1[Literal["dot"], Literal["(4),(4)->()"]]
exp: _GUFunc1to1[Literal["exp"], Literal["(4)->(4)"]]
from_axis_angle: _GUFunc2to1[Literal["from_axis_angle"], Literal["(3),()->(4)"]]
from_davenport_extrinsic: _GUFunc2to1[Literal["from_davenport_extrinsic"], Literal["(3),(3,3)->(4)"]]
from_davenport_intrinsic: _GUFunc2to1[Literal["from_davenport_intrinsic"], Literal["(3),(3,3)->(4)"]]
from_dual_quaternion: _GUFunc1to2[Literal["from_dual_quaternion"], Literal["(8)->(4),(3)"]]
from_euler_xyx_extrinsic: _GUFunc1to1[Literal["from_euler_xyx_extrinsic"], Literal["(3)->(4)"]]
from_euler_xyx_intrinsic: _GUFunc1to1[Literal["from_euler_xyx_intrinsic"], Literal["(3)->(4)"]]
from_euler_xyz_extrinsic: _GUFunc1to1[Literal["from_euler_xyz_extrinsic"], Literal["(3)->(4)"]]
from_euler_xyz_intrinsic: _GUFunc1to1[Literal["from_euler_xyz_intrinsic"], Literal["(3)->(4)"]]
from_euler_xzx_extrinsic: _GUFunc1to1[Literal["from_euler_xzx_extrinsic"], Literal["(3)->(4)"]]
from_euler_xzx_intrinsic: _GUFunc1to1[Literal["from_euler_xzx_intrinsic"], Literal["(3)->(4)"]]
from_euler_xzy_extrinsic: _GUFunc1to1[Literal["from_euler_xzy_extrinsic"], Literal["(3)->(4)"]]
from_euler_xzy_intrinsic: _GUFunc1to1[Literal["from_euler_xzy_intrinsic"], Literal["(3)->(4)"]]
from_euler_yxy_extrinsic: _GUFunc1to1[Literal["from_euler_yxy_extrinsic"], Literal["(3)->(4)"]]
from_euler_yxy_intrinsic: _GUFunc1to1[Literal["from_euler_yxy_intrinsic"], Literal["(3)->(4)"]]
from_euler_yxz_extrinsic: _GUFunc1to1[Literal["from_euler_yxz_extrinsic"], Literal["(3)->(4)"]]
from_euler_yxz_intrinsic: _GUFunc1to1[Literal["from_euler_yxz_intrinsic"], Literal["(3)->(4)"]]
from_euler_yzx_extrinsic: _GUFunc1to1[Literal["from_euler_yzx_extrinsic"], Literal["(3)->(4)"]]
from_euler_yzx_intrinsic: _GUFunc1to1[Literal["from_euler_yzx_intrinsic"], Literal["(3)->(4)"]]
from_euler_yzy_extrinsic: _GUFunc1to1[Literal["from_euler_yzy_extrinsic"], Literal["(3)->(4)"]]
from_euler_yzy_intrinsic: _GUFunc1to1[Literal["from_euler_yzy_intrinsic"], Literal["(3)->(4)"]]
from_euler_zxy_extrinsic: _GUFunc1to1[Literal["from_euler_zxy_extrinsic"], Literal["(3)->(4)"]]
from_euler_zxy_intrinsic: _GUFunc1to1[Literal["from_euler_zxy_intrinsic"], Literal["(3)->(4)"]]
from_euler_zxz_extrinsic: _GUFunc1to1[Literal["from_euler_zxz_extrinsic"], Literal["(3)->(4)"]]
from_euler_zxz_intrinsic: _GUFunc1to1[Literal["from_euler_zxz_intrinsic"], Literal["(3)->(4)"]]
from_euler_zyx_extrinsic: _GUFunc1to1[Literal["from_euler_zyx_extrinsic"], Literal["(3)->(4)"]]
from_euler_zyx_intrinsic: _GUFunc1to1[Literal["from_euler_zyx_intrinsic"], Literal["(3)->(4)"]]
from_euler_zyz_extrinsic: _GUFunc1to1[Literal["from_euler_zyz_extrinsic"], Literal["(3)->(4)"]]
from_euler_zyz_intrinsic: _GUFunc1to1[Literal["from_euler_zyz_intrinsic"], Literal["(3)->(4)"]]
from_matrix: _GUFunc1to1[Literal["from_matrix"], Literal["(3,3)->(4)"]]
from_mrp: _GUFunc1to1[Literal["from_mrp"], Literal["(3)->(4)"]]
from_rotvec: _GUFunc1to1[Literal["from_rotvec"], Literal["(3)->(4)"]]
from_two_vectors: _GUFunc2to1[Literal["from_two_vectors"], Literal["(3),(3)->(4)"]]
integrate: _GUFunc3to1[Literal["integrate"], Literal["(4),(3),()->(4)"]]
integrate_body: _GUFunc3to1[Literal["integrate_body"], Literal["(4),(3),()->(4)"]]
integrate_path: _GUFunc3to1[Literal["integrate_path"], Literal["(4),(n,3),(n)->(n,4)"]]
integrate_path_body: _GUFunc3to1[Literal["integrate_path_body"], Literal["(4),(n,3),(n)->(n,4)"]]
inverse: _GUFunc1to1[Literal["inverse"], Literal["(4)->(4)"]]
inverse_transform: _GUFunc3to1[Literal["inverse_transform"], Literal["(4),(3),(3)->(3)"]]
invert_pose: _GUFunc2to2[Literal["invert_pose"], Literal["(4),(3)->(4),(3)"]]
log: _GUFunc1to1[Literal["log"], Literal["(4)->(4)"]]
magnitude: _GUFunc1to1[Literal["magnitude"], Literal["(4)->()"]]
make_continuous: _GUFunc1to1[Literal["make_continuous"], Literal["(n,4)->(n,4)"]]
mean: _GUFunc2to1[Literal["mean"], Literal["(n,4),(n)->(4)"]]
mean_pose: _GUFunc3to2[Literal["mean_pose"], Literal["(n,4),(n,3),(n)->(4),(3)"]]
multiply: _GUFunc2to1[Literal["multiply"], Literal["(4),(4)->(4)"]]
nlerp: _GUFunc3to1[Literal["nlerp"], Literal["(4),(4),()->(4)"]]
norm: _GUFunc1to1[Literal["norm"], Literal["(4)->()"]]
normalize: _GUFunc1to1[Literal["normalize"], Literal["(4)->(4)"]]
normalize_dual_quaternion: _GUFunc1to1[Literal["normalize_dual_quaternion"], Literal["(8)->(8)"]]
pose_exp: _GUFunc1to2[Literal["pose_exp"], Literal["(6)->(4),(3)"]]
pose_from_matrix: _GUFunc1to2[Literal["pose_from_matrix"], Literal["(4,4)->(4),(3)"]]
pose_log: _GUFunc2to1[Literal["pose_log"], Literal["(4),(3)->(6)"]]
pose_power: _GUFunc3to2[Literal["pose_power"], Literal["(4),(3),()->(4),(3)"]]
pose_to_matrix: _GUFunc2to1[Literal["pose_to_matrix"], Literal["(4),(3)->(4,4)"]]
power: _GUFunc2to1[Literal["power"], Literal["(4),()->(4)"]]
reduce: _GUFunc3to1[Literal["reduce"], Literal["(4),(l,4),(r,4)->(4)"]]
reduce_indices: _GUFunc3to3[Literal["reduce_indices"], Literal["(4),(l,4),(r,4)->(4),(),()"]]
rotate: _GUFunc2to1[Literal["rotate"], Literal["(4),(3)->(3)"]]
sclerp: _GUFunc5to2[Literal["sclerp"], Literal["(4),(3),(4),(3),()->(4),(3)"]]
similarity: _GUFunc2to1[Literal["similarity"], Literal["(4),(4)->()"]]
skin: _GUFunc5to1[Literal["skin"], Literal["(b,4),(b,3),(k),(k),(3)->(3)"]]
skin_linear: _GUFunc5to1[Literal["skin_linear"], Literal["(b,4),(b,3),(k),(k),(3)->(3)"]]
slerp: _GUFunc3to1[Literal["slerp"], Literal["(4),(4),()->(4)"]]
slerp_spins: _GUFunc4to1[Literal["slerp_spins"], Literal["(4),(4),(),()->(4)"]]
spline_coefficients: _GUFunc2to4[Literal["spline_coefficients"], Literal["(n),(n,4)->(n,3),(n,3),(n,3),()"]]
squad: _GUFunc5to1[Literal["squad"], Literal["(4),(4),(4),(4),()->(4)"]]
squad_control: _GUFunc3to1[Literal["squad_control"], Literal["(4),(4),(4)->(4)"]]
swing_twist: _GUFunc2to2[Literal["swing_twist"], Literal["(4),(3)->(4),(4)"]]
to_axis_angle: _GUFunc1to2[Literal["to_axis_angle"], Literal["(4)->(3),()"]]
to_davenport_extrinsic: _GUFunc2to1[Literal["to_davenport_extrinsic"], Literal["(4),(3,3)->(3)"]]
to_davenport_intrinsic: _GUFunc2to1[Literal["to_davenport_intrinsic"], Literal["(4),(3,3)->(3)"]]
to_dual_quaternion: _GUFunc2to1[Literal["to_dual_quaternion"], Literal["(4),(3)->(8)"]]
to_euler_xyx_extrinsic: _GUFunc1to1[Literal["to_euler_xyx_extrinsic"], Literal["(4)->(3)"]]
to_euler_xyx_intrinsic: _GUFunc1to1[Literal["to_euler_xyx_intrinsic"], Literal["(4)->(3)"]]
to_euler_xyz_extrinsic: _GUFunc1to1[Literal["to_euler_xyz_extrinsic"], Literal["(4)->(3)"]]
to_euler_xyz_intrinsic: _GUFunc1to1[Literal["to_euler_xyz_intrinsic"], Literal["(4)->(3)"]]
to_euler_xzx_extrinsic: _GUFunc1to1[Literal["to_euler_xzx_extrinsic"], Literal["(4)->(3)"]]
to_euler_xzx_intrinsic: _GUFunc1to1[Literal["to_euler_xzx_intrinsic"], Literal["(4)->(3)"]]
to_euler_xzy_extrinsic: _GUFunc1to1[Literal["to_euler_xzy_extrinsic"], Literal["(4)->(3)"]]
to_euler_xzy_intrinsic: _GUFunc1to1[Literal["to_euler_xzy_intrinsic"], Literal["(4)->(3)"]]
to_euler_yxy_extrinsic: _GUFunc1to1[Literal["to_euler_yxy_extrinsic"], Literal["(4)->(3)"]]
to_euler_yxy_intrinsic: _GUFunc1to1[Literal["to_euler_yxy_intrinsic"], Literal["(4)->(3)"]]
to_euler_yxz_extrinsic: _GUFunc1to1[Literal["to_euler_yxz_extrinsic"], Literal["(4)->(3)"]]
to_euler_yxz_intrinsic: _GUFunc1to1[Literal["to_euler_yxz_intrinsic"], Literal["(4)->(3)"]]
to_euler_yzx_extrinsic: _GUFunc1to1[Literal["to_euler_yzx_extrinsic"], Literal["(4)->(3)"]]
to_euler_yzx_intrinsic: _GUFunc1to1[Literal["to_euler_yzx_intrinsic"], Literal["(4)->(3)"]]
to_euler_yzy_extrinsic: _GUFunc1to1[Literal["to_euler_yzy_extrinsic"], Literal["(4)->(3)"]]
to_euler_yzy_intrinsic: _GUFunc1to1[Literal["to_euler_yzy_intrinsic"], Literal["(4)->(3)"]]
to_euler_zxy_extrinsic: _GUFunc1to1[Literal["to_euler_zxy_extrinsic"], Literal["(4)->(3)"]]
to_euler_zxy_intrinsic: _GUFunc1to1[Literal["to_euler_zxy_intrinsic"], Literal["(4)->(3)"]]
to_euler_zxz_extrinsic: _GUFunc1to1[Literal["to_euler_zxz_extrinsic"], Literal["(4)->(3)"]]
to_euler_zxz_intrinsic: _GUFunc1to1[Literal["to_euler_zxz_intrinsic"], Literal["(4)->(3)"]]
to_euler_zyx_extrinsic: _GUFunc1to1[Literal["to_euler_zyx_extrinsic"], Literal["(4)->(3)"]]
to_euler_zyx_intrinsic: _GUFunc1to1[Literal["to_euler_zyx_intrinsic"], Literal["(4)->(3)"]]
to_euler_zyz_extrinsic: _GUFunc1to1[Literal["to_euler_zyz_extrinsic"], Literal["(4)->(3)"]]
to_euler_zyz_intrinsic: _GUFunc1to1[Literal["to_euler_zyz_intrinsic"], Literal["(4)->(3)"]]
to_matrix: _GUFunc1to1[Literal["to_matrix"], Literal["(4)->(3,3)"]]
to_mrp: _GUFunc1to1[Literal["to_mrp"], Literal["(4)->(3)"]]
to_rotvec: _GUFunc1to1[Literal["to_rotvec"], Literal["(4)->(3)"]]
track_cubic: _GUFunc6to1[Literal["track_cubic"], Literal["(n),(n,4),(n,3),(n,3),(n,3),()->(4)"]]
track_cubic_acceleration: _GUFunc5to1[Literal["track_cubic_acceleration"], Literal["(n),(n,3),(n,3),(n,3),()->(3)"]]
track_cubic_rate: _GUFunc5to1[Literal["track_cubic_rate"], Literal["(n),(n,3),(n,3),(n,3),()->(3)"]]
track_nlerp: _GUFunc3to1[Literal["track_nlerp"], Literal["(n),(n,4),()->(4)"]]
track_nlerp_acceleration: _GUFunc3to1[Literal["track_nlerp_acceleration"], Literal["(n),(n,4),()->(3)"]]
track_nlerp_rate: _GUFunc3to1[Literal["track_nlerp_rate"], Literal["(n),(n,4),()->(3)"]]
track_sclerp: _GUFunc4to2[Literal["track_sclerp"], Literal["(n),(n,4),(n,3),()->(4),(3)"]]
track_slerp: _GUFunc3to1[Literal["track_slerp"], Literal["(n),(n,4),()->(4)"]]
track_slerp_acceleration: _GUFunc3to1[Literal["track_slerp_acceleration"], Literal["(n),(n,4),()->(3)"]]
track_slerp_and_lerp: _GUFunc4to2[Literal["track_slerp_and_lerp"], Literal["(n),(n,4),(n,3),()->(4),(3)"]]
track_slerp_rate: _GUFunc3to1[Literal["track_slerp_rate"], Literal["(n),(n,4),()->(3)"]]
track_squad: _GUFunc4to1[Literal["track_squad"], Literal["(n),(n,4),(n,4),()->(4)"]]
track_squad_rate: _GUFunc4to1[Literal["track_squad_rate"], Literal["(n),(n,4),(n,4),()->(3)"]]
transform: _GUFunc3to1[Literal["transform"], Literal["(4),(3),(3)->(3)"]]
