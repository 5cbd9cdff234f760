#!/usr/bin/python3
"""Convert the official Guo et al. 2022 text-motion evaluator into a PhaseFusion evaluator file.

Inputs, as text-to-motion / MDM ship them:
  --checkpoint  checkpoints/{t2m,kit}/text_mot_match/model/finest.tar (torch.save dict with
                text_encoder, motion_encoder, movement_encoder, opt_text_encoder,
                opt_motion_encoder, epoch, iter)
  --glove-dir   glove/ with our_vab_data.npy [V, 300], our_vab_words.pkl, our_vab_idx.pkl
  --mean/--std  the evaluator's motion normalisation, [dim_pose] (263 for t2m, 251 for kit)

Output: a bundle (src/io/bundle_file.h, the safetensors layout) with the JSON document
{"kind": "guo_evaluator", "format_version": 1, "config": {...}, "vocabulary": [...], "source": ...}
and F32 tensors text_encoder.*, motion_encoder.*, movement_encoder.* (the PyTorch state_dict
names), word_vectors [V, dim_word] (row i = vocabulary[i], starting unk, sos, eos), mean, std.
The config is inferred from the tensor shapes; every expected tensor is checked. See
docs/formats.md, "Converting the official evaluator".

Needs Debian's python3-torch and python3-numpy: run it with /usr/bin/python3. Exit status 2 for a
bad input (the message names the file and the tensor), 1 for anything else.
"""

import argparse
import hashlib
import io
import json
import os
import pickle
import sys
import tempfile
import types
import zlib

PROG = "convert_guo_evaluator"

# golden/README.md section 4; unit_length is fixed by the two stride-2 convolutions, the text and
# motion limits by the official data loader.
OFFICIAL = {"dim_word": 300, "dim_pos_ohot": 15, "dim_text_hidden": 512, "dim_motion_hidden": 1024,
            "dim_coemb_hidden": 512, "dim_movement_enc_hidden": 512, "dim_movement_latent": 512}
DIM_POSE = {"t2m": 263, "kit": 251}
UNIT_LENGTH, MAX_TEXT_LEN, MAX_MOTION_LENGTH = 4, 20, 196
N_POS = 15
CHECKPOINT_KEYS = ["text_encoder", "motion_encoder", "movement_encoder", "opt_text_encoder",
                   "opt_motion_encoder", "epoch", "iter"]
REQUIRED_WORDS = ["unk", "sos", "eos"]


class InputError(Exception):
    """A problem with the user's files: exit 2 with this message."""


def fail(where, message):
    raise InputError(f"{where}: {message}")


# ---- reading without running arbitrary pickle code ----

# What a torch.save of state dicts, optimizer states and ints needs, and nothing that can execute
# code. torch 1.13's own weights_only mode cannot read optimizer states (it lacks opcode BINFLOAT).
_ALLOWED_GLOBALS = {
    ("collections", "OrderedDict"),
    ("torch._utils", "_rebuild_tensor"),
    ("torch._utils", "_rebuild_tensor_v2"),
    ("torch._utils", "_rebuild_parameter"),
    ("torch", "Size"),
    ("numpy.core.multiarray", "scalar"),  # epoch/iter saved as numpy integers
    ("numpy", "dtype"),
    ("_codecs", "encode"),  # how protocol 2 pickles the numpy scalar's bytes
}


def _restricted_pickle_module():
    class Unpickler(pickle.Unpickler):
        def find_class(self, module, name):
            # torch.load resolves the storage types (FloatStorage, ...) before calling this.
            if (module, name) in _ALLOWED_GLOBALS:
                return super().find_class(module, name)
            raise pickle.UnpicklingError(f"refusing to load {module}.{name}: not part of a plain "
                                         "checkpoint of tensors, numbers and dicts")

    module = types.ModuleType("restricted_pickle")
    module.Unpickler = Unpickler
    module.load = lambda f, **kw: Unpickler(f, **kw).load()
    module.loads = lambda b, **kw: Unpickler(io.BytesIO(b), **kw).load()
    return module


