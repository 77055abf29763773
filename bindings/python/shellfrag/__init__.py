"""libshellfrag from Python: fragmentation of brittle closed shells (ctypes binding).

The library is found through $SHELLFRAG_LIBRARY, beside this package, in the repository's
build tree, or as the system library. numpy is optional: with it, arrays are read-only
zero-copy ndarrays; without it, read-only memoryviews.
"""
from ._arrays import HAVE_NUMPY
from ._errors import (Canceled, FileError, FormatError, HullError, InternalError,
                      InvalidArgument, NotFound, OutOfMemory, OutOfRange, ShellfragError,
                      StateError, UnstableTimeStep, VersionMismatch)
from ._lib import lib as _cdll, path as library_path
from .mesh import Mesh, mesh_options
from .simulation import Progress, Simulation, sim_options
from .fragments import Fragments, frags_options
from .breakup import Breakup, breakup_options, rectangle
from .image import Image, Scan, image_options
from .ensemble import Ensemble
from .sweep import Sweep, SweepResult
from . import stats

__version__ = _cdll.sf_version_string().decode()
