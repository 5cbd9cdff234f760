"""The ctypes layer over libphasefusion (include/phasefusion.h): finding and loading the library,
the two caller-filled structs, every function's signature, and status codes turned into exceptions.

The structs mirror the header field for field; their sizes go into `struct_size`, so a newer
library reads only what this module fills (the header's ABI rule). tests/python checks the
layout against the header compiled by a C compiler.
"""
import ctypes
import ctypes.util
import os
import threading

from ._errors import error_for_status

# The ABI this module was written against (PF_ABI_VERSION in the header).
ABI_VERSION = 1
_SONAME = "libphasefusion.so.0"

PF_OK = 0
FORMAT_JSON, FORMAT_BVH, FORMAT_NPY, FORMAT_GLB = 0, 1, 2, 3

ProgressFn = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_int)


class Prompt(ctypes.Structure):
    """pf_prompt."""

    _fields_ = [
        ("struct_size", ctypes.c_size_t),
        ("text", ctypes.c_char_p),
        ("seconds", ctypes.c_double),
        ("frames", ctypes.c_int32),
        ("has_seed", ctypes.c_int32),
        ("seed", ctypes.c_uint64),
        ("guidance", ctypes.c_double),
        ("blend_frames", ctypes.c_int32),
        ("mix_text", ctypes.c_char_p),
        ("mix_weight", ctypes.c_double),
    ]


class Options(ctypes.Structure):
    """pf_options."""

    _fields_ = [
        ("struct_size", ctypes.c_size_t),
        ("fps", ctypes.c_double),
        ("tempo", ctypes.c_double),
        ("seed", ctypes.c_uint64),
        ("guidance", ctypes.c_double),
        ("steps", ctypes.c_int32),
        ("blend_frames", ctypes.c_int32),
        ("loop", ctypes.c_int32),
        ("in_place", ctypes.c_int32),
        ("cleanup", ctypes.c_int32),
        ("threads", ctypes.c_int32),
        ("start_pose", ctypes.POINTER(ctypes.c_float)),
        ("start_pose_dim", ctypes.c_int32),
        ("progress", ProgressFn),
        ("progress_user_data", ctypes.c_void_p),
    ]


_c = ctypes
_MODEL_P = _c.c_void_p
_RESULT_P = _c.c_void_p

# name: (restype, argtypes)
_SIGNATURES = {
    "pf_abi_version": (_c.c_uint32, []),
    "pf_version": (_c.c_char_p, []),
    "pf_last_error": (_c.c_char_p, []),
    "pf_options_init": (_c.c_int, [_c.POINTER(Options), _c.c_size_t]),
    "pf_prompt_init": (_c.c_int, [_c.POINTER(Prompt), _c.c_size_t]),
    "pf_model_load": (_c.c_int, [_c.c_char_p, _c.POINTER(_MODEL_P)]),
    "pf_model_free": (None, [_MODEL_P]),
    "pf_model_name": (_c.c_char_p, [_MODEL_P]),
    "pf_model_digest": (_c.c_char_p, [_MODEL_P]),
    "pf_model_feature_dim": (_c.c_int32, [_MODEL_P]),
    "pf_generate": (_c.c_int, [_MODEL_P, _c.POINTER(Prompt), _c.c_size_t, _c.POINTER(Options),
                               _c.POINTER(_RESULT_P)]),
    "pf_generate_json": (_c.c_int, [_MODEL_P, _c.c_char_p, ProgressFn, _c.c_void_p, _c.POINTER(_RESULT_P)]),
    "pf_result_free": (None, [_RESULT_P]),
    "pf_result_frames": (_c.c_int32, [_RESULT_P]),
    "pf_result_joint_count": (_c.c_int32, [_RESULT_P]),
    "pf_result_fps": (_c.c_double, [_RESULT_P]),
    "pf_result_joints": (_c.POINTER(_c.c_float), [_RESULT_P]),
    "pf_result_root": (_c.POINTER(_c.c_float), [_RESULT_P]),
    "pf_result_local_rotations": (_c.POINTER(_c.c_float), [_RESULT_P]),
    "pf_result_rest_offsets": (_c.POINTER(_c.c_float), [_RESULT_P]),
    "pf_result_parents": (_c.POINTER(_c.c_int32), [_RESULT_P]),
    "pf_result_joint_name": (_c.c_char_p, [_RESULT_P, _c.c_int32]),
    "pf_result_contacts": (_c.POINTER(_c.c_uint8), [_RESULT_P]),
    "pf_result_segment_count": (_c.c_int32, [_RESULT_P]),
    "pf_result_segment": (_c.c_int, [_RESULT_P, _c.c_int32, _c.POINTER(_c.c_int32), _c.POINTER(_c.c_int32),
                                     _c.POINTER(_c.c_char_p)]),
    "pf_result_file": (_c.c_int, [_RESULT_P, _c.c_int, _c.POINTER(_c.c_void_p), _c.POINTER(_c.c_size_t)]),
    "pf_result_file_default": (_c.c_int, [_RESULT_P, _c.POINTER(_c.c_void_p), _c.POINTER(_c.c_size_t)]),
}