def load_checkpoint(path):
    # torch.load itself cannot be restricted in torch 1.13: without weights_only it replaces any
    # pickle_module argument with pickle (serialization.py, "pickle_module = pickle"). So this is
    # torch.load's own dispatch, calling its zip and legacy readers with the restricted module.
    from torch import serialization as ts
    needed = ("_open_file_like", "_is_zipfile", "_open_zipfile_reader", "_load", "_legacy_load")
    if not all(hasattr(ts, name) for name in needed):
        raise RuntimeError(f"this torch ({ts.__file__}) lacks the readers of torch 1.13 "
                           f"({', '.join(needed)}); use Debian 12's python3-torch")
    module = _restricted_pickle_module()
    try:
        with ts._open_file_like(path, "rb") as f:
            if ts._is_zipfile(f):
                with ts._open_zipfile_reader(f) as archive:
                    return ts._load(archive, "cpu", module, encoding="utf-8")
            return ts._legacy_load(f, "cpu", module, encoding="utf-8")
    except FileNotFoundError:
        fail(path, "no such file")
    except (pickle.UnpicklingError, RuntimeError, EOFError, OSError, AttributeError, ValueError) as ex:
        fail(path, f"cannot read it as a torch.save checkpoint: {ex}")


def load_plain_pickle(path, what):
    class Plain(pickle.Unpickler):
        def find_class(self, module, name):
            raise pickle.UnpicklingError(f"refusing {module}.{name}")
    try:
        with open(path, "rb") as f:
            return Plain(f).load()
    except FileNotFoundError:
        fail(path, f"no such file ({what})")
    except (pickle.UnpicklingError, EOFError, ValueError, OSError) as ex:
        fail(path, f"cannot read {what} (expected a pickled plain list or dict of strings): {ex}")


def load_npy(path, what):
    import numpy as np
    try:
        return np.load(path, allow_pickle=False)
    except FileNotFoundError:
        fail(path, f"no such file ({what})")
    except (ValueError, OSError, EOFError) as ex:
        fail(path, f"cannot read {what} as .npy: {ex}")


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# ---- checking the state dicts against section 4 ----

def gru_shapes(n_in, n_hidden):
    shapes = {}
    for suffix in ("l0", "l0_reverse"):
        shapes[f"gru.weight_ih_{suffix}"] = [3 * n_hidden, n_in]
        shapes[f"gru.weight_hh_{suffix}"] = [3 * n_hidden, n_hidden]
        shapes[f"gru.bias_ih_{suffix}"] = [3 * n_hidden]
        shapes[f"gru.bias_hh_{suffix}"] = [3 * n_hidden]
    return shapes


def head_shapes(n_hidden, n_out):
    return {"output_net.0.weight": [n_hidden, 2 * n_hidden], "output_net.0.bias": [n_hidden],
            "output_net.1.weight": [n_hidden], "output_net.1.bias": [n_hidden],
            "output_net.3.weight": [n_out, n_hidden], "output_net.3.bias": [n_out]}


def expected_shapes(c):
    text = {"hidden": [2, 1, c["dim_text_hidden"]],
            "pos_emb.weight": [c["dim_word"], c["dim_pos_ohot"]], "pos_emb.bias": [c["dim_word"]],
            "input_emb.weight": [c["dim_text_hidden"], c["dim_word"]],
            "input_emb.bias": [c["dim_text_hidden"]],
            **gru_shapes(c["dim_text_hidden"], c["dim_text_hidden"]),
            **head_shapes(c["dim_text_hidden"], c["dim_coemb_hidden"])}
    motion = {"hidden": [2, 1, c["dim_motion_hidden"]],
              "input_emb.weight": [c["dim_motion_hidden"], c["dim_movement_latent"]],
              "input_emb.bias": [c["dim_motion_hidden"]],
              **gru_shapes(c["dim_motion_hidden"], c["dim_motion_hidden"]),
              **head_shapes(c["dim_motion_hidden"], c["dim_coemb_hidden"])}
    h, z = c["dim_movement_enc_hidden"], c["dim_movement_latent"]
    movement = {"main.0.weight": [h, c["dim_pose"] - 4, 4], "main.0.bias": [h],
                "main.3.weight": [z, h, 4], "main.3.bias": [z],
                "out_net.weight": [z, z], "out_net.bias": [z]}
    return {"text_encoder": text, "motion_encoder": motion, "movement_encoder": movement}


