"""Writing files the way `phasefusion generate -o` does: atomically (a temporary file in the same
folder, then a rename, so a reader never sees half a file and a failure leaves nothing behind),
and the provenance side file OUT.bvh.json / OUT.npy.json / OUT.glb.json beside anything but JSON."""
import json
import os
import tempfile

from ._errors import BadInputError, FileError

# Extension -> the pf_format name Motion.file() takes.
FORMATS = {".bvh": "bvh", ".json": "json", ".npy": "npy", ".glb": "glb"}


def format_for_path(path):
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        raise BadInputError(f"{os.fspath(path)}: unknown extension '{ext}'; use .bvh, .npy, .json or .glb")
    return FORMATS[ext]


def write_atomic(path, data):
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    except OSError as e:
        raise FileError(f"{path}: cannot write here: {e.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        # mkstemp makes the file 0600; give it what open() would (0666 less the umask).
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise FileError(f"{path}: cannot write: {e.strerror}") from None
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def side_json(motion_json, output_name):
    """The CLI's side file (model/generation_output.cpp, format_side_json): the .json output's
    provenance with its segments and the output's file name, as nlohmann's dump(1): sorted keys,
    one-space indent, UTF-8, shortest round-trip floats, then a newline. Python's json module
    writes exactly that for these values; tests/python checks it against the CLI's bytes."""
    doc = json.loads(motion_json)
    side = dict(doc["provenance"])
    side["segments"] = doc["segments"]
    side["output"] = output_name
    return (json.dumps(side, indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")
