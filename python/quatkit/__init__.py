"""quatkit: batch quaternion rotation kernels as numpy generalized ufuncs.

Quaternions are the last axis of an array, ``[x, y, z, w]`` (scalar last);
rotations are active and right-handed; ``q`` and ``-q`` are the same rotation;
poses (rigid transforms) are pairs ``(q, t)``, the rotation first.
Every function broadcasts like a numpy ufunc and takes the ufunc keywords.
"""

# Each family module's __all__ is its public functions; quatkit re-exports them all.
from . import algebra, convert, euler, groups, interpolation, motion, pose, rotation, threads, ufuncs
from ._version import __version__
from .algebra import *  # noqa: F403
from .convert import *  # noqa: F403
from .euler import *  # noqa: F403
from .groups import *  # noqa: F403
from .interpolation import *  # noqa: F403
from .motion import *  # noqa: F403
from .pose import *  # noqa: F403
from .rotation import *  # noqa: F403
from .threads import *  # noqa: F403

__all__ = ["__version__", "ufuncs"]
__all__ += algebra.__all__
__all__ += convert.__all__
__all__ += interpolation.__all__
__all__ += motion.__all__
__all__ += rotation.__all__
__all__ += pose.__all__
__all__ += threads.__all__
__all__ += euler.__all__
__all__ += groups.__all__