def shape_of(state, part, name, rank):
    if name not in state:
        fail(f"{part}.{name}", "missing from the checkpoint")
    shape = list(state[name].shape)
    if len(shape) != rank:
        fail(f"{part}.{name}", f"expected {rank} dimensions, got {shape}")
    return shape


def infer_config(ckpt, path):
    """The sizes from one tensor each; check_state() then verifies every tensor against them."""
    for part in ("text_encoder", "motion_encoder", "movement_encoder"):
        if not isinstance(ckpt[part], dict):
            fail(f"{path}: {part}", f"expected a state_dict, got {type(ckpt[part]).__name__}")
    text, motion, movement = ckpt["text_encoder"], ckpt["motion_encoder"], ckpt["movement_encoder"]
    dim_word, dim_pos = shape_of(text, "text_encoder", "pos_emb.weight", 2)
    move_hidden, dim_in, _ = shape_of(movement, "movement_encoder", "main.0.weight", 3)
    return {
        "dim_pose": dim_in + 4,  # the 4 foot-contact columns are not an input
        "dim_word": dim_word,
        "dim_pos_ohot": dim_pos,
        "dim_text_hidden": shape_of(text, "text_encoder", "hidden", 3)[2],
        "dim_motion_hidden": shape_of(motion, "motion_encoder", "hidden", 3)[2],
        "dim_coemb_hidden": shape_of(text, "text_encoder", "output_net.3.weight", 2)[0],
        "dim_movement_enc_hidden": move_hidden,
        "dim_movement_latent": shape_of(movement, "movement_encoder", "out_net.weight", 2)[0],
        "unit_length": UNIT_LENGTH,
        "max_text_len": MAX_TEXT_LEN,
        "max_motion_length": MAX_MOTION_LENGTH,
    }


def check_state(ckpt, config, path):
    import torch
    problems = []
    for part, shapes in expected_shapes(config).items():
        state = ckpt[part]
        for name, want in shapes.items():
            if name not in state:
                problems.append(f"{part}.{name}: missing (expected {want})")
            elif not isinstance(state[name], torch.Tensor):
                problems.append(f"{part}.{name}: not a tensor ({type(state[name]).__name__})")
            elif list(state[name].shape) != want:
                problems.append(f"{part}.{name}: expected {want}, got {list(state[name].shape)}")
            elif not state[name].is_floating_point():
                problems.append(f"{part}.{name}: expected floating point, got {state[name].dtype}")
            elif not torch.isfinite(state[name]).all():
                problems.append(f"{part}.{name}: holds NaN or infinite values")
        for name in state:
            if name not in shapes:
                problems.append(f"{part}.{name}: unexpected tensor (not in the reference module)")
    if problems:
        more = f" (and {len(problems) - 8} more)" if len(problems) > 8 else ""
        fail(path, "not the Guo et al. evaluator layout: " + "; ".join(problems[:8]) + more)
    if config["dim_pos_ohot"] != N_POS:
        fail(f"{path}: text_encoder.pos_emb.weight",
             f"expected {N_POS} POS categories (dim 1), got {config['dim_pos_ohot']}")


# ---- vocabulary, stats ----

