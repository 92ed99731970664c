#!/usr/bin/python3
"""Prints the --expect arguments of scripts/browser/check_page.py for the page of one edit, from
the edit's inputs and outputs alone (independent of mwarp's page code):

  svg.channel      = per channel whose value differs by more than 1e-9 on some frame (both BVH
                     files' motion sections read here), one chart per change: its runs of changed
                     frames, merged where at most max(30, frames // 10) frames apart (plot.h)
  [data-channel]   = distinct channels among them: the channels that changed
  svg.pose         = 2 x the distinct constrained frames (front and side per key frame)
  svg .stick-figure = 4 x those frames (original and edited in each pose)
  svg.trajectory:not(.whole) = 2 x the distinct effectors (top and side view each)
  svg.trajectory.whole = the same again on a clip of more than 600 frames whose effectors' keys
                     cover less than half of it (the whole-clip paths behind <details>), else 0
  table.constraints tr = constraints + 1 (the header row)

Usage: tests/infra/plot_expect.py ORIGINAL.bvh EDITED.bvh REPORT.json
"""
import json
import sys


def motion(path):
    rows, seen = [], False
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if seen:
                if line.strip():
                    rows.append([float(x) for x in line.split()])
            elif line.strip().startswith("Frame Time:"):
                seen = True
    return rows


def main():
    original, edited, report = motion(sys.argv[1]), motion(sys.argv[2]), json.load(open(sys.argv[3]))
    assert len(original) == len(edited), "frame counts differ"
    n = len(original)
    gap = max(30, n // 10)
    changed = charts = 0
    for c in range(len(original[0])):
        runs = 0
        last = None
        for f in range(n):
            if abs(original[f][c] - edited[f][c]) <= 1e-9:
                continue
            if last is None or f - last > gap:
                runs += 1
            last = f
        changed += runs > 0
        charts += runs
    frames = {c["frame"] for c in report["constraints"]}
    effectors = {c["effector"] for c in report["constraints"]}
    # Whole-clip trajectories: per effector joint, its keys' windows widened by half their length,
    # merged; any joint covering less than half a clip of more than 600 frames adds them all.
    whole = 0
    if n > 600:
        for e in effectors:
            cover = set()
            for c in report["constraints"]:
                if c["effector"] != e:
                    continue
                a, b = c["window"]
                pad = max(3, (b - a) // 2)
                cover.update(range(max(0, a - pad), min(n - 1, b + pad) + 1))
            if 2 * len(cover) <= n:
                whole = 2 * len(effectors)
    for e in (f"svg.channel={charts}", f"svg.channel[data-channel]={charts}",
              f"svg.pose={2 * len(frames)}", f"svg .stick-figure={4 * len(frames)}",
              f"svg.trajectory:not(.whole)={2 * len(effectors)}",
              f"svg.trajectory.whole={whole}",
              f"table.constraints tr={len(report['constraints']) + 1}"):
        print(f"--expect={e}")


if __name__ == "__main__":
    main()
