#!/usr/bin/env python3
"""ctest: tools/hall/make_hall.py is deterministic for a seed, its two tour variants differ only
in the height keys, the committed demo is what it writes, its halls keep their promises (low
rows 1.5-2.2 m, conveyors overhead on posts out of the aisles, stops in the aisles), bad options
exit 2; with TOURGEN set, the windows switch while the guide stands and, on the demo, the
preferred pose is seldom legal at 1.7 m and mostly at 2.9 m (tools/hall/preferred_pose.py, whose
exact tests are checked too); tools/hall/preference_gap.py computes its means as documented.

  python3 tests/tools/test_make_hall.py      (from anywhere; standard library only)
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
MAKE = os.path.join(ROOT, 'tools', 'hall', 'make_hall.py')
GAP = os.path.join(ROOT, 'tools', 'hall', 'preference_gap.py')
sys.path.insert(0, os.path.join(ROOT, 'tools', 'hall'))
import make_hall  # noqa: E402


def run(*args):
    return subprocess.run([sys.executable] + list(args), capture_output=True, text=True)


def generate(out, *args):
    r = run(MAKE, '--out', out, *args)
    if r.returncode != 0:
        raise AssertionError('make_hall.py %s failed (%d): %s' % (' '.join(args), r.returncode, r.stderr))
    return r.stdout


def read(path):
    with open(path, encoding='utf-8') as f:
        return f.read()


def without_height_keys(yaml_text):
    """The tour with camera.height's value, camera.vertical_speed, h0 and the fifth weight removed."""
    out = []
    for line in yaml_text.split('\n'):
        if line.startswith('  vertical_speed:'):
            continue
        if line.startswith('  height: ') and not line.startswith('  height: 1.75'):   # camera's, not guide's
            line = '  height: X'
        line = re.sub(r', h0: [0-9.]+', '', line)
        line = re.sub(r'w: \[1, 1, 1, 1, 1\]', 'w: [1, 1, 1, 1]', line)
        out.append(line)
    return '\n'.join(out)


class Generator(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, *p):
        return os.path.join(self.dir, *p)

    def test_the_same_seed_gives_the_same_files_and_another_seed_another_hall(self):
        args = ('--seed', '7', '--rows', '3', '--length', '40', '--overhead', '2')
        generate(self.path('a'), *args)
        generate(self.path('b'), *args)
        generate(self.path('c'), '--seed', '8', '--rows', '3', '--length', '40', '--overhead', '2')
        for f in ('hall.wrl', 'hall.yaml'):
            self.assertEqual(read(self.path('a', f)), read(self.path('b', f)), f)
        self.assertNotEqual(read(self.path('a', 'hall.wrl')), read(self.path('c', 'hall.wrl')))

    def test_the_two_variants_differ_only_in_the_height_keys(self):
        for args in (('--seed', '1'), ('--seed', '5', '--rows', '4', '--overhead', '0'),
                     ('--seed', '9', '--rows', '1', '--length', '60', '--overhead', '3')):
            generate(self.path('s'), '--heights', 'single', *args)
            generate(self.path('l'), '--heights', 'levels', *args)
            self.assertEqual(read(self.path('s', 'hall.wrl')), read(self.path('l', 'hall.wrl')), args)
            single, levels = read(self.path('s', 'hall.yaml')), read(self.path('l', 'hall.yaml'))
            self.assertNotEqual(single, levels)
            self.assertEqual(without_height_keys(single), without_height_keys(levels), args)
            self.assertIn('\n  height: 1.7\n', single)
            self.assertIn('\n  height: {min: 1.3, max: 4.1, step: 0.4, neutral: 1.7}\n', levels)
            self.assertNotIn('h0:', single)
            self.assertNotIn('\n  vertical_speed:', single)
            self.assertIn('\n  vertical_speed: 4.0\n', levels)
            windows = [l for l in levels.split('\n') if l.startswith('  - {from:')]
            self.assertGreaterEqual(len(windows), 1)
            for w in windows:
                self.assertRegex(w, r'h0: [0-9.]+, w: \[1, 1, 1, 1, 1\]\}$')

    def test_the_committed_demo_is_what_the_generator_writes(self):
        generate(self.path('demo'), '--demo')
        for f in ('models/hall-heights.wrl', 'tours/hall-heights.yaml'):
            self.assertEqual(read(self.path('demo', f)), read(os.path.join(ROOT, f)),
                             '%s differs from what tools/hall/make_hall.py --demo writes; change the generator '
                             'and run it instead of editing the file' % f)

    def test_bad_options_exit_2_with_one_message(self):
        for args in (('--rows', '0'), ('--rows', '13'), ('--length', 'nan'), ('--length', '10'),
                     ('--aisle', '3'), ('--overhead', '9'), ('--length', '20', '--overhead', '2'),
                     ('--demo', '--seed', '3'), ('--heights', 'many'), ('--name', '../x')):
            r = run(MAKE, '--out', self.path('bad'), *args)
            self.assertEqual(r.returncode, 2, args)
            self.assertIn('error: ', r.stderr, args)
            self.assertFalse(os.path.exists(self.path('bad')), args)


