#!/usr/bin/python3
"""Prints the --expect arguments of scripts/browser/check_page.py for the page of one edit, from
the edit's inputs and outputs alone (independent of mwarp's page code):

  svg.channel      = channels whose value differs by more than 1e-9 on some frame (both BVH files'
                     motion sections read here)
  svg.pose         = 2 x the distinct constrained frames (front and side per key frame)
  svg .stick-figure = 4 x those frames (original and edited in each pose)
  svg.trajectory   = 2 x the distinct effectors (top and side view each)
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
    changed = sum(1 for c in range(len(original[0]))
                  if any(abs(a[c] - b[c]) > 1e-9 for a, b in zip(original, edited)))
    frames = {c["frame"] for c in report["constraints"]}
    effectors = {c["effector"] for c in report["constraints"]}
    for e in (f"svg.channel={changed}", f"svg.pose={2 * len(frames)}",
              f"svg .stick-figure={4 * len(frames)}", f"svg.trajectory={2 * len(effectors)}",
              f"table.constraints tr={len(report['constraints']) + 1}"):
        print(f"--expect={e}")


if __name__ == "__main__":
    main()
