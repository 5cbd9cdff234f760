"""The Python module (python/phasefusion) against the C header and the CLI (issue 32).

Run by ctest (tests/python/CMakeLists.txt) with PYTHONPATH=build/python and:
  PF_CLI          build/phasefusion, the reference every byte is compared with
  PF_SOURCE_DIR   the source tree (include/phasefusion.h for the struct layout check)
  PF_BINARY_DIR   the build tree (for the install test)
  PF_CC           a C compiler (the layout check compiles the header as C99)
By hand: PYTHONPATH=build/python PF_CLI=build/phasefusion PF_SOURCE_DIR=. PF_BINARY_DIR=build \
  /usr/bin/python3 tests/python/phasefusion_test.py -v [TestClass]
Needs nothing from ../shared: the bundled model is in the repository.
"""
import ctypes
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import unittest
import warnings

import numpy as np

import phasefusion
from phasefusion import _lib
from phasefusion._files import side_json

WALK = "a person walks forward"


def env(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set: run this through ctest, or see the docstring")
    return value


def cli(*args, cwd=None):
    """build/phasefusion generate ARGS; returns the CompletedProcess (checked by the caller)."""
    return subprocess.run([env("PF_CLI"), "generate", *args, "--no-progress"], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


def py_module(*args, cwd=None, extra_env=None):
    e = dict(os.environ)
    e.update(extra_env or {})
    return subprocess.run([sys.executable, "-m", "phasefusion", *args, "--no-progress"], cwd=cwd,
                          capture_output=True, text=True, timeout=120, env=e)


def read(path):
    with open(path, "rb") as f:
        return f.read()


_VERSION = re.compile(rb'"version": ?"[^"]*"')


def assert_same_bytes(test, got, want, what=""):
    """got == want, saying so when they differ only in the program version (the library and
    build/phasefusion built from different commits: rebuild both)."""
    if got == want:
        return
    if _VERSION.sub(b"V", got) == _VERSION.sub(b"V", want):
        test.fail(f"{what}: the bytes differ only in the program version ({_VERSION.search(got).group().decode()} "
                  f"against the CLI's {_VERSION.search(want).group().decode()}): the library and build/phasefusion "
                  "come from different builds; rebuild both (cmake --build build)")
    test.assertEqual(got, want, what)


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pf-python-test-")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def path(self, name):
        return os.path.join(self.dir, name)

    def run_cli(self, *args):
        r = cli(*args)
        self.assertEqual(r.returncode, 0, f"phasefusion generate {' '.join(args)}: {r.stderr}")
        return r


_model = None


def model():
    """One loaded default model for the whole file (the tests only read it)."""
    global _model
    if _model is None:
        _model = phasefusion.Model()
    return _model


class LayoutTest(unittest.TestCase):
    """The ctypes structs against the header as a C compiler lays it out: a field in the wrong
    place would pass garbage silently."""

    def test_struct_offsets_match_the_header(self):
        fields = {"pf_options": _lib.Options, "pf_prompt": _lib.Prompt}
        lines = ["#include <stddef.h>", "#include <stdio.h>", '#include "phasefusion.h"', "int main(void) {"]
        for cname, cls in fields.items():
            lines.append(f'    printf("{cname} size %zu\\n", sizeof({cname}));')
            for fname, _ in cls._fields_:
                lines.append(f'    printf("{cname} {fname} %zu\\n", offsetof({cname}, {fname}));')
        lines += ["    return 0;", "}"]
        with tempfile.TemporaryDirectory() as d:
            src, exe = os.path.join(d, "layout.c"), os.path.join(d, "layout")
            with open(src, "w") as f:
                f.write("\n".join(lines) + "\n")
            include = os.path.join(env("PF_SOURCE_DIR"), "include")
            cc = os.environ.get("PF_CC") or "cc"
            build = subprocess.run([cc, "-std=c99", "-I", include, src, "-o", exe], capture_output=True, text=True)
            self.assertEqual(build.returncode, 0, f"{cc} could not compile the header: {build.stderr}")
            out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout.split("\n")
        want = {}
        for line in filter(None, out):
            cname, what, value = line.split()
            want[(cname, what)] = int(value)
        for cname, cls in fields.items():
            self.assertEqual(ctypes.sizeof(cls), want[(cname, "size")], f"sizeof({cname})")
            for fname, _ in cls._fields_:
                self.assertEqual(getattr(cls, fname).offset, want[(cname, fname)], f"{cname}.{fname}")

    def test_abi_and_defaults_come_from_the_library(self):
        self.assertEqual(phasefusion.abi_version(), _lib.ABI_VERSION)
        self.assertTrue(phasefusion.version())
        d = phasefusion.default_options()
        # The CLI's defaults (build/phasefusion generate --help), read here from the library.
        self.assertEqual((d["fps"], d["tempo"], d["seed"], d["steps"], d["guidance"], d["cleanup"]),
                         (20.0, 1.0, 0, 10, 2.5, True))

    def test_found_in_the_build_tree_without_help(self):
        self.assertNotIn("PHASEFUSION_LIBRARY", os.environ)
        lib = os.path.realpath(phasefusion.library_path())
        self.assertEqual(os.path.dirname(lib), os.path.realpath(env("PF_BINARY_DIR")), lib)


class ContractTest(unittest.TestCase):
    def test_contract_shape(self):
        # The contract, exactly.
        joints = phasefusion.Model().generate(WALK, seconds=10, seed=1).joints
        self.assertIsInstance(joints, np.ndarray)
        self.assertEqual(joints.shape, (200, 22, 3))
        self.assertEqual(joints.dtype, np.float32)

    def test_contract_with_every_python3_here(self):
        # The contract names no interpreter: `python3` on PATH may be a pyenv one without numpy,
        # which then uses Debian's numpy (python/phasefusion/_numpy.py).
        code = ('import phasefusion; j = phasefusion.Model().generate("a person walks forward", seconds=10, '
                'seed=1).joints; print(type(j).__name__, list(j.shape))')
        pythons = {os.path.realpath(p): p for p in (shutil.which("python3"), "/usr/bin/python3", sys.executable)
                   if p and os.path.exists(p)}
        for python in pythons.values():
            r = subprocess.run([python, "-c", code], capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, f"{python}: {r.stderr}")
            self.assertEqual(r.stdout, "ndarray [200, 22, 3]\n", python)

    def test_arrays_and_skeleton(self):
        m = model().generate(WALK, seconds=10, seed=1)
        t = 200
        self.assertEqual(len(m), t)
        self.assertEqual(m.fps, 20.0)
        self.assertEqual(m.root.shape, (t, 3))
        np.testing.assert_array_equal(m.root, m.joints[:, 0])
        self.assertEqual(m.local_rotations.shape, (t, 22, 4))
        np.testing.assert_allclose(np.linalg.norm(m.local_rotations, axis=-1), 1.0, atol=1e-4)
        self.assertEqual(m.rest_offsets.shape, (22, 3))
        np.testing.assert_array_equal(m.rest_offsets[0], 0)
        self.assertEqual(m.parents.tolist()[:4], [-1, 0, 0, 0])
        self.assertEqual(len(m.joint_names), 22)
        self.assertEqual(m.joint_names[0], "pelvis")
        self.assertEqual(m.contacts.shape, (t, 4))
        self.assertEqual(m.contacts.dtype, np.uint8)
        self.assertTrue(set(np.unique(m.contacts).tolist()) <= {0, 1})
        self.assertEqual(m.segments, [(0, 200, WALK)])
        self.assertEqual(m.features.shape, (t, model().feature_dim))
        # Bone lengths: the clean-up's output is one rigid skeleton (the FK of the rotations).
        bones = np.linalg.norm(m.joints[:, 1:] - m.joints[:, m.parents[1:]], axis=-1)
        np.testing.assert_allclose(bones, np.linalg.norm(m.rest_offsets[1:], axis=-1)[None].repeat(t, 0),
                                   atol=1e-4)

    def test_arrays_are_copies_that_outlive_the_result(self):
        m = model().generate(WALK, frames=20, seed=1)
        joints = m.joints.copy()
        m.close()
        np.testing.assert_array_equal(m.joints, joints)
        m.joints[:] = 0  # ours to change
        with self.assertRaises(ValueError):
            m.bvh()

    def test_the_default_length_is_the_cli_s(self):
        # Neither seconds nor frames: 9.8 s (the header, `generate --help`), 196 frames at 20 fps.
        self.assertEqual(len(model().generate(WALK, seed=1)), 196)
        self.assertEqual(len(model().generate([WALK, {"text": "a person jumps", "frames": 10}])), 206)

    def test_unknown_words_warn_as_the_cli_does(self):
        self.assertTrue(_lib.has("pf_result_notice_count"), "the library has no pf_result_notice_count")
        with self.assertWarns(phasefusion.Notice) as cm:
            m = model().generate("a person flibbertigibbets forward", frames=20)
        self.assertIn("flibbertigibbets", str(cm.warning))
        self.assertEqual(len(m.notices), 1)
        r = cli("a person flibbertigibbets forward", "--frames", "20", "-o", os.path.join(tempfile.gettempdir(),
                "pf-python-notice.json"))
        os.unlink(os.path.join(tempfile.gettempdir(), "pf-python-notice.json"))
        self.assertIn(f"generate: warning: {m.notices[0]}\n", r.stderr)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            model().generate(WALK, frames=20)  # known words: no warning

    def test_no_cleanup_has_no_contacts(self):
        m = model().generate(WALK, frames=40, seed=1, cleanup=False)
        self.assertIsNone(m.contacts)

    def test_same_seed_same_motion_other_seed_other_motion(self):
        a = model().generate(WALK, frames=40, seed=3)
        b = model().generate(WALK, frames=40, seed=3)
        c = model().generate(WALK, frames=40, seed=4)
        self.assertEqual(a.json(), b.json())
        self.assertGreater(np.abs(a.joints - c.joints).max(), 1e-3)

    def test_start_pose_continues_from_a_motion(self):
        first = model().generate(WALK, frames=40, seed=1)
        a = model().generate("a person jumps", frames=40, seed=2, start_pose=first)
        b = model().generate("a person jumps", frames=40, seed=2, start_pose=first.features[-1])
        c = model().generate("a person jumps", frames=40, seed=2)
        np.testing.assert_array_equal(a.joints, b.joints)
        self.assertGreater(np.abs(a.joints - c.joints).max(), 1e-4)


class ThreadTest(unittest.TestCase):
    """The header: pf_generate is safe from many threads on one model, and the same request gives
    the same motion, whichever thread asks."""

    def test_a_thread_generates_what_the_main_thread_does(self):
        want = model().generate(WALK, frames=60, seed=0).joints
        got = {}
        th = threading.Thread(target=lambda: got.update(x=model().generate(WALK, frames=60, seed=0).joints))
        th.start()
        th.join()
        np.testing.assert_array_equal(got["x"], want)

    def test_one_compute_thread_from_any_thread(self):
        for threads in (1, 2):
            want = model().generate(WALK, frames=60, seed=0, threads=threads).joints
            got = {}
            th = threading.Thread(
                target=lambda: got.update(x=model().generate(WALK, frames=60, seed=0, threads=threads).joints))
            th.start()
            th.join()
            np.testing.assert_array_equal(got["x"], want, f"threads={threads}")

    def test_an_earlier_request_s_thread_count_changes_nothing(self):
        want = model().generate(WALK, frames=60, seed=0).joints
        got = {}

        def work():
            model().generate(WALK, frames=60, seed=0, threads=1)
            got["x"] = model().generate(WALK, frames=60, seed=0).joints

        th = threading.Thread(target=work)
        th.start()
        th.join()
        np.testing.assert_array_equal(got["x"], want)
        model().generate(WALK, frames=60, seed=0, threads=1)
        np.testing.assert_array_equal(model().generate(WALK, frames=60, seed=0).joints, want)

    def test_threads_generate_what_one_thread_does(self):
        want = [model().generate(WALK, frames=60, seed=s, threads=0).joints for s in range(4)]
        got = [None] * 4

        def work(s):
            got[s] = model().generate(WALK, frames=60, seed=s, threads=0).joints

        threads = [threading.Thread(target=work, args=(s,)) for s in range(4)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        for s in range(4):
            np.testing.assert_array_equal(got[s], want[s])



class CLIEqualityTest(TempDirTest):
    """The same request through the module and through `phasefusion generate`: the same joints and
    the same bytes."""

    def test_walk_joints_within_1e6_and_same_files(self):
        out = self.path("walk")
        for ext in ("json", "bvh", "npy", "glb"):
            self.run_cli(WALK, "--seconds", "10", "--seed", "1", "-o", f"{out}.{ext}")
        m = model().generate(WALK, seconds=10, seed=1)
        ref = np.asarray(json.loads(read(out + ".json"))["joints"], dtype=np.float64)
        self.assertEqual(ref.shape, (200, 22, 3))
        err = np.abs(m.joints.astype(np.float64) - ref).max()
        self.assertLessEqual(err, 1e-6, f"joints differ from the CLI's .json by {err} m")
        assert_same_bytes(self, m.json(), read(out + ".json"), "json")
        self.assertEqual(m.bvh(), read(out + ".bvh"))
        self.assertEqual(m.npy(), read(out + ".npy"))
        self.assertEqual(m.glb(), read(out + ".glb"))
        self.assertEqual(m.glb()[:4], b"glTF")
        # save() writes the same file and the CLI's side file beside a BVH.
        m.save(self.path("saved.bvh"))
        self.assertEqual(read(self.path("saved.bvh")), read(out + ".bvh"))
        cli_side = json.loads(read(out + ".bvh.json"))
        self.assertEqual(json.loads(read(self.path("saved.bvh.json"))), dict(cli_side, output="saved.bvh"))
        for ext in ("bvh", "npy", "glb"):
            assert_same_bytes(self, m.side_file(f"walk.{ext}"), read(f"{out}.{ext}.json"), f"{ext}.json")
        # The module's own rebuild of it, for a library without pf_result_side_file.
        assert_same_bytes(self, side_json(m.json(), "walk.bvh"), read(out + ".bvh.json"), "rebuilt side file")
        self.assertEqual(side_json(m.json(), "walk.npy"), read(out + ".npy.json"))

    def test_two_prompts_mix_fps_and_no_cleanup(self):
        out = self.path("take.json")
        self.run_cli(WALK, "--seconds", "3", "--then", "a person jumps", "--frames", "45", "--mix", "a person waves",
                     "--mix-weight", "0.3", "--fps", "30", "--tempo", "1.2", "--seed", "7", "--guidance", "3",
                     "--steps", "6", "--no-cleanup", "-o", out)
        m = model().generate([{"text": WALK, "seconds": 3},
                              {"text": "a person jumps", "frames": 45, "mix": ("a person waves", 0.3)}],
                             fps=30, tempo=1.2, seed=7, guidance=3, steps=6, cleanup=False)
        assert_same_bytes(self, m.json(), read(out), "json")
        self.assertEqual([s[2] for s in m.segments], [WALK, "a person jumps"])
        self.assertEqual(m.segments[-1][1], len(m))

    def test_loop_in_place(self):
        out = self.path("loop.bvh")
        self.run_cli("a person runs", "--seconds", "3", "--loop", "--in-place", "--seed", "2", "-o", out)
        m = model().generate("a person runs", seconds=3, loop=True, in_place=True, seed=2)
        self.assertEqual(m.bvh(), read(out))

    def test_generate_json_is_the_same_request(self):
        out = self.path("walk.bvh")
        self.run_cli(WALK, "--seconds", "10", "--seed", "1", "-o", out)
        m = model().generate_json({"prompts": [{"text": WALK, "seconds": 10}], "seed": 1, "format": "bvh"})
        self.assertEqual(m.file(), read(out))
        self.assertEqual(m.bvh(), read(out))
        m = model().generate_json('{"prompts": [{"text": "a person walks forward", "seconds": 10}], "seed": 1}')
        self.assertEqual(m.joints.shape, (200, 22, 3))


class ErrorTest(unittest.TestCase):
    """A bad request raises with the field named, the status set and nothing half made."""

    def assert_bad(self, fn, *names):
        with self.assertRaises(phasefusion.BadInputError) as cm:
            fn()
        e = cm.exception
        self.assertEqual(e.status, 1)
        self.assertIsInstance(e, phasefusion.Error)
        self.assertIsInstance(e, ValueError)
        for name in names:
            self.assertIn(name, str(e))
        return e

    def test_library_names_the_field(self):
        self.assert_bad(lambda: model().generate(WALK, seconds=2, fps=500), "fps")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, tempo=5), "tempo")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, guidance=50), "guidance")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, steps=0), "steps")
        self.assert_bad(lambda: model().generate(WALK, seconds=1e6), "seconds")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, start_pose=np.zeros(5, np.float32)), "start_pose")
        self.assert_bad(lambda: model().generate([WALK, "a person jumps"], seconds=2, loop=True), "loop")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, in_place=True), "in_place")
        self.assert_bad(lambda: model().generate({"text": WALK, "seconds": 2,
                                                  "mix": {"text": "a person waves", "weight": 2}}), "mix")

    def test_python_side_names_the_field(self):
        self.assert_bad(lambda: model().generate([WALK, {"text": "x", "secs": 2}]), "prompts[1].secs")
        self.assert_bad(lambda: model().generate([{"seconds": 2}]), "prompts[0].text")
        self.assert_bad(lambda: model().generate(WALK, seconds=0), "seconds")
        self.assert_bad(lambda: model().generate(WALK, seconds="ten"), "seconds")
        self.assert_bad(lambda: model().generate(WALK, seed=-1), "seed")
        self.assert_bad(lambda: model().generate([]), "prompts")
        self.assert_bad(lambda: model().generate({"text": WALK, "seconds": 2, "frames": 40}), "prompts[0]")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, mix_weight=0.5), "mix_weight")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, progress=5), "progress")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, start_pose="abc"), "start_pose")
        self.assert_bad(lambda: model().generate(WALK, seconds=2, start_pose=np.zeros((2, 3, 263))), "start_pose")

    def test_generate_json_names_the_field(self):
        self.assert_bad(lambda: model().generate_json({"prompts": [{"text": WALK, "seconds": 100}]}),
                        "prompts[0].seconds")
        self.assert_bad(lambda: model().generate_json({"prompts": [{"text": WALK}], "colour": 1}), "colour")
        self.assert_bad(lambda: model().generate_json("{not json"))

    def test_missing_model_file(self):
        missing = os.path.join(tempfile.gettempdir(), "pf-no-such-model.pfb")
        with self.assertRaises(phasefusion.Error) as cm:
            phasefusion.Model(missing)
        self.assertIn(missing, str(cm.exception))
        # The CLI calls a missing --model bad input (exit 2); the header's PF_ERROR_IO ("a file
        # could not be read") would fit too. Either, never an internal fault.
        self.assertIn(cm.exception.status, (1, 2))

    def test_unknown_formats(self):
        m = model().generate(WALK, frames=20)
        self.assert_bad(lambda: m.file("fbx"), "fbx")
        self.assert_bad(lambda: m.save("x.fbx"), "x.fbx", ".glb")


