#!/usr/bin/env python3
# How Blender's BVH importer reads position channels, against mwarp's reading (`mwarp info
# --json`), clip by clip. By hand, not in CI (Blender is heavy): Debian's `blender` (3.4) with its
# bundled io_anim_bvh add-on.
#
#   blender -b --factory-startup --python scripts/blender_position_check.py -- \
#       build/apps/mwarp/mwarp ../shared/mocap/*.bvh
#
# Per clip: a copy of the header and the first two frames is imported as an armature (axes kept:
# forward Y, up Z, so the armature frame is the file's); the world heads of its pose bones at the
# first file frame are compared with an independent FK of that frame (this script's own, in plain
# Python) under each reading: root add / replace x others add / replace. The reading whose joint
# positions match Blender's (to 1e-4 x the figure's size) is Blender's; "both" where the readings
# coincide (zero OFFSETs under the position channels, or no position channels). The table prints
# clip, mwarp's reading, Blender's reading and whether they agree.
#
# Blender 3.4's importer opens the file with open(path, 'rU'), a mode Python 3.11 refuses: the
# script wraps builtins.open to drop the 'U'.
import builtins
import json
import math
import os
import subprocess
import sys
import tempfile

import bpy  # noqa: E402  (only inside Blender)

_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u


def parse(path):
    """Joints (name, parent, offset, channels) and the first frame's values."""
    with _open(path, "r", newline=None) as f:
        text = f.read()
    head, motion = text.split("MOTION", 1)
    tokens = head.split()
    joints, stack, i, end_site = [], [], 0, False
    while i < len(tokens):
        t = tokens[i]
        if t in ("ROOT", "JOINT"):
            joints.append({"name": tokens[i + 1], "parent": stack[-1] if stack else -1})
            i += 2
            continue
        if t == "End":
            end_site = True
            i += 2
            continue
        if t == "{":
            stack.append(len(joints) - 1 if not end_site else -2)
        elif t == "}":
            if stack.pop() == -2:
                end_site = False
        elif t == "OFFSET":
            if not end_site:
                joints[-1]["offset"] = [float(x) for x in tokens[i + 1:i + 4]]
            i += 4
            continue
        elif t == "CHANNELS":
            n = int(tokens[i + 1])
            joints[-1]["channels"] = tokens[i + 2:i + 2 + n]
            i += 2 + n
            continue
        i += 1
    # End-site entries pushed -2 on the stack; parents are the real joints below.
    lines = [l for l in motion.splitlines() if l.strip()]
    frame = [float(x) for x in lines[2].split()]
    return joints, frame, text


def matmul(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def rot(axis, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    if axis == "X":
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == "Y":
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def fk(joints, frame, root_replace, others_replace):
    """World joint positions, DESIGN.md's convention, with the given reading."""
    out, rots, k = [], [], 0
    for j in joints:
        t = list(j["offset"])
        r = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        replace = root_replace if j["parent"] < 0 else others_replace
        for ch in j.get("channels", []):
            v = frame[k]
            k += 1
            axis = ch[0].upper()
            if ch.lower().endswith("position"):
                a = "XYZ".index(axis)
                t[a] = v if replace else t[a] + v
            else:
                r = matmul(r, rot(axis, v))
        if j["parent"] < 0:
            p, world = t, r
        else:
            pr, pp = rots[j["parent"]], out[j["parent"]]
            p = [pp[i] + sum(pr[i][c] * t[c] for c in range(3)) for i in range(3)]
            world = matmul(pr, r)
        out.append(p)
        rots.append(world)
    return out


def blender_heads(path, text, names):
    """World heads of the armature's pose bones at the first file frame."""
    head, motion = text.split("MOTION", 1)
    lines = motion.splitlines()
    body = [l for l in lines if l.strip()]
    short = head + "MOTION\nFrames: 2\n" + body[1] + "\n" + body[2] + "\n" + (
        body[3] if len(body) > 3 else body[2]) + "\n"
    with tempfile.NamedTemporaryFile("w", suffix=".bvh", delete=False) as f:
        f.write(short)
        tmp = f.name
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=tmp, axis_forward="Y", axis_up="Z", global_scale=1.0,
                            frame_start=1, use_fps_scale=False, update_scene_fps=False,
                            update_scene_duration=True, rotate_mode="NATIVE")
    os.unlink(tmp)
    arm = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"][0]
    bpy.context.scene.frame_set(1)
    bpy.context.view_layer.update()
    heads = {}
    for pb in arm.pose.bones:
        h = arm.matrix_world @ pb.head
        heads[pb.name] = [h.x, h.y, h.z]
    return [heads.get(n) for n in names]


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    mwarp, clips = argv[0], argv[1:]
    rows = []
    for path in clips:
        joints, frame, text = parse(path)
        names = [j["name"] for j in joints]
        # `info` prints its JSON also where roles are missing (exit 6, the pybvh fixtures).
        info = json.loads(subprocess.run([mwarp, "info", path, "--json"], capture_output=True,
                                         text=True).stdout)
        mw = info["position_channels"]
        heads = blender_heads(path, text, names)
        readings = {}
        for rr in (False, True):
            for orr in (False, True):
                readings[(rr, orr)] = fk(joints, frame, rr, orr)
        base = readings[(False, False)]
        lo = [min(p[i] for p in base) for i in range(3)]
        hi = [max(p[i] for p in base) for i in range(3)]
        size = math.dist(lo, hi) or 1.0

        def err(ps):
            return max(math.dist(a, b) for a, b in zip(ps, heads) if b is not None)

        match = [k for k, ps in readings.items() if err(ps) <= 1e-4 * size]
        def word(v):
            return "replace" if v else "add"
        roots = sorted({word(k[0]) for k in match})
        others = sorted({word(k[1]) for k in match})
        blender = ("root " + ("/".join(roots) or "?") + ", others " + ("/".join(others) or "?"))
        agree = (mw["root"] in roots and mw["others"] in others) if match else False
        best = min(err(ps) for ps in readings.values()) / size
        rows.append((os.path.basename(path), "root %s, others %s" % (mw["root"], mw["others"]),
                     blender, "yes" if agree else "no", best))
    print("| clip | mwarp | Blender 3.4 | agree | Blender vs nearest reading (x size) |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print("| %s | %s | %s | %s | %.1e |" % r)


main()