class Halls(unittest.TestCase):
    """What the hall promises, on the plan the generator writes out, for a spread of seeds."""

    def check(self, seed, rows, length, aisle, overhead):
        hall = make_hall.plan_hall(seed, rows, length, aisle, overhead)
        tour = make_hall.plan_tour(hall, length, aisle)
        where = (seed, rows, length, aisle, overhead)
        x0, x1 = hall['row_x']
        for r in hall['rows']:
            self.assertTrue(r['items'], where)
            for kind, a, b, h, extra in r['items']:
                self.assertTrue(x0 - 1e-9 <= a < b <= x1 + 1e-9, where)
                self.assertTrue(1.5 <= h <= 2.2, (where, kind, h))
                for cx, _ in hall['conveyors']:
                    if a - make_hall.NEAR_CONVEYOR < cx < b + make_hall.NEAR_CONVEYOR:
                        self.assertEqual(kind, 'pallets', where)
                        self.assertLessEqual(h, make_hall.NEAR_CONVEYOR_H, where)
                    self.assertFalse(a - make_hall.POST / 2 < cx < b + make_hall.POST / 2, (where, 'on a post'))
                for box in make_hall.item_boxes(kind, a, b, h, extra, r['z0'], r['z1']):
                    k, bx0, by0, bz0, bx1, by1, bz1 = box
                    self.assertTrue(a - 1e-9 <= bx0 and bx1 <= b + 1e-9 and by1 <= h + 1e-9, (where, box))
                    self.assertTrue(r['z0'] - 1e-9 <= bz0 and bz1 <= r['z1'] + 1e-9, (where, box))
            gaps = [n[1] - p[2] for p, n in zip(r['items'], r['items'][1:])]
            near_post = [any(p[2] < cx < n[1] for cx, _ in hall['conveyors'])
                         for p, n in zip(r['items'], r['items'][1:])]
            for g, post in zip(gaps, near_post):
                self.assertLessEqual(g, 2 * make_hall.POST_KEEP + 0.8 + 0.7 if post else 0.7 + 1e-9, where)
        rows_z = [((r['z0'] + r['z1']) / 2) for r in hall['rows']]
        half_w = hall['width'] / 2
        for cx, bottom in hall['conveyors']:
            self.assertTrue(2.5 <= bottom <= 3.5, where)
            for box in make_hall.conveyor_boxes(cx, bottom, hall['width'], rows_z):
                k, bx0, by0, bz0, bx1, by1, bz1 = box
                if by0 == 0:          # a post: in a row or against a wall, never in an aisle
                    zc = (bz0 + bz1) / 2
                    in_row = any(r['z0'] < zc < r['z1'] for r in hall['rows'])
                    self.assertTrue(in_row or abs(abs(zc) - half_w) < 0.5, (where, box))
                    self.assertLessEqual(bx1 - bx0, make_hall.POST + 1e-9)
                else:                 # overhead: above the low rows, its top above every camera level
                    self.assertGreaterEqual(by0, bottom - 1e-9)
                    self.assertLessEqual(by1, make_hall.CONVEYOR_TOP + 1e-9)
            self.assertGreater(make_hall.CONVEYOR_TOP, make_hall.LEVELS[1] + 0.2)
        for x, z, label, _ in tour['stops'] + [(tour['start'][0], tour['start'][1], 'start', 0)]:
            self.assertTrue(abs(x) < length / 2 - 1.0 and abs(z) < half_w - 1.0, (where, label))
            for r in hall['rows']:
                if x0 < x < x1:
                    self.assertFalse(r['z0'] - 1.5 < z < r['z1'] + 1.5, (where, label, 'near a row'))
        self.assertEqual(len(tour['legs']), rows, where)
        for leg in tour['legs']:
            self.assertTrue(make_hall.LEVELS[0] <= leg['h0'] <= make_hall.LEVELS[1], where)
        times = [w['to'] for w in tour['windows']]
        self.assertEqual(times, sorted(times), where)
        self.assertGreaterEqual(times[-1], tour['duration'], where)

    def test_every_hall_keeps_its_promises(self):
        for seed in range(12):
            self.check(seed, 2, 30.0, 5.5, 1)
        self.check(3, 1, 16.0, 4.0, 0)
        self.check(4, 6, 80.0, 4.0, 4)
        self.check(5, 12, 200.0, 10.0, 8)



