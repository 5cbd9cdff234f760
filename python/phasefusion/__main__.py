"""`python3 -m phasefusion TEXT... -o OUT`: the CLI's `generate` (apps/phasefusion/cmd_generate.cpp)
through the library: the same request writes the same bytes, atomically, and prints the path.

Several TEXTs play in order, as `generate A --then B` does. --seconds, --frames, --mix and
--mix-weight are given once (for every TEXT) or once per TEXT, in order. Exit codes as the CLI's:
0 done, 2 bad input or a file that cannot be read or written, 1 an internal fault, 130 cancelled.
"""
import argparse
import os
import re
import sys
import time
import warnings

import phasefusion
from phasefusion._files import format_for_path, write_atomic

PROG = "python3 -m phasefusion"


def _defaults():
    """The library's defaults for --help; an empty dict when the library cannot load (then --help
    still works)."""
    try:
        return phasefusion.default_options()
    except phasefusion.Error:
        return {}


def _parser():
    d = _defaults()

    def dflt(key):
        return f" (default: {d[key]:g})" if key in d else " (default: the library's)"

    p = argparse.ArgumentParser(
        prog=PROG, description="Text -> motion (BVH, features npy, joints JSON or glTF) through libphasefusion: "
        "the same bytes as `phasefusion generate`. Several TEXTs play in order, each starting from the "
        "pose the one before ends in.")
    p.add_argument("text", nargs="*", metavar="TEXT",
                   help='what the motion should be, e.g. "a person walks forward"; more than one: in order')
    p.add_argument("--seconds", type=float, action="append", metavar="S",
                   help="length in seconds (default 9.8): once for every TEXT, or once per TEXT")
    p.add_argument("--frames", type=int, action="append", metavar="N",
                   help="length in frames at --fps, instead of --seconds: once, or once per TEXT")
    p.add_argument("--mix", action="append", metavar="TEXT",
                   help="blend each TEXT's prompt with this one (paper fig. 3): once, or once per TEXT")
    p.add_argument("--mix-weight", type=float, action="append", metavar="W",
                   help="weight of the --mix prompt, 0..1 (default 0.5): once, or once per TEXT")
    p.add_argument("-o", "--out", required=True, metavar="OUT",
                   help="output: OUT.bvh (SMPL-22 skeleton), OUT.npy (263-d features), OUT.json (joints per "
                   "frame, the viewer's format) or OUT.glb (glTF 2.0: skin and animation); all but .json "
                   "also get OUT.<ext>.json (provenance)")
    p.add_argument("--seed", type=int, help="random seed (prompt i uses seed + i): the same request and "
                   "seed give the same bytes" + dflt("seed"))
    p.add_argument("--fps", type=float, help="output frame rate, 1..240" + dflt("fps"))
    p.add_argument("--tempo", type=float, help="play faster (2) or slower (0.5)" + dflt("tempo"))
    p.add_argument("--loop", action="store_true", help="a loop: whole cycles, the last frame flowing into "
                   "the first (one TEXT only)")
    p.add_argument("--in-place", action="store_true", help="with --loop: no root travel or turning")
    p.add_argument("--no-cleanup", action="store_true",
                   help="no clean-up: the joints as the features recover them (docs/cleanup.md)")
    p.add_argument("--steps", type=int, help="DDIM denoising steps" + dflt("steps"))
    p.add_argument("--guidance", type=float, help="classifier-free guidance scale (1: off)" + dflt("guidance"))
    p.add_argument("--blend-frames", type=int, metavar="N",
                   help="frames (at --fps) over which each join cross-fades (default: the model's)")
    p.add_argument("--threads", type=int, help="compute threads (default: all cores)")
    p.add_argument("--model", metavar="FILE",
                   help="model file (default: the bundled models/phasefusion-default.pfb)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


class _UsageError(Exception):
    pass


_PROMPT_FLAGS = {"seconds": "--seconds", "frames": "--frames", "mix": "--mix", "mix.text": "--mix",
                 "mix.weight": "--mix-weight", "mix_weight": "--mix-weight"}


def _flag_message(message):
    """The library names request fields (options.fps, prompts[1].seconds); say the flag instead:
    --fps, TEXT 2's --seconds."""
    m = re.match(r"options\.(\w+)(.*)", message, re.S)
    if m:
        return "--" + m.group(1).replace("_", "-") + m.group(2)
    m = re.match(r"prompts\[(\d+)\](?:\.(\w+(?:\.\w+)*))?(.*)", message, re.S)
    if m:
        which, field, rest = f"TEXT {int(m.group(1)) + 1}", m.group(2), m.group(3)
        if field is None or field == "text":
            return which + rest
        if field in _PROMPT_FLAGS:
            return f"{which}'s {_PROMPT_FLAGS[field]}{rest}"
        return f"{which}.{field}{rest}"
    return message


def _per_text(name, values, n):
    """A flag given once (for all) or once per TEXT -> a list of n values (None where absent)."""
    if not values:
        return [None] * n
    if len(values) == 1:
        return values * n
    if len(values) != n:
        raise _UsageError(f"{name}: given {len(values)} times for {n} TEXTs; give it once or once per TEXT")
    return values


def _prompts(a):
    n = len(a.text)
    if a.seconds and a.frames:
        raise _UsageError("--seconds, --frames: give one of them")
    seconds = _per_text("--seconds", a.seconds, n)
    frames = _per_text("--frames", a.frames, n)
    mixes = _per_text("--mix", a.mix, n)
    if a.mix_weight and not a.mix:
        raise _UsageError("--mix-weight: give --mix TEXT with it")
    weights = _per_text("--mix-weight", a.mix_weight, n)
    prompts = []
    for i, text in enumerate(a.text):
        p = {"text": text, "seconds": seconds[i], "frames": frames[i]}
        if mixes[i] is not None:
            p["mix"] = {"text": mixes[i], "weight": weights[i]}
        prompts.append(p)
    return prompts


class _Bar:
    """A one-line progress count on stderr, only when stderr is a terminal (as the CLI's bar)."""

    def __init__(self, enabled):
        self.enabled = enabled and sys.stderr.isatty()

    def __call__(self, done, total):
        if self.enabled:
            sys.stderr.write(f"\rgenerate: step {done}/{total}" + ("\n" if done == total else ""))
            sys.stderr.flush()
        return False


def main(argv=None):
    started = time.monotonic()
    a = _parser().parse_args(argv)
    try:
        if not a.text:
            raise _UsageError('TEXT: say what the motion should be, e.g. python3 -m phasefusion '
                              '"a person walks forward" -o walk.bvh')
        fmt = format_for_path(a.out)
        if a.in_place and not a.loop:
            raise _UsageError("--in-place: only with --loop")
        prompts = _prompts(a)
        if a.model is not None and not os.path.exists(a.model):
            raise _UsageError(f"{a.model}: --model: no model file here")
        model = phasefusion.Model(a.model)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", phasefusion.Notice)  # printed below, as the CLI prints them
            motion = model.generate(prompts, seed=a.seed, fps=a.fps, tempo=a.tempo, guidance=a.guidance,
                                    steps=a.steps, loop=a.loop or None, in_place=a.in_place or None,
                                    cleanup=False if a.no_cleanup else None, blend_frames=a.blend_frames,
                                    threads=a.threads, progress=_Bar(not a.no_progress))
        for notice in motion.notices:
            print(f"generate: warning: {notice}", file=sys.stderr)
        # Everything is formatted before anything is written; each file is atomic.
        data = motion.file(fmt)
        side = None if fmt == "json" else motion.side_file(os.path.basename(a.out))
        write_atomic(a.out, data)
        if side is not None:
            write_atomic(a.out + ".json", side)
    except _UsageError as e:
        print(f"phasefusion: error: {e}", file=sys.stderr)
        print(f"Run '{PROG} --help' for usage.", file=sys.stderr)
        return 2
    except phasefusion.BadInputError as e:
        print(f"phasefusion: error: {_flag_message(str(e))}", file=sys.stderr)
        return 2
    except (phasefusion.FileError, phasefusion.UnsupportedError) as e:
        print(f"phasefusion: error: {e}", file=sys.stderr)
        return 2
    except (phasefusion.Cancelled, KeyboardInterrupt):
        print("phasefusion: cancelled", file=sys.stderr)
        return 130
    except phasefusion.Error as e:
        print(f"phasefusion: error: {e}", file=sys.stderr)
        return 1
    seed = a.seed if a.seed is not None else phasefusion.default_options()["seed"]
    what = f'"{prompts[0]["text"]}"'
    if len(motion.segments) > 1:
        what += f" and {len(motion.segments) - 1} more segment(s)"
    print(f"generate: info: {a.out}: {motion.n_frames} frames ({motion.n_frames / motion.fps:.2f} s at "
          f"{motion.fps:g} fps) of {what}, seed {seed}, {time.monotonic() - started:.2f} s so far",
          file=sys.stderr)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
