#!/usr/bin/env python3
"""What the recommending features' configuration records hold (docs/learning.md, "The
configuration"). For the features that recommended an object's vision test grasps most often,
per fold, the records of their recommending mode (each training grasp's final hand position,
minus the feature's anchor, turned by -theta_f: what the learner fits), split by the object the
grasp was on (the learner never sees it; this script reads it from trials.csv):

  records.py RUN [--object NAME] [--fingers 2|3] [--top N]
  records.py --self-test

RUN is an experiment's output folder; its .state/train-foldK.json files hold the learned models
with their instances and observations. The table gives, per feature and object, the records in
the mode (posterior weight above 1/2), their median length, the length of their weighted mean
and the median of theta_f minus the object's yaw; a mean much shorter than the records says
they point different ways. The last row of each feature is the mode's fit over all objects (the
learner's recommended offset in the feature's frame).
"""
import argparse
import csv
import io
import json
import math
import os
import statistics
import sys
import tempfile
from collections import Counter

MM = 1000.0


def log_i0(k):
    """log of the modified Bessel function I0(k), by its series summed in log space."""
    if k == 0:
        return 0.0
    terms = [2 * j * math.log(k / 2) - 2 * math.lgamma(j + 1) for j in range(int(k) + 60)]
    top = max(terms)
    return top + math.log(sum(math.exp(t - top) for t in terms))


def mode_posterior(delta_rad, components, mode):
    logs = [math.log(c['p']) + c['kappa'] * math.cos(delta_rad - math.radians(c['mu_deg'])) -
            log_i0(c['kappa']) for c in components]
    top = max(logs)
    ps = [math.exp(v - top) for v in logs]
    return ps[mode] / sum(ps)


def fail(msg):
    print(f'records.py: {msg}', file=sys.stderr)
    sys.exit(2)


def fold_tables(run, obj, fingers, top):
    path = os.path.join(run, 'trials.csv')
    if not os.path.isfile(path):
        fail(f'{path}: no such file (RUN must be an experiment output folder)')
    with open(path, newline='') as f:
        rows = list(csv.DictReader(f))
    header = list(rows[0].keys()) if rows else []
    out = []
    fold = 0
    while os.path.isfile(os.path.join(run, '.state', f'train-fold{fold}.json')):
        with open(os.path.join(run, '.state', f'train-fold{fold}.json')) as f:
            unit = json.load(f)
        # The unit's own rows; its training rows of this finger count are the instances, in order.
        unit_rows = [dict(zip(header, next(csv.reader([r])))) for r in unit['records']]
        train = [r for r in unit_rows if r['phase'] == 'train' and r['fingers'] == str(fingers)]
        models = [m for m in unit['learner']['models'] if m['fingers'] == fingers]
        if not models:
            fail(f'fold {fold}: no {fingers}-finger model')
        model = models[0]
        hands = model['instances'].get('configuration')
        if hands is None:
            fail(f'fold {fold}: the model holds no configurations')
        if len(train) != len(hands):
            fail(f'fold {fold}: {len(hands)} instances against {len(train)} training rows')
        for r, h in zip(train, hands):
            # The instance is its row's grasp: the final hand, from the row, within 3 mm.
            if h is None or r['final_offset_x_m'] == '':
                continue
            hx = float(r['object_x_m']) + float(r['final_offset_x_m'])
            hy = float(r['object_y_m']) + float(r['final_offset_y_m'])
            if math.hypot(hx - h[0], hy - h[1]) > 0.003:
                fail(f'fold {fold}: instance and training row {r["trial"]} disagree')
        theta_hand = model['instances']['theta_hand_deg']
        tests = [r for r in rows if r['fold'] == str(fold) and r['phase'] == 'test' and
                 r['object'] == obj and r['fingers'] == str(fingers) and r['feature_id'] not in
                 ('', '-1')]
        features = {f['id']: f for f in model['features']}
        for fid, n in Counter(r['feature_id'] for r in tests).most_common(top):
            f = features.get(int(fid))
            if f is None:
                continue  # pruned after it recommended
            comps, mode = f['mixture']['components'], f['best_mode']
            obs = f['observations']
            by_object = {}
            for i, inst in enumerate(obs['instance']):
                if not obs['strength'][i] > f['threshold'] or obs['x_m'][i] is None:
                    continue
                hand = hands[inst]
                if hand is None:
                    continue
                theta_f = obs['orientation_deg'][i]
                w = mode_posterior(math.radians(theta_hand[inst] - theta_f), comps, mode)
                dx, dy = hand[0] - obs['x_m'][i], hand[1] - obs['y_m'][i]
                c, s = math.cos(math.radians(theta_f)), math.sin(math.radians(theta_f))
                rec = (c * dx + s * dy, -s * dx + c * dy)
                yaw = float(train[inst]['object_yaw_deg'])
                by_object.setdefault(train[inst]['object'], []).append((w, rec, theta_f - yaw))
            out.append((fold, fid, n, by_object))
        fold += 1
    if fold == 0:
        fail(f'{run}/.state/train-fold0.json: no such file (a run keeps its models there)')
    return out


def summarise(entries):
    """records in the mode, median length (mm), weighted mean's length (mm), median theta_f -
    yaw (deg, wrapped to [0, 360))."""
    inside = [e for e in entries if e[0] > 0.5]
    total = sum(e[0] for e in entries)
    if not inside or total <= 0:
        return len(inside), None, None, None
    mx = sum(e[0] * e[1][0] for e in entries) / total
    my = sum(e[0] * e[1][1] for e in entries) / total
    med = statistics.median(math.hypot(*e[1]) for e in inside)
    rel = statistics.median(e[2] % 360 for e in inside)
    return len(inside), med * MM, math.hypot(mx, my) * MM, rel