# Added to the header after ABI 1's first functions: used where the library has them (has()),
# with a fallback in Python where it has not.
_OPTIONAL_SIGNATURES = {
    "pf_result_side_file": (_c.c_int, [_RESULT_P, _c.c_char_p, _c.POINTER(_c.c_void_p), _c.POINTER(_c.c_size_t)]),
    "pf_result_notice_count": (_c.c_int32, [_RESULT_P]),
    "pf_result_notice": (_c.c_char_p, [_RESULT_P, _c.c_int32]),
}

_here = os.path.dirname(os.path.abspath(__file__))


def candidates():
    """Where the library is looked for, in order: $PHASEFUSION_LIBRARY; the path the build or
    `cmake --install` wrote into _location.py; the build tree (build/python/phasefusion ->
    build/) and an install prefix (PREFIX/lib/pythonX.Y/.../phasefusion -> PREFIX/lib) relative to
    this file; from the source tree's python/phasefusion, the default build/; then the dynamic
    linker's search (ctypes.util.find_library)."""
    out = []
    env = os.environ.get("PHASEFUSION_LIBRARY")
    if env:
        return [env]  # an explicit choice: no silent fallback to another copy
    try:
        from . import _location  # written by python/CMakeLists.txt; absent in the source tree

        out.append(_location.LIBRARY)
    except ImportError:
        pass
    up = _here
    for _ in range(4):
        up = os.path.dirname(up)
        out.append(os.path.join(up, _SONAME))
        out.append(os.path.join(up, "lib", _SONAME))
    # The source tree's python/phasefusion (PYTHONPATH=python): the default build folder beside it.
    source_root = os.path.dirname(os.path.dirname(_here))
    if os.path.exists(os.path.join(source_root, "include", "phasefusion.h")):
        out.append(os.path.join(source_root, "build", _SONAME))
    found = ctypes.util.find_library("phasefusion")
    if found:
        out.append(found)
    return list(dict.fromkeys(out))  # each once, first place kept


_lock = threading.Lock()
_lib = None


def lib():
    """The loaded library (loaded on first use, so `import phasefusion` works without it)."""
    global _lib
    if _lib is not None:
        return _lib
    with _lock:
        if _lib is None:
            _lib = _load()
    return _lib


def _load():
    from ._errors import LibraryNotFound

    tried = []
    for path in candidates():
        # A bare name (find_library's answer) goes to the dynamic linker; a path must exist.
        if os.sep in path and not os.path.exists(path):
            tried.append(path + " (absent)")
            continue
        try:
            handle = ctypes.CDLL(path)
        except OSError as e:
            tried.append(f"{path} ({e})")
            continue
        for name, (restype, argtypes) in _SIGNATURES.items():
            try:
                fn = getattr(handle, name)
            except AttributeError:
                raise LibraryNotFound(f"{path}: no symbol {name}: a library older than this module") from None
            fn.restype = restype
            fn.argtypes = argtypes
        handle.optional = set()
        for name, (restype, argtypes) in _OPTIONAL_SIGNATURES.items():
            fn = getattr(handle, name, None)
            if fn is not None:
                fn.restype = restype
                fn.argtypes = argtypes
                handle.optional.add(name)
        abi = handle.pf_abi_version()
        if abi != ABI_VERSION:
            raise LibraryNotFound(f"{path}: ABI version {abi}, this module speaks {ABI_VERSION}")
        handle.path = path
        return handle
    raise LibraryNotFound(
        "libphasefusion not found (build it: cmake --build build --target <the library>; or set "
        "PHASEFUSION_LIBRARY=/path/to/libphasefusion.so.0); tried: " + "; ".join(tried))


def has(name):
    """Whether the loaded library has the optional function `name`."""
    return name in lib().optional


def last_error():
    msg = lib().pf_last_error()
    return msg.decode("utf-8", "replace") if msg else ""


def check(status, what=None):
    """Raise the exception for a failed pf_status with pf_last_error()'s message (read at once, on
    the thread that made the call, as the header requires)."""
    if status == PF_OK:
        return
    message = last_error() or f"{what or 'call'} failed with status {status}"
    raise error_for_status(status, message)
