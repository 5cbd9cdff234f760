"""PhaseFusion: text to human motion, over libphasefusion (include/phasefusion.h) with ctypes.

    import phasefusion
    model = phasefusion.Model()                       # the bundled default model
    walk = model.generate("a person walks forward", seconds=10, seed=1)
    walk.joints.shape                                 # (200, 22, 3), metres, Y up
    walk.save("walk.bvh")                             # the bytes `phasefusion generate -o walk.bvh` writes

The same request gives the same motion and the same file bytes as `phasefusion generate` and
POST /v1/generate. `python3 -m phasefusion TEXT -o OUT` is the CLI's generate. docs/library.md.
"""
from ._numpy import numpy  # first: Debian's numpy for a python3 of the same ABI that has none

del numpy


from ._errors import (BadInputError, Cancelled, Error, FileError, InternalError, LibraryNotFound, Notice,
                      UnsupportedError)
from ._model import Model, default_options, default_prompt
from ._motion import Motion

__all__ = ["Model", "Motion", "Error", "BadInputError", "FileError", "Cancelled", "InternalError",
           "UnsupportedError", "LibraryNotFound", "Notice", "default_options", "default_prompt", "version",
           "abi_version", "library_path"]


def version():
    """The library's version string (pf_version)."""
    from . import _lib

    return _lib.lib().pf_version().decode("utf-8")


def abi_version():
    """The library's ABI version (pf_abi_version); this module checks it is the one it speaks."""
    from . import _lib

    return int(_lib.lib().pf_abi_version())


def library_path():
    """The libphasefusion file this module loaded."""
    from . import _lib

    return _lib.lib().path
