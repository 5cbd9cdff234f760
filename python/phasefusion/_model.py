"""Model: a loaded .pfb and generation on it, building pf_prompt / pf_options from Python values.

Every default (fps, tempo, seed, guidance, steps, the join window, a prompt's length) is the
library's: the structs start from pf_options_init / pf_prompt_init, and only what the caller
gives is written over them. default_options() and default_prompt() show those defaults.
"""
import ctypes
import json as _json
import numbers
import os
import signal
import threading
import warnings

import numpy as np

from . import _lib
from ._errors import BadInputError, Notice, error_for_status
from ._motion import Motion

_OPTION_FIELDS = ("fps", "tempo", "seed", "guidance", "steps", "blend_frames", "loop", "in_place", "cleanup",
                  "threads")
_BOOL_OPTIONS = ("loop", "in_place", "cleanup")
_PROMPT_KEYS = ("text", "seconds", "frames", "seed", "guidance", "blend_frames", "mix", "mix_weight")


def _options_struct():
    o = _lib.Options()
    _lib.check(_lib.lib().pf_options_init(ctypes.byref(o), ctypes.sizeof(o)), "pf_options_init")
    return o


def _prompt_struct():
    p = _lib.Prompt()
    _lib.check(_lib.lib().pf_prompt_init(ctypes.byref(p), ctypes.sizeof(p)), "pf_prompt_init")
    return p


def default_options():
    """The library's request defaults (pf_options_init), as a dict."""
    o = _options_struct()
    return {k: (bool(getattr(o, k)) if k in _BOOL_OPTIONS else getattr(o, k)) for k in _OPTION_FIELDS}


def default_prompt():
    """The library's per-prompt defaults (pf_prompt_init), as a dict (seconds 0 and frames 0: the
    library's default length; guidance and blend_frames < 0: the request's)."""
    p = _prompt_struct()
    return {k: getattr(p, k) for k in ("seconds", "frames", "guidance", "blend_frames", "mix_weight")}


