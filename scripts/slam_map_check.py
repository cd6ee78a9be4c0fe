#!/usr/bin/env python3
"""Checks a saved SLAM map (bcm slam --save-map) against a log's reference.

For the scans FIRST..LAST of a CARMEN FLASER log whose x y theta is a
reference (Radish: GMapping), prints
  - every loop-closure constraint of the map with an end among them: its
    disagreement with the reference's relative pose of the two scans, and
    the map's own (solved poses);
  - with --relations: every relation (Kuemmerle et al. format, t1 t2 dx dy
    dz droll dpitch dyaw) with an end among them, the error of the map's
    poses and of the reference's;
  - per scan, the median over the scans of other passes (more than 20 scans
    apart in the log, within 2 m by the reference) of the difference between
    the map's and the reference's relative pose (m): how far the scan sits
    off the rest of the map, as the reference has it.

  scripts/slam_map_check.py MAP.bcmmap LOG FIRST LAST [--relations FILE]

Keyframes are matched to scans by time (1 ms); the map file layout is in
docs/slam.md ("The map file").
"""
import argparse
import bisect
import gzip
import math
import struct


def read_map(path):
    data = open(path, "rb").read()
    if data[:8] != b"BCMSLAM1":
        raise SystemExit(f"{path}: not a bcm SLAM map (magic)")
    payload, at = data[20:-4], 0

    def take(fmt):
        nonlocal at
        values = struct.unpack_from("<" + fmt, payload, at)
        at += struct.calcsize("<" + fmt)
        return values

    (beams,) = take("I")
    take("4d")
    (length,) = take("Q")
    at += length
    keyframes = []
    for _ in range(take("Q")[0]):
        x, y, theta = take("3d")
        take("i")
        (t,) = take("d")
        at += 8 * beams
        keyframes.append((x, y, theta, t))
    constraints = []
    for _ in range(take("Q")[0]):
        a, b = take("2q")
        pose = take("3d")
        take("9d")
        (kind,) = take("B")
        constraints.append((a, b, pose, kind))
    return keyframes, constraints


def read_log(path):
    opener = gzip.open if path.endswith(".gz") else open
    times, poses = [], []
    for line in opener(path, "rt"):
        if not line.startswith("FLASER"):
            continue
        f = line.split()
        n = int(f[1])
        poses.append(tuple(map(float, f[2 + n:5 + n])))
        times.append(float(f[8 + n]))
    return times, poses


def between(a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    c, s = math.cos(a[2]), math.sin(a[2])
    dth = math.atan2(math.sin(b[2] - a[2]), math.cos(b[2] - a[2]))
    return (c * dx + s * dy, -s * dx + c * dy, dth)


def distance(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("map")
    parser.add_argument("log")
    parser.add_argument("first", type=int)
    parser.add_argument("last", type=int)
    parser.add_argument("--relations")
    args = parser.parse_args()
    keyframes, constraints = read_map(args.map)
    times, reference = read_log(args.log)

    def scan_of(t):
        i = bisect.bisect_left(times, t - 1e-3)
        return i if i < len(times) and abs(times[i] - t) < 1e-3 else None

    scans = [scan_of(k[3]) for k in keyframes]
    if None in scans:
        raise SystemExit("a keyframe's time matches no scan of the log")
    # Every scan's map pose: the keyframe's, or the last keyframe's before it
    # (scans between keyframes are not in the map file).
    pose = {}
    for k, i in enumerate(scans):
        pose[i] = keyframes[k][:3]
    inside = range(args.first, args.last + 1)
    print("loop closures (map kind 2) with an end in", args.first, "..", args.last)
    for a, b, T, kind in constraints:
        sa, sb = scans[a], scans[b]
        if kind != 2 or abs(sa - sb) < 2 or (sa not in inside and sb not in inside):
            continue
        ref = between(reference[sa], reference[sb])
        solved = between(keyframes[a], keyframes[b])
        print(f"  scans {sa} -> {sb}: constraint off the reference {distance(T, ref):.3f} m, "
              f"solved poses {distance(solved, ref):.3f} m")
    if args.relations:
        print("relations with an end in", args.first, "..", args.last)
        for line in open(args.relations):
            f = line.split()
            a, b = scan_of(float(f[0])), scan_of(float(f[1]))
            if a is None or b is None or a not in pose or b not in pose:
                continue
            if a not in inside and b not in inside:
                continue
            truth = (float(f[2]), float(f[3]), float(f[7]))
            e_map = between(pose[a], pose[b])
            e_ref = between(reference[a], reference[b])
            print(f"  {a} -> {b}: map {distance(e_map, truth):.3f} m, "
                  f"reference {distance(e_ref, truth):.3f} m")
    print("median offset from the other passes (m):")
    row = []
    for i in inside:
        if i not in pose:
            continue
        offsets = sorted(
            distance(between(pose[j], pose[i]), between(reference[j], reference[i]))
            for j in pose
            if abs(i - j) > 20 and distance(reference[i], reference[j]) < 2.0)
        if offsets:
            row.append(f"{i}:{offsets[len(offsets) // 2]:.2f}")
    print("  " + " ".join(row))


if __name__ == "__main__":
    main()