def table(run, obj, fingers, top):
    lines = [f'{run}: the features that recommended the {fingers}-finger vision test grasps on '
             f'{obj} most often',
             '',
             '| fold | feature | its test grasps | records of | in the mode | median length (mm) '
             '| mean\'s length (mm) | theta_f - yaw (deg, median) |',
             '|---|---|---|---|---|---|---|---|']
    f1 = lambda v: '' if v is None else f'{v:.1f}'
    f0 = lambda v: '' if v is None else f'{v:.0f}'
    for fold, fid, n, by_object in fold_tables(run, obj, fingers, top):
        for name in sorted(by_object):
            k, med, mean, rel = summarise(by_object[name])
            lines.append(f'| {fold} | {fid} | {n} | {name} | {k} | {f1(med)} | {f1(mean)} | '
                         f'{f0(rel)} |')
        k, med, mean, _ = summarise([e for v in by_object.values() for e in v])
        lines.append(f'| {fold} | {fid} | {n} | all (the fit) | {k} | {f1(med)} | {f1(mean)} | |')
    return '\n'.join(lines)


def self_test():
    """A two-object world with known records: on object `a` every record is the same 20 mm
    offset; on `b` (27 mm from the anchor) theta_f takes two values 180 degrees apart, so its
    records point opposite ways and their mean is 0."""
    header = ['fold', 'phase', 'trial', 'object', 'object_x_m', 'object_y_m', 'object_yaw_deg',
              'fingers', 'feature_id', 'final_offset_x_m', 'final_offset_y_m']
    rows, hands, thetas, obs = [], [], [], {k: [] for k in ('instance', 'orientation_deg',
                                                            'strength', 'x_m', 'y_m')}
    for i in range(20):
        name = 'a' if i % 2 == 0 else 'b'
        yaw = 10.0 * i
        theta_f = yaw + (30 if name == 'a' else (30 if i % 4 == 1 else 210))
        length = 0.020 if name == 'a' else 0.027
        # The hand `length` along the object's x axis from the anchor at (0.01, 0.02).
        ox, oy = 0.01, 0.02
        hx = ox + length * math.cos(math.radians(yaw))
        hy = oy + length * math.sin(math.radians(yaw))
        rows.append(['0', 'train', str(i), name, f'{ox}', f'{oy}', f'{yaw}', '2', '-1',
                     f'{hx - ox}', f'{hy - oy}'])
        hands.append([hx, hy, 0.0, 180.0])
        thetas.append((theta_f + 90) % 360)  # Delta theta = 90 in the one mode
        for k, v in zip(('instance', 'orientation_deg', 'strength', 'x_m', 'y_m'),
                        (i, theta_f % 360, 0.9, ox, oy)):
            obs[k].append(v)
    tests = [['0', 'test', str(100 + i), 'b', '0', '0', '0', '2', '7', '0', '0'] for i in range(3)]
    feature = {'id': 7, 'threshold': 0.5, 'best_mode': 0, 'observations': obs,
               'mixture': {'components': [{'p': 1.0, 'mu_deg': 90.0, 'kappa': 50.0}]}}
    unit = {'records': [','.join(r) for r in rows],
            'learner': {'models': [{'fingers': 2, 'features': [feature],
                                    'instances': {'configuration': hands,
                                                  'theta_hand_deg': thetas}}]}}
    with tempfile.TemporaryDirectory() as run:
        os.makedirs(os.path.join(run, '.state'))
        with open(os.path.join(run, '.state', 'train-fold0.json'), 'w') as f:
            json.dump(unit, f)
        buf = io.StringIO()
        csv.writer(buf).writerows([header] + rows + tests)
        with open(os.path.join(run, 'trials.csv'), 'w') as f:
            f.write(buf.getvalue())
        [(fold, fid, n, by_object)] = fold_tables(run, 'b', 2, 3)
        assert (fold, fid, n) == (0, '7', 3), (fold, fid, n)
        ka, meda, meana, rela = summarise(by_object['a'])
        kb, medb, meanb, _ = summarise(by_object['b'])
        assert ka == 10 and kb == 10, (ka, kb)
        assert abs(meda - 20) < 1e-6 and abs(meana - 20) < 1e-6, (meda, meana)
        assert abs(medb - 27) < 1e-6 and meanb < 1e-6, (medb, meanb)
        assert abs(rela - 30) < 1e-6, rela
        # A model whose instances do not match its rows is refused.
        unit['learner']['models'][0]['instances']['configuration'][0][0] += 0.01
        with open(os.path.join(run, '.state', 'train-fold0.json'), 'w') as f:
            json.dump(unit, f)
        stderr, sys.stderr = sys.stderr, io.StringIO()
        try:
            fold_tables(run, 'b', 2, 3)
            raise AssertionError('a mismatched instance was accepted')
        except SystemExit as e:
            assert e.code == 2
            assert 'instance and training row 0 disagree' in sys.stderr.getvalue()
        finally:
            sys.stderr = stderr
    print('records self-test: passed')


def main():
    if sys.argv[1:] == ['--self-test']:
        self_test()
        return
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('run')
    p.add_argument('--object', default='hammer')
    p.add_argument('--fingers', type=int, choices=(2, 3), default=2)
    p.add_argument('--top', type=int, default=3)
    a = p.parse_args()
    print(table(a.run, a.object, a.fingers, a.top))


if __name__ == '__main__':
    main()
