#!/usr/bin/env python3
"""ATE of an MRPT icp-slam log_estimated_path.txt against the truth records of a bcm log.

Usage: ate_mrpt.py LOG.jsonl OUT_ICP/log_estimated_path.txt SCAN_INDEX.csv [--tum OUT.tum]

log_estimated_path.txt has "step x y yaw" per processed observation and no time stamps.
carmen2rawlog emits, for every ROBOTLASER1 line, an odometry observation followed by the
laser scan, so step 2k is the odometry of scan k and step 2k+1 is the pose after scan k was
processed.  Scan k's time comes from SCAN_INDEX.csv (written by project_log_to_carmen.py);
the truth is matched to it within 1 ms.  The alignment / RMSE is exactly ate_t.py's
(2D rigid, no scale, closed form; per-tenth RMSE).
"""
import json
import math
import sys


def main():
    log, path, index = sys.argv[1:4]
    tum = sys.argv[sys.argv.index('--tum') + 1] if '--tum' in sys.argv else None
    truth = {}
    for l in open(log):
        if '"truth"' in l:
            j = json.loads(l)
            p = j['T_map_base']
            truth[round(j['t'], 3)] = (p['x_m'], p['y_m'])
    times = []
    for l in open(index):
        if l.startswith('scan_index'):
            continue
        i, t = l.split(',')
        times.append(float(t))
    steps = {}
    for l in open(path):
        f = l.split()
        if len(f) >= 4:
            steps[int(f[0])] = tuple(map(float, f[1:4]))
    nsteps = len(steps)
    if nsteps != 2 * len(times):
        print('WARNING: %d path steps but %d scans (expected 2 per scan)' % (nsteps, len(times)))
    R = []
    E = []
    T = []
    missing = 0
    for k, t in enumerate(times):
        s = steps.get(2 * k + 1)
        if s is None:
            missing += 1
            continue
        key = round(t, 3)
        if key not in truth or abs(key - t) > 1e-3:
            missing += 1
            continue
        R.append(truth[key])
        E.append((s[0], s[1]))
        T.append((t, s))
    if tum:
        with open(tum, 'w') as f:
            f.write('# t x y z qx qy qz qw (from %s)\n' % path)
            for t, (x, y, th) in T:
                f.write('%.6f %.6f %.6f 0 0 0 %.9f %.9f\n' % (t, x, y, math.sin(th / 2), math.cos(th / 2)))
    # --- from here identical to ate_t.py ---
    n = len(R)
    mr = (sum(r[0] for r in R) / n, sum(r[1] for r in R) / n)
    me = (sum(e[0] for e in E) / n, sum(e[1] for e in E) / n)
    sc = sd = 0
    for r, e in zip(R, E):
        a = (e[0] - me[0], e[1] - me[1]); b = (r[0] - mr[0], r[1] - mr[1])
        sd += a[0] * b[0] + a[1] * b[1]; sc += a[0] * b[1] - a[1] * b[0]
    th = math.atan2(sc, sd); c, s = math.cos(th), math.sin(th)
    err = []
    for r, e in zip(R, E):
        a = (e[0] - me[0], e[1] - me[1]); x = c * a[0] - s * a[1] + mr[0]; y = s * a[0] + c * a[1] + mr[1]
        err.append(math.hypot(x - r[0], y - r[1]))
    k = n // 10
    print('matched %d scans (unmatched %d), path steps %d' % (n, missing, nsteps))
    print('rmse %.4f' % math.sqrt(sum(x * x for x in err) / n), ' per tenth:',
          ' '.join('%.3f' % math.sqrt(sum(x * x for x in err[i * k:(i + 1) * k]) / k) for i in range(10)),
          ' max %.3f' % max(err))


if __name__ == '__main__':
    main()