class ProgressTest(unittest.TestCase):
    def test_progress_counts_every_step(self):
        calls = []
        model().generate(WALK, frames=40, steps=5, progress=lambda done, total: calls.append((done, total)))
        self.assertEqual(calls, [(i, 5) for i in range(1, 6)])

    def test_returning_true_cancels(self):
        calls = []

        def cancel_at_2(done, total):
            calls.append(done)
            return done == 2

        with self.assertRaises(phasefusion.Cancelled) as cm:
            model().generate(WALK, frames=40, steps=10, progress=cancel_at_2)
        self.assertEqual(cm.exception.status, 3)
        self.assertEqual(calls, [1, 2])
        with self.assertRaises(phasefusion.Cancelled):
            model().generate_json({"prompts": [{"text": WALK}]}, progress=lambda d, t: True)
        # The model is fine afterwards.
        self.assertEqual(model().generate(WALK, frames=20).joints.shape, (20, 22, 3))

    def test_ctrl_c_stops_at_the_next_step(self):
        # SIGINT while the library computes (from another thread, 50 ms in): Python handles it as
        # the next callback starts, which must cancel and raise KeyboardInterrupt, not be printed
        # and ignored by ctypes (then the whole request would run on).
        calls = []

        def progress(done, total):
            if done == 1:
                threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
            calls.append(done)

        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)
        with self.assertRaises(KeyboardInterrupt):
            model().generate([WALK] * 4, seconds=30, steps=1000, progress=progress)
        self.assertLess(len(calls), 4000, "ran to the end")
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)  # put back

    def test_an_exception_in_the_callback_is_raised_from_generate(self):
        def broken(done, total):
            raise KeyError("inside the callback")

        with self.assertRaises(KeyError):
            model().generate(WALK, frames=20, progress=broken)