@unittest.skipUnless(os.environ.get('TOURGEN'), 'TOURGEN (the tourgen executable) is not set')
class WithTourgen(unittest.TestCase):
    """The single-height variant plans with today's reader, and the windows, timed from the
    generator's estimate of the walk, switch while the guide stands, facing the new leg."""

    def test_windows_switch_while_the_guide_stands(self):
        with tempfile.TemporaryDirectory() as d:
            for seed, rows in ((34, 2), (2, 3)):
                generate(d, '--heights', 'single', '--seed', str(seed), '--rows', str(rows))
                out = os.path.join(d, 'out%d' % seed)
                r = subprocess.run([os.environ['TOURGEN'], 'plan', os.path.join(d, 'hall.yaml'), '--out', out],
                                   capture_output=True, text=True)
                self.assertEqual(r.returncode, 0, r.stderr)
                rows_g = [l.split(',') for l in read(os.path.join(out, 'guide.csv')).split('\n')[1:] if l]
                guide = [(float(t), float(x), float(z), float(h)) for t, x, _, z, h in rows_g]
                switches = [float(m) for m in re.findall(r'\{from: [0-9.]+, to: ([0-9.]+),', read(os.path.join(d, 'hall.yaml')))][:-1]
                self.assertEqual(len(switches), 2 * rows - 2)
                stops = [tuple(float(v) for v in m) for m in
                         re.findall(r'position: \[([-0-9.]+), ([-0-9.]+)\], dwell', read(os.path.join(d, 'hall.yaml')))]
                for k, t in enumerate(switches):
                    g = min(guide, key=lambda s: abs(s[0] - t))
                    self.assertTrue(any(abs(g[1] - x) < 0.1 and abs(g[2] - z) < 0.1 for x, z in stops),
                                    (seed, t, g, 'the guide is not at a stop when the window switches'))
                    if k % 2 == 1:      # into an aisle: already facing along it (east 0, west 180)
                        turn = (g[3] + 360) % 180
                        self.assertTrue(min(turn, 180 - turn) < 10, (seed, t, g, 'not facing along the aisle'))

    def test_the_demo_keeps_its_promise_a_raised_camera_sees_over_and_passes_under(self):
        with tempfile.TemporaryDirectory() as d:
            generate(d, '--demo', '--heights', 'single')
            out = os.path.join(d, 'out')
            r = subprocess.run([os.environ['TOURGEN'], 'plan', os.path.join(d, 'tours', 'hall-heights.yaml'),
                                '--out', out], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            r = run(os.path.join(ROOT, 'tools', 'hall', 'preferred_pose.py'), os.path.join(out, 'guide.csv'), '--demo')
            self.assertEqual(r.returncode, 0, r.stderr)
            share = {float(h): float(p) for h, p in re.findall(r'h ([0-9.]+) m: legal on +[0-9]+ \( *([0-9.]+) %\)', r.stdout)}
            body = {float(h): int(n) for h, n in re.findall(r'h ([0-9.]+) m: .*collides on ([0-9]+)', r.stdout)}
            self.assertEqual(len(share), 8, r.stdout)
            self.assertLess(share[1.7], 40, r.stdout)        # across the row, 1.7 m seldom sees the guide
            self.assertGreater(share[2.9], 85, r.stdout)     # 2.9 m mostly does
            self.assertGreater(body[3.3], body[2.9], r.stdout)   # above 2.9 m it hits the conveyor (underside 3.4 m)


class PreferredPose(unittest.TestCase):
    def test_the_exact_tests(self):
        import preferred_pose as pp
        box = (0, 0, 0, 1, 2, 1)
        self.assertTrue(pp.segment_hits((-1, 1, 0.5), (2, 1, 0.5), box))
        self.assertFalse(pp.segment_hits((-1, 2.1, 0.5), (2, 2.1, 0.5), box))     # over it
        self.assertTrue(pp.segment_hits((-1, 2.5, 0.5), (2, 0.5, 0.5), box))      # down through its top
        self.assertFalse(pp.segment_hits((-1, 1, 1.2), (2, 1, 1.2), box))         # beside it
        self.assertFalse(pp.segment_hits((-1, 1, 0.5), (-0.1, 1, 0.5), box))      # short of it
        self.assertTrue(pp.body_hits(1.1, 1.0, 0.5, box))                         # 0.1 m off its face, r 0.2
        self.assertFalse(pp.body_hits(1.3, 1.0, 0.5, box))
        self.assertFalse(pp.body_hits(0.5, 2.3, 0.5, box))                        # body 2.1..2.5 above it
        self.assertTrue(pp.body_hits(0.5, 2.1, 0.5, box))


class PreferenceGap(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, text):
        with open(os.path.join(self.dir, name), 'w') as f:
            f.write(text)
        return os.path.join(self.dir, name)

    def test_means_over_the_steps_with_windows_defaults_and_wrapped_angles(self):
        tour = self.write('t.yaml', '\n'.join([
            'name: t  # a comment',
            'camera:',
            '  height: {min: 1.3, max: 4.1, step: 0.4, neutral: 1.7}',
            '  distance: {min: 1.0, neutral: 3.0, max: 6.0}',
            '  start:',
            '    distance: 8.0',        # clamped to max 6.0 outside the windows
            'preferences:',
            '  - {from: 0, to: 2, l0: 4.0, alpha0: 170, h0: 2.9}',
            '  - from: 1',              # later in the list: wins where they overlap
            '    to: 2',
            '    alpha0: -90',          # l0: the neutral 3.0, h0: the neutral 1.7
            '']))
        # t 0: l0 4, a0 170, h0 2.9; t 1: l0 3, a0 -90, h0 1.7; t 2: outside, l0 6, a0 0, h0 1.7
        self.write('camera.csv', 't,x,y,z,look_x,look_y,look_z,l,alpha,beta\n'
                                 '0.0,0,3.1,0,0,1.3,0,4.5,-170,0\n'   # |l-l0| .5, |a-a0| 20, |h-h0| .2
                                 '1.0,0,2.0,0,0,1.3,0,2.0,90,0\n'     # 1, 180, .3
                                 '2.0,0,1.2,0,0,1.3,0,6.0,-10,0\n')   # 0, 10, .5
        self.write('guide.csv', 't,x,y,z,heading\n0.0,0,0,0,0\n1.0,0,0,0,0\n2.0,0,0,0,0\n')
        r = run(GAP, self.dir, tour, '--json')
        self.assertEqual(r.returncode, 0, r.stderr)
        import json
        got = json.loads(r.stdout)
        self.assertEqual(got['steps'], 3)
        self.assertAlmostEqual(got['mean_l_gap_m'], 1.5 / 3)
        self.assertAlmostEqual(got['mean_alpha_gap_deg'], 210.0 / 3)
        self.assertAlmostEqual(got['mean_h_gap_m'], 1.0 / 3)

    def test_an_h_column_is_the_height_and_without_a_height_there_is_none(self):
        tour = self.write('t.yaml', 'camera:\n  height: 2.5\npreferences:\n  - {from: 0, to: 9, l0: 3}\n')
        self.write('camera.csv', 't,l,alpha,h\n0,3,0,2.0\n0.1,3,0,3.5\n')
        r = run(GAP, self.dir, tour, '--json')
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('"mean_h_gap_m": 0.75', r.stdout)
        self.write('camera.csv', 't,l,alpha\n0,3,0\n')
        r = run(GAP, self.dir, tour)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('mean |h - h0| n/a', r.stdout)

    def test_bad_input_is_one_message_and_exit_2(self):
        tour = self.write('t.yaml', 'preferences:\n  - {from: 0, to: [1\n')
        self.write('camera.csv', 't,l,alpha\n0,3,0\n')
        for d, t in ((self.dir, tour), (os.path.join(self.dir, 'none'), tour), (self.dir, tour + '.missing')):
            r = run(GAP, d, t)
            self.assertEqual(r.returncode, 2, (d, t, r.stdout))
            self.assertEqual(len(r.stderr.strip().split('\n')), 1, r.stderr)
        good = self.write('g.yaml', 'preferences: []\n')
        self.write('camera.csv', 't,l,alpha\n0,x,0\n')
        r = run(GAP, self.dir, good)
        self.assertEqual(r.returncode, 2)
        self.assertIn('camera.csv:2: l is not a number', r.stderr)


if __name__ == '__main__':
    unittest.main(verbosity=1)
