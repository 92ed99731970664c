#!/usr/bin/env python3
"""A terrain script's route through mwarp: read `mwarp contacts CLIP --json` on standard input,
write a constraint file on standard output that lowers the hips by DROP (share of the figure's
height, default 0.02) over the whole clip while every foot contact holds its foot where it is
(constraint tracks with "hold": true).

    mwarp contacts clip.bvh --json | examples/terrain/contacts_to_holds.py | mwarp edit clip.bvh - -o out.bvh
"""
import json
import sys

drop = float(sys.argv[1]) if len(sys.argv) > 1 else 0.02
found = json.load(sys.stdin)
up = found["ground"]["up"]
last = max((c["end"] for c in found["contacts"]), default=0)
height = found["figure_height"]
constraints = [
    {"frame": f, "effector": "root", "offset": [-drop * height * u for u in up], "k": 10}
    for f in range(0, last + 1, 10)
]
for c in found["contacts"]:
    if c["effector"] in ("left_foot", "right_foot"):
        constraints.append({"frames": [c["start"], c["end"]], "effector": c["effector"],
                            "hold": True, "k": 5})
json.dump({"version": 1, "constraints": constraints}, sys.stdout, indent=1)
sys.stdout.write("\n")
