#!/usr/bin/env python3
"""Writes a test library for `mwarp batch`: the human clips of ../shared/mocap (every clip whose
18 roles all map, by `mwarp info --json`; 25 of 27) x 3 constraint sets, as constraint files and
one JSON Lines manifest.

Usage: make_library.py MWARP MOCAP_DIR OUT_DIR [--repeat R]

Writes OUT_DIR/constraints/<clip>.<set>.json and OUT_DIR/manifest.jsonl: one job per clip and
set, {"clip": <absolute path>, "constraints": <absolute path>, "output": "out/<clip>.<set>.bvh",
"report": "out/<clip>.<set>.report.json"}, the "feet" set also with "k": 10 and "swivel":
"relative" (per-job options). With --repeat R the jobs are listed R times over (outputs
out/r<i>/...; no reports), for memory measurements. Absolute input paths make every report the
same bytes wherever the manifest is copied (reports name their inputs as given).

The sets use offsets only, scaled by the figure's height (so they fit clips in centimetres,
inches and metres alike), at frames inside every clip:
  hand: right_hand moved by (0.05, 0.05, 0.03) x height at frame F/3;
  feet: left_foot up 0.03 x height at F/2, and the right hand by 0.04 x height at 2F/3;
  root: the root by (0, 0.02, 0.02) x height at F/2, and the left hand by 0.04 x height there.
"""
import json
import os
import subprocess
import sys


def main():
    args = sys.argv[1:]
    repeat = 1
    if "--repeat" in args:
        i = args.index("--repeat")
        repeat = int(args[i + 1])
        del args[i:i + 2]
    mwarp, mocap, out = args
    os.makedirs(os.path.join(out, "constraints"), exist_ok=True)
    jobs = []
    for name in sorted(os.listdir(mocap)):
        if not name.endswith(".bvh"):
            continue
        path = os.path.abspath(os.path.join(mocap, name))
        info = json.loads(subprocess.run([mwarp, "info", "--json", path], capture_output=True,
                                         check=False).stdout)
        if info["missing_roles"]:
            continue
        h = info["measures"]["height"]
        f = info["frames"]
        stem = name[:-4]
        sets = {
            "hand": [{"frame": f // 3, "effector": "right_hand",
                      "offset": [0.05 * h, 0.05 * h, 0.03 * h]}],
            "feet": [{"frame": f // 2, "effector": "left_foot", "offset": [0, 0.03 * h, 0]},
                     {"frame": 2 * f // 3, "effector": "right_hand",
                      "offset": [0.04 * h, 0, 0.04 * h]}],
            "root": [{"frame": f // 2, "effector": "root", "offset": [0, 0.02 * h, 0.02 * h]},
                     {"frame": f // 2, "effector": "left_hand",
                      "offset": [0, 0.04 * h, 0.04 * h]}],
        }
        for set_name, constraints in sets.items():
            cpath = os.path.abspath(os.path.join(out, "constraints", f"{stem}.{set_name}.json"))
            with open(cpath, "w") as fh:
                json.dump({"version": 1, "constraints": constraints}, fh, indent=1)
                fh.write("\n")
            job = {"clip": path, "constraints": cpath}
            if set_name == "feet":
                job.update({"k": 10, "swivel": "relative"})
            jobs.append((stem, set_name, job))
    with open(os.path.join(out, "manifest.jsonl"), "w") as fh:
        for r in range(repeat):
            for stem, set_name, job in jobs:
                j = dict(job)
                if repeat == 1:
                    j["output"] = f"out/{stem}.{set_name}.bvh"
                    j["report"] = f"out/{stem}.{set_name}.report.json"
                else:
                    j["output"] = f"out/r{r}/{stem}.{set_name}.bvh"
                fh.write(json.dumps(j) + "\n")
    print(f"make_library: {len(jobs) * repeat} jobs in {os.path.join(out, 'manifest.jsonl')}")


if __name__ == "__main__":
    main()
