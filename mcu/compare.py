#!/usr/bin/python3
"""Compares the image's result frames with the host reference's, both decoded by
frame_dump, and prints the figures (and the emulator's instruction counts).

usage: compare.py FRAME_DUMP IMAGE_FRAMES HOST_FRAMES [--max-quat-deg 0.01] [--max-alt-m 0.01]
Exits 1 when a series is missing or differs in length, a frame failed to decode, or a
difference is above its limit.
"""
import argparse
import json
import math
import subprocess
import sys


def decode(frame_dump, path):
    out = subprocess.run([frame_dump, path], check=True, capture_output=True, text=True).stdout
    series, label, counters, info = {}, None, None, {}
    for line in out.splitlines():
        j = json.loads(line)
        if 'counters' in j:
            counters = j['counters']
        elif j.get('code') == 'L':
            text = j['text']
            if ':' in text:  # the image's "name:value," statistics
                info.update((k, int(v)) for k, v in (p.split(':') for p in text.strip(',').split(',')))
            else:
                label = text
                series[label] = []
        elif j.get('code') == 'D' and label is not None:
            series[label].append(j['fields'])
    return series, counters, info


def quat_angle_deg(a, b):
    qa = [a['q1'], a['q2'], a['q3'], a['q4']]
    qb = [b['q1'], b['q2'], b['q3'], b['q4']]
    na = math.sqrt(sum(v * v for v in qa))
    nb = math.sqrt(sum(v * v for v in qb))
    dot = abs(sum(x * y for x, y in zip(qa, qb))) / (na * nb)
    return math.degrees(2.0 * math.acos(min(1.0, dot)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('frame_dump')
    ap.add_argument('image')
    ap.add_argument('host')
    ap.add_argument('--max-quat-deg', type=float, default=0.01)
    ap.add_argument('--max-alt-m', type=float, default=0.01)
    a = ap.parse_args()
    img, img_counters, info = decode(a.frame_dump, a.image)
    host, _, _ = decode(a.frame_dump, a.host)
    failures = []
    drops = img_counters.get('frames_dropped', 1) if img_counters else 1
    if drops:
        failures.append('%d image frames did not decode' % drops)
    print('mcu: image frames decoded by frame_dump: %d' % (img_counters or {}).get('frames_decoded', 0))
    for name in ('mahony', 'decoupled', 'altitude', 'mahony_6d'):
        fi, fh = img.get(name, []), host.get(name, [])
        if not fi or len(fi) != len(fh):
            failures.append('%s: %d image frames, %d host frames' % (name, len(fi), len(fh)))
            continue
        if [f['n'] for f in fi] != [f['n'] for f in fh]:
            failures.append('%s: sample counts differ' % name)
            continue
        if name == 'altitude':
            diffs = [abs(x['altP'] - y['altP']) for x, y in zip(fi, fh)]
            worst = max(diffs)
            print('mcu: altitude: %d frames, max |image - host| %.4f m (limit %.2f m), final %.4f m'
                  % (len(fi), worst, a.max_alt_m, fi[-1]['altP']))
            if worst > a.max_alt_m:
                failures.append('altitude difference %.4f m' % worst)
        else:
            diffs = [quat_angle_deg(x, y) for x, y in zip(fi, fh)]
            worst = max(diffs)
            f = fi[-1]
            print('mcu: %s: %d frames, max quaternion difference %.5f deg (limit %.3f deg), final q '
                  '(%.7f %.7f %.7f %.7f) at sample %d' % (name, len(fi), worst, a.max_quat_deg,
                                                          f['q1'], f['q2'], f['q3'], f['q4'], f['n']))
            if worst > a.max_quat_deg:
                failures.append('%s quaternion difference %.5f deg' % (name, worst))
    if info.get('spin_ticks'):
        per_instr = info['spin_ticks'] / info['spin_instructions']
        for name, count in (('mahony', info['imu_samples']), ('mahony_6d', info['imu_samples']),
                            ('decoupled', info['imu_samples']), ('altitude', info['alt_events'])):
            instr = info[name + '_ticks'] / per_instr / count
            unit = {'altitude': 'barometer/GPS event',
                    'mahony_6d': 'update (gyro/acc step only)'}.get(name, 'update (gyro/acc step + mag reading)')
            line = 'mcu: %s: %.0f instructions per %s' % (name, instr, unit)
            if name != 'altitude':
                line += '; at 168 MHz and 1 instruction/cycle %.0f updates/s (%.1f%% of the CPU at 400 Hz)' % (
                    168e6 / instr, 100.0 * 400 * instr / 168e6)
            print(line)
    for f in failures:
        print('mcu: FAILED: ' + f)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