def _number(where, value, integer=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise BadInputError(f"{where}: expected a number, got {value!r}")
    if integer:
        if isinstance(value, numbers.Integral):
            return int(value)
        if float(value).is_integer():
            return int(value)
        raise BadInputError(f"{where}: expected an integer, got {value!r}")
    return float(value)


def _seed(where, value):
    seed = _number(where, value, integer=True)
    if seed < 0:
        raise BadInputError(f"{where}: must be 0 or more, got {seed}")
    if seed >= 2 ** 64:
        raise BadInputError(f"{where}: at most 2^62, got {seed}")
    return seed


def _text(where, value):
    if not isinstance(value, str):
        raise BadInputError(f"{where}: expected a string, got {value!r}")
    return value.encode("utf-8")


def _mix(where, value):
    """A mix as (text bytes, weight or None): "text", (text, weight) or {"text":, "weight":}."""
    if isinstance(value, str):
        return _text(where, value), None
    if isinstance(value, dict):
        unknown = set(value) - {"text", "weight"}
        if unknown:
            raise BadInputError(f"{where}.{sorted(unknown)[0]}: unknown field (a mix has text and weight)")
        if "text" not in value:
            raise BadInputError(f"{where}.text: missing")
        weight = value.get("weight")
        return _text(where + ".text", value["text"]), None if weight is None else _number(where + ".weight", weight)
    if isinstance(value, (tuple, list)) and len(value) == 2:
        return _text(where + "[0]", value[0]), _number(where + "[1]", value[1])
    raise BadInputError(f"{where}: expected a text, (text, weight) or {{'text':, 'weight':}}, got {value!r}")


class _Request:
    """The C structs of one generate() call, and the Python objects their pointers point into
    (which must live until the call returns)."""

    def __init__(self):
        self.keep = []

    def prompt(self, i, item, defaults):
        where = f"prompts[{i}]"
        spec = dict(defaults)
        if isinstance(item, str):
            spec["text"] = item
        elif isinstance(item, dict):
            unknown = set(item) - set(_PROMPT_KEYS)
            if unknown:
                raise BadInputError(f"{where}.{sorted(unknown)[0]}: unknown field (a prompt has "
                                    f"{', '.join(_PROMPT_KEYS)})")
            if "text" not in item:
                raise BadInputError(f"{where}.text: missing")
            # A prompt's own length replaces the call's, whichever unit either uses.
            if item.get("seconds") is not None or item.get("frames") is not None:
                spec.pop("seconds", None)
                spec.pop("frames", None)
            spec.update({k: v for k, v in item.items() if v is not None})
        else:
            raise BadInputError(f"{where}: expected a text or a dict with 'text', got {item!r}")
        p = _prompt_struct()
        text = _text(where + ".text", spec["text"])
        self.keep.append(text)
        p.text = text
        if spec.get("seconds") is not None and spec.get("frames") is not None:
            raise BadInputError(f"{where}: give seconds or frames, not both")
        if spec.get("seconds") is not None:
            p.seconds = _number(where + ".seconds", spec["seconds"])
            # 0 in the struct means "not given" (the default length): refuse it rather than
            # silently making 9.8 s.
            if not p.seconds > 0:
                raise BadInputError(f"{where}.seconds: must be more than 0, got {spec['seconds']!r}")
        if spec.get("frames") is not None:
            p.frames = _number(where + ".frames", spec["frames"], integer=True)
            if p.frames <= 0:
                raise BadInputError(f"{where}.frames: must be more than 0, got {spec['frames']!r}")
        if spec.get("seed") is not None:
            p.has_seed = 1
            p.seed = _seed(where + ".seed", spec["seed"])
        if spec.get("guidance") is not None:
            p.guidance = _number(where + ".guidance", spec["guidance"])
        if spec.get("blend_frames") is not None:
            p.blend_frames = _number(where + ".blend_frames", spec["blend_frames"], integer=True)
        if spec.get("mix") is not None:
            mix_text, weight = _mix(where + ".mix", spec["mix"])
            self.keep.append(mix_text)
            p.mix_text = mix_text
            if weight is None and spec.get("mix_weight") is not None:
                weight = _number(where + ".mix_weight", spec["mix_weight"])
            if weight is not None:
                p.mix_weight = weight
        elif spec.get("mix_weight") is not None:
            raise BadInputError(f"{where}.mix_weight: give a mix text with it")
        return p

    def options(self, values, start_pose, feature_dim):
        o = _options_struct()
        for k, v in values.items():
            if v is None:
                continue
            if k in _BOOL_OPTIONS:
                setattr(o, k, 1 if v else 0)
            elif k == "seed":
                o.seed = _seed("seed", v)
            elif k in ("steps", "blend_frames", "threads"):
                setattr(o, k, _number(k, v, integer=True))
            else:
                setattr(o, k, _number(k, v))
        if start_pose is not None:
            if isinstance(start_pose, Motion):
                start_pose = start_pose.features
            try:
                pose = np.asarray(start_pose, dtype=np.float32)
            except (TypeError, ValueError) as e:
                raise BadInputError(f"start_pose: expected [{feature_dim}] features: {e}") from None
            if pose.ndim == 2:  # frames of features: continue from the last
                if pose.shape[0] == 0:
                    raise BadInputError("start_pose: no frames")
                pose = pose[-1]
            if pose.ndim != 1:
                raise BadInputError(f"start_pose: expected [{feature_dim}] or [T, {feature_dim}] features, "
                                    f"got shape {list(np.shape(start_pose))}")
            pose = np.ascontiguousarray(pose)
            self.keep.append(pose)
            o.start_pose = pose.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
            o.start_pose_dim = pose.shape[0]
        return o


class _Progress:
    """The C progress callback. It always runs (with or without a Python callback), so that
    Ctrl-C stops a generation at its next denoiser step: Python only sees a signal while running
    Python code. A callback that returns True cancels; one that raises cancels, and its exception
    is raised from generate().

    Ctrl-C itself: Python's default handler would raise KeyboardInterrupt on the callback's first
    line, outside any try, where ctypes can only print it and carry on. So while a generation runs
    on the main thread with that default handler, a handler that only sets a flag replaces it; the
    callback cancels on the flag, and generate() raises KeyboardInterrupt once the library has
    returned."""

    def __init__(self, fn):
        if fn is not None and not callable(fn):
            raise BadInputError(f"progress: expected a callable progress(done, total), got {fn!r}")
        self.fn = fn
        self.error = None
        self.interrupted = False
        self.c_fn = _lib.ProgressFn(self._call)
        self._old_handler = None

    def _call(self, _user, done, total):
        try:
            if self.interrupted:
                return 1
            if self.fn is not None and self.fn(done, total):
                return 1
            return 0
        except BaseException as e:  # never unwind through C
            self.error = e
            return 1

    def _on_sigint(self, signum, frame):
        self.interrupted = True

    def __enter__(self):
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._old_handler = signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def __exit__(self, *exc):
        if self._old_handler is not None:
            signal.signal(signal.SIGINT, self._old_handler)
            self._old_handler = None

    def reraise(self):
        if self.error is not None:
            raise self.error
        if self.interrupted:
            raise KeyboardInterrupt


class Model:
    """A model file (.pfb) loaded once; generate() from many threads at once is safe.

    Model(path=None): None loads the bundled default model ($PHASEFUSION_MODEL, else the
    installed or source tree's models/phasefusion-default.pfb)."""

    def __init__(self, path=None):
        lib = _lib.lib()
        self._handle = None
        self._lock = threading.Lock()
        handle = ctypes.c_void_p()
        c_path = None if path is None else os.fsencode(path)
        _lib.check(lib.pf_model_load(c_path, ctypes.byref(handle)), "pf_model_load")
        self._handle = handle
        self.path = path
        self.name = lib.pf_model_name(handle).decode("utf-8")
        self.digest = lib.pf_model_digest(handle).decode("ascii")
        self.feature_dim = int(lib.pf_model_feature_dim(handle))

    def __repr__(self):
        return f"<phasefusion.Model {self.name} sha256 {self.digest[:12]}>"

    def _h(self):
        if self._handle is None:
            raise ValueError("this Model was closed")
        return self._handle

    def generate(self, prompts, seconds=None, frames=None, seed=None, fps=None, tempo=None, guidance=None,
                 steps=None, loop=None, in_place=None, cleanup=None, start_pose=None, mix=None,
                 mix_weight=None, blend_frames=None, threads=None, progress=None):
        """Generate one take: the prompts played in order, each starting from the pose the one
        before ends in.

        prompts: a text, or a list of texts and dicts with "text" and any of "seconds" or
          "frames", "seed", "guidance", "blend_frames", "mix" (a text, (text, weight) or
          {"text":, "weight":}), "mix_weight".
        seconds, frames, mix, mix_weight: the length and mix of every prompt that gives none.
        seed: prompt i uses seed + i unless it has its own. fps [1, 240], tempo [0.5, 2],
          guidance [0, 20], steps (DDIM), blend_frames (the join window, output frames), loop
          (one prompt only), in_place (with loop), cleanup (False: the raw joints, no contacts),
          threads (0: all cores).
        start_pose: a raw feature frame [feature_dim] at 20 fps to start from ([T, feature_dim]:
          its last row; a Motion: its last frame's features).
        progress: progress(done, total) after each denoiser step; returning True cancels
          (raises phasefusion.Cancelled).
        Anything left None is the library's default (default_options(), default_prompt()).
        Raises BadInputError naming the field for a bad request. Returns a Motion."""
        if isinstance(prompts, (str, dict)):
            prompts = [prompts]
        else:
            try:
                prompts = list(prompts)
            except TypeError:
                raise BadInputError(f"prompts: expected a text or a list, got {prompts!r}") from None
        if not prompts:
            raise BadInputError("prompts: give at least one")
        if seconds is not None and frames is not None:
            raise BadInputError("give seconds or frames, not both")
        defaults = {k: v for k, v in (("seconds", seconds), ("frames", frames), ("mix", mix),
                                      ("mix_weight", mix_weight)) if v is not None}
        req = _Request()
        c_prompts = (_lib.Prompt * len(prompts))(*[req.prompt(i, p, defaults) for i, p in enumerate(prompts)])
        opts = req.options({"fps": fps, "tempo": tempo, "seed": seed, "guidance": guidance, "steps": steps,
                            "blend_frames": blend_frames, "loop": loop, "in_place": in_place,
                            "cleanup": cleanup, "threads": threads}, start_pose, self.feature_dim)
        prog = _Progress(progress)
        opts.progress = prog.c_fn
        result = ctypes.c_void_p()
        with prog:
            status = _lib.lib().pf_generate(self._h(), c_prompts, len(prompts), ctypes.byref(opts),
                                            ctypes.byref(result))
        return self._finish(status, result, prog, "pf_generate")

    def generate_json(self, request, progress=None):
        """Generate from the JSON body of POST /v1/generate (docs/serve.md), parsed and bounded
        as the server does: a dict, or a str/bytes of JSON. Motion.file() then gives the bytes of
        the request's "format" (default "json"), exactly what the server answers."""
        if isinstance(request, dict):
            body = _json.dumps(request).encode("utf-8")
        elif isinstance(request, str):
            body = request.encode("utf-8")
        elif isinstance(request, (bytes, bytearray)):
            body = bytes(request)
        else:
            raise BadInputError(f"request: expected a dict or JSON text, got {type(request).__name__}")
        prog = _Progress(progress)
        result = ctypes.c_void_p()
        with prog:
            status = _lib.lib().pf_generate_json(self._h(), body, prog.c_fn, None, ctypes.byref(result))
        return self._finish(status, result, prog, "pf_generate_json")

    def _finish(self, status, result, prog, what):
        if status != _lib.PF_OK:
            message = _lib.last_error()  # first: any later call may replace it
            if result:
                _lib.lib().pf_result_free(result)
            prog.reraise()  # the callback's own exception (KeyboardInterrupt, a bug) wins
            raise error_for_status(status, message or f"{what} failed with status {status}")
        if prog.interrupted:  # Ctrl-C after the last step: still a Ctrl-C
            _lib.lib().pf_result_free(result)
            raise KeyboardInterrupt
        motion = Motion(result, self)  # frees the result itself if copying fails
        for notice in motion.notices:
            warnings.warn(notice, Notice, stacklevel=3)  # at the caller's generate() line
        return motion

    def close(self):
        """Free the model now (after every generate() on it has returned)."""
        with self._lock:
            handle, self._handle = self._handle, None
        if handle is not None:
            _lib.lib().pf_model_free(handle)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
