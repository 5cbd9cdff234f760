# Imports a BVH into Blender headless and prints what a user would check: bones, frames, frame
# rate, and the world positions of a few joints against generate's .json joints (metres).
#   blender -b --python scripts/blender_check_bvh.py -- walk.bvh walk.json
# Blender 3.4's importer opens files with mode "rU", which Python 3.11 refuses; patched here.
import builtins
import json
import sys

_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u

import bpy  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
bvh_path, json_path = argv[0], argv[1] if len(argv) > 1 else None
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=0.01, update_scene_fps=True,
                        update_scene_duration=True, axis_forward="-Z", axis_up="Y")
arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
action = arm.animation_data.action
first, last = (int(round(f)) for f in action.frame_range)
print(f"blender: {len(arm.data.bones)} bones, action frames {first}..{last}, "
      f"fps {scene.render.fps / scene.render.fps_base:.3f}")
if json_path:
    ref = json.load(_open(json_path))
    names = ref["skeleton"]["joints"]
    worst, total, n, worst_joint = 0.0, 0.0, 0, ""
    for t in range(0, len(ref["joints"]), 10):
        scene.frame_set(first + t)
        for j, name in enumerate(names):
            bone = arm.pose.bones.get(name)
            if bone is None:
                continue
            p = arm.matrix_world @ bone.head
            # Blender is Z up; the BVH (and the JSON) is Y up: Blender (x, y, z) = ours (x, -z, y).
            x, y, z = ref["joints"][t][j]
            d = ((p.x - x) ** 2 + (p.y + z) ** 2 + (p.z - y) ** 2) ** 0.5
            total, n = total + d, n + 1
            if d > worst:
                worst, worst_joint = d, f"{name} at frame {t}"
    print(f"blender: joint positions vs {json_path}: mean {total / n * 1000:.1f} mm, "
          f"worst {worst * 1000:.1f} mm ({worst_joint}), {n} joint-frames")
