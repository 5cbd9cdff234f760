"""Motion: a generated take, its arrays copied out of the library's borrowed ones into numpy,
and its files (the bytes `phasefusion generate -o OUT.<ext>` writes)."""
import ctypes
import io
import os
import threading

import numpy as np

from . import _lib
from ._errors import BadInputError
from ._files import format_for_path, side_json, write_atomic

_FORMAT_CODES = {"json": _lib.FORMAT_JSON, "bvh": _lib.FORMAT_BVH, "npy": _lib.FORMAT_NPY,
                 "glb": _lib.FORMAT_GLB}


def _copy(ptr, shape, dtype):
    """A numpy copy of a borrowed C array (None for a NULL pointer)."""
    if not ptr:
        return None
    n = int(np.prod(shape))
    if n == 0:
        return np.zeros(shape, dtype=dtype)
    return np.ctypeslib.as_array(ptr, shape=(n,)).astype(dtype, copy=True).reshape(shape)


class Motion:
    """A generated take.

    Arrays (numpy copies, yours to keep and change):
      joints           [T, 22, 3] float32, metres, Y up: the joints of the .json output
      root             [T, 3] float32: the pelvis each frame
      local_rotations  [T, 22, 4] float32 quaternions (w, x, y, z), each joint relative to its
                       parent from the rest pose (the root's in world axes): the BVH's rotations
      rest_offsets     [22, 3] float32 metres from each joint's parent (row 0 zero)
      parents          [22] int32 (-1 for the root)
      contacts         [T, 4] uint8 foot contacts (left ankle, left toe, right ankle, right toe),
                       or None without the clean-up
    Also joint_names (list of str), segments (list of (start_frame, end_frame, text), frames
    [start, end)), fps (float), n_frames (T, also len(motion)), notices (list of str: what the
    CLI warns about, such as words the model does not know).

    Files, as bytes: bvh(), json(), npy(), glb(), file(fmt), side_file(name); save(path) picks
    the format by extension.
    The library makes each file on first request and keeps it, so the Motion holds the C result
    until close() (or garbage collection).
    """

    def __init__(self, result, model):
        lib = _lib.lib()
        self._result = result
        self._model = model  # the result came from this model: keep it loaded while we exist
        self._lock = threading.Lock()
        try:
            self._copy_out(lib, result)
        except BaseException:
            self._result = None
            lib.pf_result_free(result)
            raise
        self._features = None

    def _copy_out(self, lib, result):
        t = lib.pf_result_frames(result)
        j = lib.pf_result_joint_count(result)
        self.n_frames = t
        self.fps = float(lib.pf_result_fps(result))
        self.joints = _copy(lib.pf_result_joints(result), (t, j, 3), np.float32)
        self.root = _copy(lib.pf_result_root(result), (t, 3), np.float32)
        self.local_rotations = _copy(lib.pf_result_local_rotations(result), (t, j, 4), np.float32)
        self.rest_offsets = _copy(lib.pf_result_rest_offsets(result), (j, 3), np.float32)
        self.parents = _copy(lib.pf_result_parents(result), (j,), np.int32)
        self.contacts = _copy(lib.pf_result_contacts(result), (t, 4), np.uint8)
        self.joint_names = [lib.pf_result_joint_name(result, i).decode("utf-8") for i in range(j)]
        self.segments = []
        for i in range(lib.pf_result_segment_count(result)):
            start, end, text = ctypes.c_int32(), ctypes.c_int32(), ctypes.c_char_p()
            _lib.check(lib.pf_result_segment(result, i, ctypes.byref(start), ctypes.byref(end),
                                             ctypes.byref(text)), "pf_result_segment")
            self.segments.append((start.value, end.value, text.value.decode("utf-8")))
        # What the CLI warns about (words the model does not know); generate() warns with them.
        self.notices = []
        if _lib.has("pf_result_notice_count"):
            self.notices = [lib.pf_result_notice(result, i).decode("utf-8", "replace")
                            for i in range(lib.pf_result_notice_count(result))]

    def __len__(self):
        return self.n_frames

    def __repr__(self):
        texts = ", ".join(repr(s[2]) for s in self.segments)
        return f"<phasefusion.Motion {self.n_frames} frames at {self.fps:g} fps: {texts}>"

    # Files.
    def _bytes(self, call, *args):
        data, size = ctypes.c_void_p(), ctypes.c_size_t()
        with self._lock:
            if self._result is None:
                raise ValueError("this Motion was closed")
            _lib.check(call(self._result, *args, ctypes.byref(data), ctypes.byref(size)), call.__name__)
            return ctypes.string_at(data, size.value) if size.value else b""

    def file(self, fmt=None):
        """A file's bytes: fmt "json", "bvh", "npy" or "glb" (glTF 2.0 binary); None: the format the
        request asked for (generate_json's "format"; JSON for generate)."""
        lib = _lib.lib()
        if fmt is None:
            return self._bytes(lib.pf_result_file_default)
        if fmt not in _FORMAT_CODES:
            raise BadInputError(f"format: '{fmt}' is none of {', '.join(_FORMAT_CODES)}")
        return self._bytes(lib.pf_result_file, _FORMAT_CODES[fmt])

    def side_file(self, output_name):
        """The side file `generate -o OUT.bvh` writes beside a BVH or npy (OUT.bvh.json: the
        provenance, the segments and output_name, the main file's name), as bytes."""
        if _lib.has("pf_result_side_file"):
            return self._bytes(_lib.lib().pf_result_side_file, os.fsencode(output_name))
        return side_json(self.json(), output_name)  # a library without it: the same bytes, rebuilt

    def bvh(self):
        """The BVH file: SMPL-22 skeleton, centimetres, Y up, root motion."""
        return self.file("bvh")

    def json(self):
        """The viewer's joints JSON (docs/formats.md), UTF-8 bytes: json.loads() takes them."""
        return self.file("json")

    def npy(self):
        """The raw 263-d features [T, 263] as an .npy file."""
        return self.file("npy")

    def glb(self):
        """glTF 2.0 binary: the BVH's skeleton and rotations in metres, one skin, one animation."""
        return self.file("glb")

    @property
    def features(self):
        """The raw features [T, 263] float32 (from the npy file); its last row is a start_pose."""
        if self._features is None:
            self._features = np.load(io.BytesIO(self.npy()), allow_pickle=False)
        return self._features

    def save(self, path, sidecar=True):
        """Write the file `phasefusion generate -o PATH` writes, the format by extension (.bvh,
        .json, .npy, .glb), atomically; with sidecar, all but a .json also get PATH.json with the
        provenance, as the CLI writes. Returns the path."""
        fmt = format_for_path(path)
        data = self.file(fmt)
        write_atomic(path, data)
        if sidecar and fmt != "json":
            write_atomic(os.fspath(path) + ".json", self.side_file(os.path.basename(os.fspath(path))))
        return path

    def close(self):
        """Free the C result now (the arrays stay; the files are gone)."""
        with self._lock:
            result, self._result = self._result, None
        if result is not None:
            _lib.lib().pf_result_free(result)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