def load_vocabulary(glove_dir, dim_word):
    import numpy as np
    data_path = os.path.join(glove_dir, "our_vab_data.npy")
    words_path = os.path.join(glove_dir, "our_vab_words.pkl")
    idx_path = os.path.join(glove_dir, "our_vab_idx.pkl")
    vectors = load_npy(data_path, "the GloVe vectors")
    if vectors.ndim != 2 or vectors.dtype.kind != "f":
        fail(data_path, f"expected float [V, {dim_word}], got {vectors.dtype} {list(vectors.shape)}")
    if vectors.shape[1] != dim_word:
        fail(data_path, f"vectors are {vectors.shape[1]}-d but text_encoder.pos_emb.weight says "
                        f"dim_word {dim_word}: vocabulary and checkpoint do not belong together")
    if not np.isfinite(vectors).all():
        fail(data_path, "holds NaN or infinite values")
    words = load_plain_pickle(words_path, "the word list")
    index = load_plain_pickle(idx_path, "the word index")
    if not isinstance(words, (list, tuple)) or not all(isinstance(w, str) for w in words):
        fail(words_path, "expected a list of words (str)")
    if not isinstance(index, dict):
        fail(idx_path, "expected a dict word -> row")
    for w in REQUIRED_WORDS:
        if w not in words:
            fail(words_path, f"the word '{w}' is missing (the evaluator needs unk, sos and eos)")
    vocabulary = list(REQUIRED_WORDS)
    seen = set(vocabulary)
    for w in words:
        if w not in seen:
            seen.add(w)
            vocabulary.append(w)
    rows = []
    for w in vocabulary:
        r = index.get(w)
        if isinstance(r, bool) or not isinstance(r, (int, np.integer)):
            fail(idx_path, f"word '{w}' has no row index (got {r!r})")
        if not 0 <= int(r) < vectors.shape[0]:
            fail(idx_path, f"word '{w}' -> row {int(r)}, outside the {vectors.shape[0]} rows of {data_path}")
        rows.append(int(r))
    return vocabulary, np.ascontiguousarray(vectors[rows], dtype="<f4")


def load_stats(path, what, dim_pose):
    import numpy as np
    a = load_npy(path, what)
    if a.dtype.kind != "f" or a.shape != (dim_pose,):
        fail(path, f"expected float [{dim_pose}] (dim_pose of the checkpoint), got {a.dtype} {list(a.shape)}")
    if not np.isfinite(a).all():
        fail(path, "holds NaN or infinite values")
    if what == "Std" and (a <= 0).any():
        fail(path, f"entry {int(np.argmax(a <= 0))} is {float(a[a <= 0][0])}; std must be > 0 (it divides)")
    return np.ascontiguousarray(a, dtype="<f4")


# ---- the bundle writer (the byte layout src/io/bundle_file.cpp reads) ----

def bundle_bytes_header(document, tensors, extra_metadata):
    """tensors: list of (name, float32 C-contiguous ndarray). Returns the 8-byte length + header."""
    meta = {"format": "phasefusion-bundle", "format_version": "1",
            "phasefusion": json.dumps(document, separators=(",", ":"))}
    meta.update(extra_metadata)
    for name, a in tensors:
        meta["crc32." + name] = format(zlib.crc32(a.tobytes()) & 0xFFFFFFFF, "08x")
    header = {"__metadata__": meta}
    offset = 0
    for name, a in tensors:
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [offset, offset + a.nbytes]}
        offset += a.nbytes
    text = json.dumps(header, separators=(",", ":")).encode("ascii")
    text += b" " * ((8 - len(text) % 8) % 8)  # the data section starts 8-aligned
    return len(text).to_bytes(8, "little") + text


def write_atomic(path, header, tensors):
    directory = os.path.dirname(os.path.abspath(path))
    fd, temp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(header)
            for _, a in tensors:
                f.write(a.tobytes())
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temp, 0o666 & ~umask)
        os.replace(temp, path)
    except BaseException:
        os.unlink(temp)
        raise


# ---- main ----

