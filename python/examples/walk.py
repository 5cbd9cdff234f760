"""docs/library.md, "Python": the README's walk and a three-prompt take through the phasefusion
module. Run from the repository root after building:
    PYTHONPATH=build/python /usr/bin/python3 python/examples/walk.py
It writes walk.bvh (+ walk.bvh.json) and take.json into the current folder. tests/python checks
that its output is the one docs/library.md shows."""
import json

import numpy as np

import phasefusion

model = phasefusion.Model()  # the bundled default model
print(model.name, model.digest[:12])

walk = model.generate("a person walks forward", seconds=10, seed=1)
print(walk)
print("joints", walk.joints.shape, walk.joints.dtype)  # [T, 22, 3] metres, Y up
print("pelvis height at frame 0: %.2f m" % walk.root[0, 1])
print("ground covered: %.1f m" % np.linalg.norm(walk.root[-1, [0, 2]] - walk.root[0, [0, 2]]))
print("left heel planted in %d of %d frames" % (walk.contacts[:, 0].sum(), len(walk)))
walk.save("walk.bvh")  # the bytes `phasefusion generate ... -o walk.bvh` writes, and walk.bvh.json

take = model.generate([{"text": "a person walks forward", "seconds": 4},
                       {"text": "someone waves with the right arm", "seconds": 3},
                       {"text": "a person runs", "seconds": 6}], seed=1)
for start, end, text in take.segments:
    print("frames %3d to %3d: %s" % (start, end, text))
take.save("take.json")  # the viewer's format: open it in `phasefusion serve`'s page
print("take.json fps:", json.loads(take.json())["fps"])

try:
    model.generate("a person walks forward", seconds=5, fps=500)
except phasefusion.BadInputError as e:
    print("BadInputError:", e)

steps = []
try:
    model.generate("a person jumps", seconds=2, progress=lambda done, total: steps.append(done) or done == 3)
except phasefusion.Cancelled:
    print("Cancelled after steps", steps)
