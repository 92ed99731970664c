#!/usr/bin/env python3
# Retargeted clips read back in Blender: `mwarp retarget` outputs imported by Blender's BVH
# importer, their joint names and world joint positions against `mwarp pose` of the same files.
# By hand, not in CI (Blender is heavy): Debian's `blender` (3.4) with its bundled io_anim_bvh
# add-on.
#
#   blender -b --factory-startup --python scripts/blender_retarget_check.py -- \
#       build/apps/mwarp/mwarp OUTDIR --rigs ../shared/mocap/cmu_05_20_dance_daz.bvh,... \
#       ../shared/mocap/cmu_02_01_walk.bvh ...
#
# Per source clip and rig: the source cut to its first 240 frames (as tests/retarget does) is
# retargeted onto the rig (`mwarp retarget CUT --to RIG -o OUTDIR/<source>__<rig>.bvh --report
# ...json`); the output is imported as an armature (axes kept: forward Y, up Z, so the armature's
# frame is the file's; scale 1); at four frames (first, a third, two thirds, last) the world head
# of every pose bone is compared with `mwarp pose OUT --frames A:B --json` of the joint of the
# same name. The table gives, per pair: the output's joints Blender names as the rig does (every
# JOINT of the rig's HIERARCHY, in its spelling), the largest position difference over the four
# frames as a share of the figure's height (the rest pose's extent along the report's up axis),
# and whether it is within 1e-4 (the written numbers' rounding is far below).
#
# Blender 3.4's importer opens the file with open(path, 'rU'), a mode Python 3.11 refuses: the
# script wraps builtins.open to drop the 'U'.
import builtins
import json
import math
import os
import re
import subprocess
import sys

import bpy  # noqa: E402  (only inside Blender)

_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u


def joint_names(path):
    with _open(path, "r", newline=None) as f:
        head = f.read().split("MOTION", 1)[0]
    return re.findall(r"(?:ROOT|JOINT)\s+(\S+)", head)


def cut(path, out, frames):
    """The file's header and its first `frames` frame lines (bytes kept)."""
    with _open(path, "rb") as f:
        lines = f.read().splitlines(keepends=True)
    head, i = [], 0
    for i, line in enumerate(lines):
        head.append(line)
        if line.strip().startswith(b"Frame Time"):
            break
    body = [l for l in lines[i + 1:] if l.strip()][:frames]
    for k, line in enumerate(head):
        if line.strip().startswith(b"Frames:"):
            end = b"\r\n" if line.endswith(b"\r\n") else b"\n"
            head[k] = b"Frames: %d" % len(body) + end
    with _open(out, "wb") as f:
        f.write(b"".join(head + body))
    return len(body)


def mwarp_pose(mwarp, path, first, last):
    out = subprocess.run([mwarp, "pose", path, "--frames", "%d:%d" % (first, last), "--json"],
                         capture_output=True, text=True, check=True).stdout
    return {fr["frame"]: {j["joint"]: j["position"] for j in fr["joints"]}
            for fr in json.loads(out)["frames"]}


def blender_heads(path, frames):
    """World heads of the armature's pose bones at each file frame in `frames`."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z", global_scale=1.0,
                            frame_start=1, use_fps_scale=False, update_scene_fps=False,
                            update_scene_duration=True, rotate_mode="NATIVE")
    arm = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"][0]
    out = {}
    for f in frames:
        bpy.context.scene.frame_set(f + 1)
        bpy.context.view_layer.update()
        out[f] = {pb.name: list(arm.matrix_world @ pb.head) for pb in arm.pose.bones}
    return out


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    mwarp, outdir = argv[0], argv[1]
    rigs = argv[argv.index("--rigs") + 1].split(",")
    sources = [a for k, a in enumerate(argv[2:], 2) if a != "--rigs" and argv[k - 1] != "--rigs"]
    os.makedirs(outdir, exist_ok=True)
    rows, worst = [], 0.0
    for src in sources:
        name = os.path.basename(src)[:-4]
        cut_path = os.path.join(outdir, name + ".cut.bvh")
        n = cut(src, cut_path, 240)
        for rig in rigs:
            rname = os.path.basename(rig)[:-4]
            if rname == name:
                continue
            out = os.path.join(outdir, "%s__%s.bvh" % (name, rname))
            rep = out[:-4] + ".report.json"
            rc = subprocess.run([mwarp, "retarget", cut_path, "--to", rig, "-o", out, "--report",
                                 rep, "-q"]).returncode
            if rc not in (0, 4):
                rows.append((name, rname, "retarget exit %d" % rc, "", "", "no"))
                continue
            report = json.load(_open(rep))
            height = report["summary"]["height"]
            frames = sorted({0, n // 3, 2 * n // 3, n - 1})
            mw = mwarp_pose(mwarp, out, frames[0], frames[-1])
            bl = blender_heads(out, frames)
            names = joint_names(rig)
            named = sum(1 for j in names if j in bl[frames[0]])
            err = 0.0
            for f in frames:
                for j in names:
                    if j in bl[f]:
                        err = max(err, math.dist(bl[f][j], mw[f][j]))
            rel = err / height if height > 0 else float("inf")
            worst = max(worst, rel)
            rows.append((name, rname, "%d/%d" % (named, len(names)), "%d" % len(frames),
                         "%.1e" % rel, "yes" if named == len(names) and rel <= 1e-4 else "no"))
    print("| source | rig | joints named as the rig | frames | Blender vs mwarp pose (x height) "
          "| within 1e-4 |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print("| %s | %s | %s | %s | %s | %s |" % r)
    print("worst: %.2e x height over %d pairs" % (worst, len(rows)))


main()