def convert(args):
    try:
        import numpy as np  # noqa: F401
        import torch  # noqa: F401
    except ImportError as ex:
        raise RuntimeError(f"needs PyTorch and NumPy ({ex}); on Debian: apt install python3-torch "
                           "(scripts/install-deps.sh), then run this script with /usr/bin/python3")
    if not os.path.isdir(args.glove_dir):
        fail(args.glove_dir, "not a folder (expected glove/ with our_vab_data.npy, our_vab_words.pkl, "
                             "our_vab_idx.pkl)")
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        fail(args.out, f"the folder {out_dir} does not exist")

    ckpt = load_checkpoint(args.checkpoint)
    if not isinstance(ckpt, dict):
        fail(args.checkpoint, f"expected the dict torch.save wrote, got {type(ckpt).__name__}")
    missing = [k for k in CHECKPOINT_KEYS if k not in ckpt]
    if any(k in missing for k in ("text_encoder", "motion_encoder", "movement_encoder")):
        fail(args.checkpoint, f"missing key(s) {', '.join(missing)}; it has {', '.join(map(str, ckpt))}. "
                              "Expected checkpoints/<t2m|kit>/text_mot_match/model/finest.tar")
    if missing:
        warn(f"{args.checkpoint}: no {', '.join(missing)} (not needed for evaluation)")

    config = infer_config(ckpt, args.checkpoint)
    check_state(ckpt, config, args.checkpoint)
    kind = args.kind or {v: k for k, v in DIM_POSE.items()}.get(config["dim_pose"])
    if args.kind and config["dim_pose"] != DIM_POSE[args.kind]:
        fail(f"{args.checkpoint}: movement_encoder.main.0.weight",
             f"--kind {args.kind} has dim_pose {DIM_POSE[args.kind]}, but the checkpoint's input is "
             f"{config['dim_pose'] - 4} + 4 foot contacts = {config['dim_pose']}")
    odd = [f"{k} {config[k]} (official {v})" for k, v in OFFICIAL.items() if config[k] != v]
    if odd:
        warn(f"{args.checkpoint}: not the official sizes: {', '.join(odd)}; converting anyway")

    vocabulary, word_vectors = load_vocabulary(args.glove_dir, config["dim_word"])
    mean = load_stats(args.mean, "Mean", config["dim_pose"])
    std = load_stats(args.std, "Std", config["dim_pose"])

    tensors = []
    for part in ("text_encoder", "motion_encoder", "movement_encoder"):
        for name, t in ckpt[part].items():
            a = t.detach().to(dtype=torch.float32, device="cpu").contiguous().numpy()
            tensors.append((f"{part}.{name}", np.ascontiguousarray(a, dtype="<f4")))
    tensors += [("word_vectors", word_vectors), ("mean", mean), ("std", std)]

    digest = sha256(args.checkpoint)
    epoch = ckpt.get("epoch")
    document = {
        "kind": "guo_evaluator",
        "format_version": 1,
        "config": config,
        "vocabulary": vocabulary,
        "source": f"converted from {kind or 'unknown-kind'} text_mot_match/model/finest.tar "
                  f"(sha256 {digest}{f', epoch {epoch}' if epoch is not None else ''}) with "
                  f"glove/our_vab_* and {os.path.basename(args.mean)}/{os.path.basename(args.std)} "
                  f"by scripts/convert_guo_evaluator.py",
    }
    extra = {"source.checkpoint_sha256": digest,
             "source.glove_data_sha256": sha256(os.path.join(args.glove_dir, "our_vab_data.npy")),
             "source.mean_sha256": sha256(args.mean), "source.std_sha256": sha256(args.std)}
    write_atomic(args.out, bundle_bytes_header(document, tensors, extra), tensors)
    n_bytes = sum(a.nbytes for _, a in tensors)
    print(f"{PROG}: wrote {args.out}: {kind or 'custom'} evaluator, dim_pose {config['dim_pose']}, "
          f"{len(vocabulary)} words, {len(tensors)} tensors, {n_bytes / 1e6:.1f} MB", file=sys.stderr)


def warn(message):
    print(f"{PROG}: warning: {message}", file=sys.stderr)


def main(argv=None):
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", required=True, metavar="FINEST_TAR",
                        help="text_mot_match/model/finest.tar of HumanML3D (t2m) or KIT-ML (kit)")
    parser.add_argument("--glove-dir", required=True, metavar="DIR",
                        help="folder with our_vab_data.npy, our_vab_words.pkl, our_vab_idx.pkl")
    parser.add_argument("--mean", required=True, metavar="MEAN_NPY", help="evaluator Mean.npy [dim_pose]")
    parser.add_argument("--std", required=True, metavar="STD_NPY", help="evaluator Std.npy [dim_pose]")
    parser.add_argument("--out", required=True, metavar="FILE", help="the evaluator file to write (.pfb)")
    parser.add_argument("--kind", choices=sorted(DIM_POSE),
                        help="check dim_pose against the dataset (263 t2m, 251 kit); default: inferred")
    args = parser.parse_args(argv)
    try:
        convert(args)
    except InputError as ex:
        print(f"{PROG}: error: {ex}", file=sys.stderr)
        return 2
    except Exception as ex:  # noqa: BLE001 — one line, not a traceback, for the user
        print(f"{PROG}: error: {type(ex).__name__}: {ex}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
