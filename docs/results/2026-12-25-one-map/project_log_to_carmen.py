#!/usr/bin/env python3
"""Convert a bcm JSON-Lines log into a CARMEN log readable by MRPT's carmen2rawlog.

Standard library only.

Usage: project_log_to_carmen.py LOG.jsonl OUT.carmen.log [--format robotlaser|flaser]
                                [--time-scale S] [--index OUT_index.csv]

Lines written:
  ODOM x y theta tv rv accel timestamp hostname logger_timestamp      (one per odom record;
       MRPT's carmen_log_parse_line ignores ODOM lines, they are there for other readers)
  ROBOTLASER1 laser_type start_angle fov ang_res max_range accuracy remission_mode
       n r1..rn num_remissions laser_x laser_y laser_theta robot_x robot_y robot_theta
       tv rv fwd_safety side_safety turn_axis timestamp hostname logger_timestamp
  (or FLASER n r1..rn laser_x laser_y laser_theta odom_x odom_y odom_theta timestamp host ltime)

Notes from reading MRPT 2.5.8 libs/obs/src/carmen_log_tools.cpp:
  * ROBOTLASER: fov is read into CObservation2DRangeScan::aperture; start_angle is ignored
    (MRPT scans are symmetric: ray i at -aperture/2 + i*aperture/(n-1)).  For 361 beams at
    0.5 deg from -pi/2 this is exactly aperture = pi.  maxRange = max_range; a range
    >= maxRange or <= 0 is marked invalid.
  * FLASER: aperture = laser_front_laser_resolution(deg, default 0.5) * n = 180.5 deg for
    n = 361 (0.14 % angular scale error), maxRange from PARAM robot_front_laser_max (default 81).
  * sensorPose = (laser pose) - (robot pose), so the laser pose goes in the first x y theta
    and the robot (base) odometry in the second, giving sensorPose = T_base_laser and a
    base-frame robot path.
  * The timestamp is converted as microseconds(uint64(1e-6 * timestamp)) (a bug: should be
    1e6).  With a timestamp in seconds every observation would get the same time stamp, which
    breaks CRobot2DPoseEstimator inside CMetricMapBuilderICP.  --time-scale (default 1e12)
    multiplies the seconds written to the timestamp field so that MRPT ends up with the right
    time in microseconds (t_s * 1e12 * 1e-6 us = t_s * 1e6 us).  Use --time-scale 1 for the
    plain CARMEN convention.
"""
import argparse
import json
import math
import sys


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def compose(p, q):
    x, y, th = p
    c, s = math.cos(th), math.sin(th)
    return (x + c * q[0] - s * q[1], y + s * q[0] + c * q[1], wrap(th + q[2]))


def interp(odoms, t, k):
    """odoms: sorted list of (t,x,y,th). k: search hint index. Returns (pose, new_k)."""
    n = len(odoms)
    while k + 1 < n and odoms[k + 1][0] <= t:
        k += 1
    t0, x0, y0, a0 = odoms[k]
    if t <= t0 or k + 1 >= n:
        return (x0, y0, a0), k
    t1, x1, y1, a1 = odoms[k + 1]
    u = (t - t0) / (t1 - t0)
    return (x0 + u * (x1 - x0), y0 + u * (y1 - y0), wrap(a0 + u * wrap(a1 - a0))), k


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('log')
    ap.add_argument('out')
    ap.add_argument('--format', choices=['robotlaser', 'flaser'], default='robotlaser')
    ap.add_argument('--time-scale', type=float, default=1e12)
    ap.add_argument('--index', help='write scan_index,t csv here')
    a = ap.parse_args()

    header = None
    odoms = []
    scans = []
    with open(a.log) as f:
        for i, line in enumerate(f):
            j = json.loads(line)
            if i == 0:
                header = j
                continue
            ty = j.get('type')
            if ty == 'odom':
                p = j['T_odom_base']
                odoms.append((j['t'], p['x_m'], p['y_m'], p['theta_rad'],
                              j.get('v_mps', 0.0), j.get('omega_radps', 0.0)))
            elif ty == 'scan':
                scans.append(j)
    las = header['laser']
    Tbl = las['T_base_laser']
    Tbl = (Tbl['x_m'], Tbl['y_m'], Tbl['theta_rad'])
    odoms.sort(key=lambda o: o[0])
    od4 = [o[:4] for o in odoms]

    # merge ODOM and laser lines in time order
    events = [(o[0], 0, o) for o in odoms] + [(s['t'], 1, s) for s in scans]
    events.sort(key=lambda e: (e[0], e[1]))

    n_short = n_nomax = n_scans = 0
    k = 0
    idx = []
    with open(a.out, 'w') as out:
        out.write('# converted from %s by project_log_to_carmen.py (format %s, time-scale %g)\n'
                  % (a.log, a.format, a.time_scale))
        rmax = las['range_max_m']
        if a.format == 'flaser':
            out.write('PARAM robot_front_laser_max %g\n' % rmax)
            out.write('PARAM laser_front_laser_resolution %.12g\n'
                      % math.degrees(las['angle_increment_rad']))
        for t, kind, r in events:
            ts = t * a.time_scale
            if kind == 0:
                out.write('ODOM %.6f %.6f %.6f %.6f %.6f 0 %.6f bcm %.6f\n'
                          % (r[1], r[2], r[3], r[4], r[5], ts, ts))
                continue
            s = r
            amin = s.get('angle_min_rad', las['angle_min_rad'])
            inc = s.get('angle_increment_rad', las['angle_increment_rad'])
            rmin = s.get('range_min_m', las['range_min_m'])
            rmax = s.get('range_max_m', las['range_max_m'])
            rng = s['ranges_m']
            nb = len(rng)
            vals = []
            for v in rng:
                if v is None or not math.isfinite(v) or v >= rmax:
                    vals.append('%g' % rmax)          # no return -> invalid in MRPT (>= maxRange)
                    n_nomax += 1
                elif v < rmin:
                    vals.append('0')                   # below range_min -> invalid (<= 0)
                    n_short += 1
                else:
                    vals.append('%.5f' % min(v, rmax - 1e-5))
            robot, k = interp(od4, t, k)
            laser = compose(robot, Tbl)
            fov = inc * (nb - 1)
            if a.format == 'robotlaser':
                out.write('ROBOTLASER1 3 %.9f %.9f %.9f %g 0.01 0 %d %s 0 '
                          '%.6f %.6f %.6f %.6f %.6f %.6f 0 0 0 0 0 %.6f bcm %.6f\n'
                          % (amin, fov, inc, rmax, nb, ' '.join(vals),
                             laser[0], laser[1], laser[2], robot[0], robot[1], robot[2],
                             ts, ts))
            else:
                out.write('FLASER %d %s %.6f %.6f %.6f %.6f %.6f %.6f %.6f bcm %.6f\n'
                          % (nb, ' '.join(vals), laser[0], laser[1], laser[2],
                             robot[0], robot[1], robot[2], ts, ts))
            idx.append((n_scans, t))
            n_scans += 1
    if a.index:
        with open(a.index, 'w') as f:
            f.write('scan_index,t\n')
            for i, t in idx:
                f.write('%d,%.6f\n' % (i, t))
    print('scans %d odom %d; beams: no-return %d, below range_min %d'
          % (n_scans, len(odoms), n_nomax, n_short), file=sys.stderr)
    if abs(las['angle_min_rad'] + (las['angle_increment_rad'] * (las['num_beams'] - 1)) / 2) > 1e-9:
        print('WARNING: scan not symmetric about 0; MRPT ignores start_angle', file=sys.stderr)


if __name__ == '__main__':
    main()