class ModuleCLITest(TempDirTest):
    """python3 -m phasefusion against phasefusion generate: same bytes, same printed path."""

    def test_same_bytes_and_printed_path(self):
        for ext in ("json", "bvh", "npy", "glb"):
            ref, got = self.path(f"ref.{ext}"), self.path(f"got.{ext}")
            self.run_cli(WALK, "--seconds", "10", "--seed", "1", "-o", ref)
            r = py_module(WALK, "--seconds", "10", "--seed", "1", "-o", got)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(r.stdout, got + "\n")
            assert_same_bytes(self, read(got), read(ref), ext)
            if ext != "json":  # the side file: byte for byte but its own name
                assert_same_bytes(self, read(got + ".json"), read(ref + ".json").replace(b'"ref.', b'"got.'),
                                  ext + ".json")
        self.assertEqual(sorted(os.listdir(self.dir)), sorted(
            [f"{w}.{e}" for w in ("got", "ref") for e in ("json", "bvh", "bvh.json", "npy", "npy.json", "glb",
                                                           "glb.json")]))
        # A relative -o is printed as given, as the CLI prints it.
        r = py_module(WALK, "--frames", "20", "-o", "rel.bvh", cwd=self.dir)
        self.assertEqual((r.returncode, r.stdout), (0, "rel.bvh\n"), r.stderr)

    def test_the_flags(self):
        ref, got = self.path("ref.json"), self.path("got.json")
        self.run_cli("a person runs", "--seconds", "4", "--loop", "--in-place", "--fps", "60", "--tempo", "0.8",
                     "--steps", "4", "--guidance", "2", "--seed", "9", "--no-cleanup", "-o", ref)
        r = py_module("a person runs", "--seconds", "4", "--loop", "--in-place", "--fps", "60", "--tempo", "0.8",
                      "--steps", "4", "--guidance", "2", "--seed", "9", "--no-cleanup", "-o", got)
        self.assertEqual(r.returncode, 0, r.stderr)
        assert_same_bytes(self, read(got), read(ref), "json")
        ref, got = self.path("ref2.bvh"), self.path("got2.bvh")
        self.run_cli(WALK, "--seconds", "2", "--then", "a person jumps", "--seconds", "3", "-o", ref)
        r = py_module(WALK, "a person jumps", "--seconds", "2", "--seconds", "3", "-o", got)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read(got), read(ref))

    def test_bad_input_exits_2_and_writes_nothing(self):
        cases = [
            ([WALK, "-o", self.path("x.abc")], "unknown extension"),
            ([WALK, "--seconds", "2", "--fps", "500", "-o", self.path("x.json")], "error: --fps: "),
            ([WALK, "b", "--seconds", "2", "--seconds", "5000", "-o", self.path("x.json")],
             "error: TEXT 2's --seconds: "),
            (["-o", self.path("x.json")], "TEXT"),
            ([WALK, "--seconds", "2", "--in-place", "-o", self.path("x.json")], "--in-place"),
            ([WALK, "--seconds", "2", "--model", self.path("none.pfb"), "-o", self.path("x.json")], "none.pfb"),
            ([WALK, "b", "c", "--seconds", "1", "--seconds", "2", "-o", self.path("x.json")], "--seconds"),
            ([WALK, "--seconds", "ten", "-o", self.path("x.json")], "--seconds"),
            ([WALK, "--seconds", "2", "-o", os.path.join(self.dir, "no", "such", "dir.json")], "dir.json"),
        ]
        for args, needle in cases:
            r = py_module(*args)
            self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
            self.assertIn(needle, r.stderr, args)
            self.assertIn("error", r.stderr, args)
            self.assertEqual(r.stdout, "", args)
        self.assertEqual(os.listdir(self.dir), [])

    def test_unknown_words_warn_as_the_cli_does(self):
        text = "a person flibbertigibbets forward"
        ref = self.run_cli(text, "--frames", "20", "-o", self.path("ref.json"))
        r = py_module(text, "--frames", "20", "-o", self.path("got.json"))
        self.assertEqual(r.returncode, 0, r.stderr)
        warning = [line for line in ref.stderr.split("\n") if "warning" in line]
        self.assertEqual(len(warning), 1, ref.stderr)
        self.assertEqual([line for line in r.stderr.split("\n") if "warning" in line], warning)

    def test_help(self):
        r = subprocess.run([sys.executable, "-m", "phasefusion", "--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0)
        for flag in ("--seconds", "--out", "--seed", "--fps", "--tempo", "--loop", "--in-place", "--no-cleanup",
                     "--steps", "--guidance", "--model"):
            self.assertIn(flag, r.stdout)
        self.assertIn("(default: 20)", r.stdout)  # --fps's default, read from the library


class DocTest(TempDirTest):
    """docs/library.md's Python example is python/examples/walk.py, and prints what the page shows."""

    def block(self, doc, marker):
        start = doc.index(f"<!-- example: {marker} -->")
        start = doc.index("\n", doc.index("```", start)) + 1
        return doc[start:doc.index("```", start)]

    def test_example_code_and_output(self):
        root = os.path.abspath(env("PF_SOURCE_DIR"))
        doc = read(os.path.join(root, "docs", "library.md")).decode("utf-8")
        example = os.path.join(root, "python", "examples", "walk.py")
        code = read(example).decode("utf-8").split('"""', 2)[2].lstrip("\n")
        self.assertEqual(self.block(doc, "python-walk"), code, "docs/library.md shows another example")
        r = subprocess.run([sys.executable, example], cwd=self.dir, capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout, self.block(doc, "python-walk-output"))
        self.assertEqual(sorted(os.listdir(self.dir)), ["take.json", "walk.bvh", "walk.bvh.json"])


class InstallTest(TempDirTest):
    """cmake --install puts the package where the prefix's python finds it, and the package finds the
    installed library (not the build tree's) and the installed model."""

    def test_installed_package_generates(self):
        prefix = self.path("prefix")
        r = subprocess.run(["cmake", "--install", env("PF_BINARY_DIR"), "--prefix", prefix], capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        inits = [os.path.join(root, "__init__.py") for root, _, files in os.walk(prefix)
                 if os.path.basename(root) == "phasefusion" and "__init__.py" in files]
        self.assertEqual(len(inits), 1, inits)
        site = os.path.dirname(os.path.dirname(inits[0]))
        script = ("import phasefusion, os; m = phasefusion.Model(); "
                  "print(os.path.realpath(phasefusion.library_path())); "
                  "print(m.generate('a person walks forward', seconds=10, seed=1).joints.shape)")
        e = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PHASEFUSION_MODEL")}
        e["PYTHONPATH"] = site
        r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=e, cwd=self.dir,
                           timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        lib, shape = r.stdout.split("\n")[:2]
        self.assertTrue(lib.startswith(os.path.realpath(prefix) + os.sep), lib)
        self.assertEqual(shape, "(200, 22, 3)")
        # The module's CLI from the installed copy.
        r = subprocess.run([sys.executable, "-m", "phasefusion", WALK, "--frames", "20", "-o", "w.bvh"],
                           capture_output=True, text=True, env=e, cwd=self.dir, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout, "w.bvh\n")


if __name__ == "__main__":
    unittest.main()
