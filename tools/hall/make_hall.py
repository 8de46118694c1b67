#!/usr/bin/env python3
"""Generate a hall with low rows and overhead conveyors, and a tour through it (VRML97 + YAML).

  python3 tools/hall/make_hall.py [--seed S] [--rows N] [--length L] [--aisle A] [--overhead K]
                                  [--heights single|levels] [--name NAME] [--out DIR]
  python3 tools/hall/make_hall.py --demo [--heights single|levels] [--out ROOT]

The hall: a floor slab with its top at y = 0, walls 0.3 m thick and 6 m high round inner faces
at x = +-L/2 and z = +-W/2 (W follows from the rows: N + 1 aisles of A m and N rows), and no
roof. N LOW rows run along x between 3.5 m cross-aisles at both ends: machines, pallet stacks
and parked forklifts as boxes, 1.5-2.2 m high, with gaps of 0.3-0.7 m between them. K
OVERHEAD conveyors cross the hall along z from wall to wall: the carrying deck's underside at
2.5-3.5 m (seeded), the return track's top at 4.6 m (above the highest camera level, 4.1 m,
plus the camera's radius, so a camera passes under, never over), on 0.2 m posts standing in
the rows and against the walls, never in an aisle. Within 2.5 m of a conveyor the rows hold
only pallets at most 1.6 m high.

The tour (NAME.yaml): the guide walks a serpentine, aisle 0 east, aisle 1 west, ... (N legs),
beside a low row all the time: the row on its right. Each leg's viewing preference asks for
the camera behind-right at alpha0 = 65 deg, at the distance l0 that puts it 0.8 m beyond the
row's far face: across the row. A camera at 1.7 m cannot see the guide over a 1.5-2.2 m row, so
it must detour (stay on the guide's side, far from the preference) or fail; a camera at
2.5-3.5 m sees over. The turns between aisles ask for the camera behind (alpha0 = 0, l0 = 3).
The windows' times come from the guide's walk estimated here (speed, acceleration, dwells),
switching while the guide stands: from an aisle to a turn in the middle of the dwell at the
aisle's end, from a turn to an aisle at the end of the dwell (the guide turns into the aisle in
its last second), so a small error in the estimate does not show.

--heights single writes `camera.height: 1.7`; --heights levels writes
`camera.height: {min: 1.3, max: 4.1, step: 0.4, neutral: 1.7}`, `camera.vertical_speed: 4.0`
and per window an h0 (the lowest level from which the chest line clears the row's tallest
object from the preferred place) and a fifth weight. Nothing else differs, so a benchmark can
compare a single-height camera with a height-aware one on the same hall.

--demo writes ROOT/models/hall-heights.wrl and ROOT/tours/hall-heights.yaml (ROOT: the
repository unless --out) with the demo's parameters (DEMO below); only --heights may be given
with it. Standard library only; the same arguments give the same files byte for byte. The
parameters used are printed.
"""

import argparse
import math
import os
import random
import sys

WALL_T = 0.3            # wall thickness [m]
WALL_H = 6.0            # wall height [m]
CROSS_AISLE = 3.5       # free floor between the rows' ends and the end walls [m]
ROW_DEPTH = (1.2, 1.6)  # a row's depth (z) [m], seeded
ITEM_GAP = (0.3, 0.7)   # gap between neighbours in a row [m], seeded
LOW_H = (1.5, 2.2)      # the low objects' heights [m]
NEAR_CONVEYOR = 2.5     # within this x distance of a conveyor only low pallets [m]
NEAR_CONVEYOR_H = 1.6   # ... at most this high [m]
POST = 0.2              # conveyor post side [m]
POST_KEEP = 0.45        # half-width of a row's gap round a post [m]
CONVEYOR_W = 0.9        # conveyor width (x) [m]
CONVEYOR_BOTTOM = (2.5, 3.5)  # underside of the carrying deck [m], seeded
CONVEYOR_TOP = 4.6      # top of the return track [m]
GUIDE_OFFSET = 2.0      # the guide's line: this far from the row it looks across [m]
# The camera's speed limit [m/s]: twice the guide's walking speed, so that the camera can swing
# round the walking guide at the preferred distance. At 2 m/s (0.2 m a 0.1 s step) a 3 deg turn
# at 4.65 m (0.24 m) plus the guide's 0.15 m a step is over the limit: a camera there could not
# change its angle while the guide walks (measured: it kept 30-36 deg instead of 65).
CAMERA_V_MAX = 3.0
CAMERA_BEYOND = 0.8     # the preferred camera place: this far beyond the row's far face [m]
ALPHA0 = 65             # the preferred tracking angle in the aisles [deg]
DWELL = 2.5             # at every stop [s]
LEG_MAX = 14.0          # longest walk between two stops along an aisle [m]
SPEED, ACCEL = 1.5, 0.8             # the guide's speed [m/s] and acceleration [m/s^2]
LEVELS = (1.3, 4.1, 0.4, 1.7)       # min, max, step, neutral of the height levels [m]
CHEST, SINGLE_H = 1.3, 1.7          # look-at height and the single camera height [m]
SIGHT_MARGIN = 0.15     # added to the chest line's needed height (rasterising, radius) [m]
DEMO = dict(seed=34, rows=2, length=30.0, aisle=5.5, overhead=1, name='hall-heights')
LIMITS = dict(seed=(0, 2 ** 32 - 1), rows=(1, 12), length=(16.0, 200.0), aisle=(4.0, 10.0),
              overhead=(0, 8))

COLOURS = {
    'appFloor': '0.55 0.55 0.53', 'appWall': '0.78 0.80 0.82', 'appMarking': '0.95 0.78 0.06',
    'appMachineBlue': '0.20 0.38 0.62', 'appMachineGreen': '0.18 0.48 0.34',
    'appMachineGrey': '0.62 0.64 0.66', 'appCabinet': '0.82 0.82 0.80', 'appWindow': '0.35 0.45 0.50',
    'appPlinth': '0.18 0.19 0.20', 'appPallet': '0.72 0.58 0.38', 'appWrap': '0.82 0.85 0.88',
    'appCarton': '0.70 0.55 0.35', 'appForklift': '0.92 0.55 0.08', 'appCab': '0.30 0.34 0.38',
    'appForks': '0.08 0.08 0.08', 'appConveyor': '0.45 0.50 0.56', 'appConveyorStripe': '0.96 0.78 0.05',
    'appPost': '0.96 0.78 0.05',
}


def fmt(x):
    s = ('%.3f' % x).rstrip('0').rstrip('.')
    return '0' if s in ('-0', '') else s


def vec(*xs):
    return ' '.join(fmt(x) for x in xs)


class Vrml:
    """VRML97 text in file order; an appearance is DEF'd at its first use, USE'd after."""

    def __init__(self):
        self.lines = []
        self.used = set()

    def app(self, key):
        if key in self.used:
            return 'USE ' + key
        self.used.add(key)
        return 'DEF %s Appearance { material Material { diffuseColor %s } }' % (key, COLOURS[key])

    def box(self, key, x0, y0, z0, x1, y1, z1, indent='  '):
        """An axis-aligned box from (x0, y0, z0) to (x1, y1, z1), in the enclosing frame."""
        assert x1 > x0 and y1 > y0 and z1 > z0, (key, x0, y0, z0, x1, y1, z1)
        self.lines.append('%sTransform { translation %s children Shape { appearance %s geometry Box { size %s } } }'
                          % (indent, vec((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), self.app(key),
                             vec(x1 - x0, y1 - y0, z1 - z0)))

    def group(self, name, boxes):
        """A DEF'd Transform holding boxes (key, x0, y0, z0, x1, y1, z1) in world coordinates."""
        self.lines.append('DEF %s Transform { children [' % name)
        for b in boxes:
            self.box(*b)
        self.lines.append('] }')

    def text(self):
        return '\n'.join(self.lines) + '\n'


# ---------------------------------------------------------------------------
# The plan: rows, their objects, conveyors (plain data, no geometry yet)

def plan_hall(seed, rows, length, aisle, overhead):
    """Rows (z0, z1, items), conveyors (x, bottom) and the hall's width, from the seed."""
    rng = random.Random(seed)
    depths = [round(rng.uniform(*ROW_DEPTH), 2) for _ in range(rows)]
    width = (rows + 1) * aisle + sum(depths)
    row_x0, row_x1 = -length / 2 + CROSS_AISLE, length / 2 - CROSS_AISLE
    conveyors = []
    for k in range(overhead):
        span = row_x1 - row_x0
        x = row_x0 + span * (k + 1) / (overhead + 1) + rng.uniform(-0.15, 0.15) * span / (overhead + 1)
        conveyors.append((round(x, 2), round(rng.uniform(*CONVEYOR_BOTTOM), 2)))
    z = -width / 2
    out = []
    for i, depth in enumerate(depths):
        z0 = z + aisle
        out.append(dict(index=i, z0=z0, z1=z0 + depth,
                        items=fill_row(rng, row_x0, row_x1, depth, [c[0] for c in conveyors])))
        z = z0 + depth
    return dict(width=width, rows=out, conveyors=conveyors, row_x=(row_x0, row_x1))


def fill_row(rng, x0, x1, depth, post_xs):
    """Objects (kind, x0, x1, height, extra) along a row from x0 to x1, clear of the posts: an
    object that does not fit before the next post or the row's end is made smaller (a shorter
    machine, fewer pallets), so the row has no gaps wider than ITEM_GAP but round the posts."""
    items = []
    x = x0
    while True:
        ahead = [p - POST_KEEP for p in post_xs if p + POST_KEEP > x + 1e-6]
        room = min(ahead + [x1]) - x
        if room < 0.8:            # too little for anything: past the post, or the row is full
            if not ahead or min(ahead) >= x1:
                break
            x = min(ahead) + 2 * POST_KEEP
            continue
        kind = rng.choices(('machine', 'pallets', 'forklift'), (5, 3, 2))[0]
        size = {'machine': rng.uniform(2.0, 3.2), 'pallets': 0.0, 'forklift': 3.2}[kind]
        n = rng.randint(2, 4)
        if kind == 'pallets' or size > room:
            if kind == 'machine' and room >= 2.0:
                size = room
            else:               # pallets: as many as fit, at most n
                kind, n = 'pallets', max(1, min(n, int((room + 0.05) / 0.85)))
                size = 0.8 * n + 0.05 * (n - 1)
        near = any(x - NEAR_CONVEYOR < p < x + size + NEAR_CONVEYOR for p in post_xs)
        if near:    # low pallets only (a shorter stack than planned): a camera under the conveyor sees over
            kind, n = 'pallets', max(1, min(rng.randint(1, 3), int((size + 0.05) / 0.85)))
            size = 0.8 * n + 0.05 * (n - 1)
        if kind == 'machine':
            h = rng.uniform(*LOW_H)
        elif kind == 'pallets':
            h = rng.uniform(LOW_H[0], NEAR_CONVEYOR_H if near else 1.9)
        else:
            h = 2.15
        extra = dict(n=n) if kind == 'pallets' else dict(colour=rng.choice(
            ('appMachineBlue', 'appMachineGreen', 'appMachineGrey')))
        items.append((kind, round(x, 2), round(x + size, 2), round(h, 2), extra))
        x += size + rng.uniform(*ITEM_GAP)
    return items


# ---------------------------------------------------------------------------
# Geometry

def item_boxes(kind, x0, x1, h, extra, z0, z1):
    """The boxes of one row object; every one inside x0..x1, z0..z1, 0..h."""
    zc = (z0 + z1) / 2
    if kind == 'machine':
        zb0, zb1 = z0 + 0.05, z1 - 0.05
        cab = min(0.6, (x1 - x0) / 4)
        out = [('appPlinth', x0, 0, zb0, x1, 0.1, zb1),
               (extra['colour'], x0, 0.1, zb0 + 0.03, x1 - cab, h - 0.05, zb1 - 0.03),
               ('appCabinet', x1 - cab, 0.1, zb0 + 0.03, x1, h, zb1 - 0.03)]
        for za, zb in ((zb0, zb0 + 0.03), (zb1 - 0.03, zb1)):       # window panels on both faces
            out.append(('appWindow', x0 + 0.3, 0.9, za, x1 - cab - 0.3, min(1.5, h - 0.2), zb))
        return out
    if kind == 'pallets':
        out = []
        for j in range(extra['n']):
            a = x0 + j * 0.85
            out.append(('appPallet', a, 0, zc - 0.6, a + 0.8, 0.144, zc + 0.6))
            out.append(('appWrap' if j % 2 == 0 else 'appCarton', a + 0.02, 0.144, zc - 0.58, a + 0.78, h, zc + 0.58))
        return out
    # a parked forklift facing -x: forks, mast, body with its counterweight, an enclosed cab
    return [('appForks', x0, 0.03, zc - 0.4, x0 + 1.0, 0.09, zc - 0.28),
            ('appForks', x0, 0.03, zc + 0.28, x0 + 1.0, 0.09, zc + 0.4),
            ('appForks', x0 + 1.0, 0.05, zc - 0.5, x0 + 1.2, h, zc + 0.5),
            ('appForklift', x0 + 1.2, 0.1, zc - 0.55, x1, 1.1, zc + 0.55),
            ('appCab', x0 + 1.3, 1.1, zc - 0.5, x0 + 2.3, h - 0.05, zc + 0.5)]


def conveyor_boxes(x, bottom, width, row_zs):
    """An overhead conveyor along z at x from wall to wall, and its posts (in the rows, at the walls)."""
    a, b = x - CONVEYOR_W / 2, x + CONVEYOR_W / 2
    zw0, zw1 = -width / 2, width / 2
    out = [('appConveyorStripe', a, bottom, zw0, b, bottom + 0.05, zw1),     # the deck's underside
           ('appConveyor', a, bottom + 0.05, zw0, b, bottom + 0.35, zw1),    # carrying deck
           ('appConveyor', a, bottom + 0.35, zw0, a + 0.05, CONVEYOR_TOP - 0.3, zw1),   # side plates
           ('appConveyor', b - 0.05, bottom + 0.35, zw0, b, CONVEYOR_TOP - 0.3, zw1),
           ('appConveyor', a, CONVEYOR_TOP - 0.3, zw0, b, CONVEYOR_TOP, zw1)]          # return track
    post_zs = [zw0 + 0.3] + row_zs + [zw1 - 0.3]
    for pz in post_zs:
        out.append(('appPost', x - POST / 2, 0, pz - POST / 2, x + POST / 2, bottom, pz + POST / 2))
    return out


def object_names(row):
    """DEF names of a row's objects, west to east: Machine_<row>_<k>, Pallets_..., Forklift_..."""
    counts, names = {}, []
    for kind, *_ in row['items']:
        counts[kind] = counts.get(kind, 0) + 1
        names.append('%s_%d_%d' % (kind.capitalize(), row['index'] + 1, counts[kind]))
    return names


def write_wrl(hall, length, header):
    v = Vrml()
    w = hall['width']
    v.lines += ['#VRML V2.0 utf8'] + ['# ' + s for s in header] + [
        '# Y up, metres, floor top at y = 0; inner wall faces at x = +-%s, z = +-%s; no roof.' % (fmt(length / 2), fmt(w / 2)),
        'WorldInfo { title "tourgen generated hall" info [ "Generated by tools/hall/make_hall.py" '
        '"Units: metres, +Y up, floor top surface at y = 0" ] }',
        'NavigationInfo { type [ "EXAMINE" "WALK" "FLY" "ANY" ] headlight TRUE }',
        'Background { skyColor [ 0.62 0.75 0.92 ] groundColor [ 0.4 0.4 0.38 ] }',
        'Viewpoint { position %s orientation 1 0 0 -1.5708 description "Top view" }' % vec(0, 1.6 * max(length, w), 0),
        'Viewpoint { position %s orientation 1 0 0 -0.45 description "Over the rows from the south wall" }'
        % vec(0, 6, w / 2 - 0.5),
        'DirectionalLight { direction -0.4 -1 -0.3 intensity 0.6 ambientIntensity 0.3 }',
        'DirectionalLight { direction 0.5 -1 0.45 intensity 0.35 }']
    m = 1.0
    v.group('Floor', [('appFloor', -length / 2 - m, -0.2, -w / 2 - m, length / 2 + m, 0, w / 2 + m)])
    X, Z, T = length / 2, w / 2, WALL_T
    for name, b in (('Wall_North', (-X - T, 0, -Z - T, X + T, WALL_H, -Z)),
                    ('Wall_South', (-X - T, 0, Z, X + T, WALL_H, Z + T)),
                    ('Wall_West', (-X - T, 0, -Z, -X, WALL_H, Z)),
                    ('Wall_East', (X, 0, -Z, X + T, WALL_H, Z))):
        v.group(name, [('appWall',) + b])
    x0, x1 = hall['row_x']
    marks = []
    for r in hall['rows']:            # 1 cm yellow lines 0.15 m off the rows' faces
        for z in (r['z0'] - 0.25, r['z1'] + 0.15):
            marks.append(('appMarking', x0, 0, z, x1, 0.01, z + 0.1))
    v.group('Floor_Markings', marks)
    for r in hall['rows']:
        for name, (kind, a, b, h, extra) in zip(object_names(r), r['items']):
            v.group(name, item_boxes(kind, a, b, h, extra, r['z0'], r['z1']))
    row_zs = [(r['z0'] + r['z1']) / 2 for r in hall['rows']]
    for k, (x, bottom) in enumerate(hall['conveyors']):
        v.group('Conveyor_%d' % (k + 1), conveyor_boxes(x, bottom, w, row_zs))
    return v.text()


# ---------------------------------------------------------------------------
# The tour

def walk_time(d):
    """Seconds to walk d metres from standing to standing at SPEED and ACCEL."""
    if d * ACCEL >= SPEED * SPEED:
        return d / SPEED + SPEED / ACCEL
    return 2 * math.sqrt(d / ACCEL)


def level_at_least(h):
    lo, hi, step, _ = LEVELS
    k = max(0, math.ceil((h - lo) / step - 1e-9))
    return round(min(hi, lo + k * step), 2)


def plan_tour(hall, length, aisle):
    """The guide's start, its stops (x, z, label) with arrival times, and the preference windows."""
    n = len(hall['rows'])
    rows = hall['rows']
    x_in, x_turn = -length / 2 + CROSS_AISLE + 0.5, length / 2 - CROSS_AISLE / 2
    a = min(GUIDE_OFFSET, aisle / 2)
    legs = []
    for g in range(n):                   # aisle g: east beside row g (on the right), west beside row g-1
        east = g % 2 == 0
        row = rows[g] if east else rows[g - 1]
        z = row['z0'] - a if east else row['z1'] + a
        lateral = a + (row['z1'] - row['z0']) + CAMERA_BEYOND
        tallest = max(it[3] for it in row['items']) if row['items'] else LOW_H[0]
        need = CHEST + (tallest - CHEST) * lateral / a + SIGHT_MARGIN
        last = g == n - 1
        xs = ((x_in if g == 0 else -x_turn), x_turn) if east else (x_turn, x_in if last else -x_turn)
        legs.append(dict(aisle=g, z=z, xs=xs, row=row['index'], l0=lateral / math.sin(math.radians(ALPHA0)),
                         h0=level_at_least(need), tallest=tallest))
    start = (legs[0]['xs'][0], legs[0]['z'])
    stops, t, pos = [], 0.0, start
    windows = []
    for j, leg in enumerate(legs):
        xa, xb = leg['xs']
        if j > 0:                        # the turn into this aisle: its start is a stop
            t += walk_time(abs(leg['z'] - pos[1]))
            stops.append((xa, leg['z'], 'Aisle %d, %s end' % (leg['aisle'] + 1, 'east' if xa > 0 else 'west'), t))
            # the guide turns into the aisle in the dwell's last second: the aisle's window starts after it
            windows.append(dict(to=t + DWELL, l0=3.0, alpha0=0, h0=leg['h0']))
            t += DWELL
            pos = (xa, leg['z'])
        parts = max(1, math.ceil(abs(xb - xa) / LEG_MAX - 1e-9))
        for p in range(1, parts + 1):
            x = xa + (xb - xa) * p / parts
            t += walk_time(abs(x - pos[0]))
            where = ('%s end' % ('east' if x > 0 else 'west')) if p == parts else 'x %s' % fmt(round(x, 1))
            stops.append((x, leg['z'], 'Aisle %d, %s' % (leg['aisle'] + 1, where), t))
            pos = (x, leg['z'])
            if p < parts:
                t += DWELL
        windows.append(dict(to=t + DWELL / 2, l0=leg['l0'], alpha0=ALPHA0, h0=leg['h0']))
        t += DWELL
    windows[-1]['to'] = max(1000.0, math.ceil(2 * t))
    return dict(start=start, stops=stops, windows=windows, legs=legs, duration=t)


def tour_text(tour, heights, name, model, header):
    """The YAML tour: the two --heights variants differ only in camera.height, camera.vertical_speed,
    the windows' h0 and the fifth weight."""
    levels = heights == 'levels'
    lo, hi, step, neutral = LEVELS
    out = ['# ' + s for s in header] + [
        'name: %s' % name,
        'model: %s' % model,
        'time_step: 0.1',
        '',
        'layout:',
        '  floor: auto',
        '  cell: 0.1',
        '',
        'guide:',
        '  radius: 0.3',
        '  height: 1.75',
        '  speed: %s' % fmt(SPEED),
        '  acceleration: %s' % fmt(ACCEL),
        '  turning_radius: 0.5',
        '  turn_rate: 90',
        '  start: {position: [%s, %s], heading: 0}' % (fmt(tour['start'][0]), fmt(tour['start'][1])),
        '  stops:']
    for x, z, label, _ in tour['stops']:
        out.append('    - {position: [%s, %s], dwell: %s, label: "%s"}' % (fmt(x), fmt(z), fmt(DWELL), label))
    out += ['',
            'camera:',
            ('  height: {min: %s, max: %s, step: %s, neutral: %s}' % (fmt(lo), fmt(hi), fmt(step), fmt(neutral)))
            if levels else '  height: %s' % fmt(SINGLE_H)]
    if levels:
        out.append('  vertical_speed: 4.0')  # a level (0.4 m) in one 0.1 s step
    out += ['  look_at_height: %s' % fmt(CHEST),
            '  fov: 60',
            '  radius: 0.2',
            '  v_max: %s' % fmt(CAMERA_V_MAX),
            '  distance: {min: 1.0, neutral: 3.0, max: 7.0}',
            '  angle: {range: 110, step: 3}',
            '  start: {distance: 3.0, angle: 0}',
            '',
            'preferences:']
    t0 = 0.0
    for w in tour['windows']:
        h0 = ', h0: %s' % fmt(w['h0']) if levels else ''
        out.append('  - {from: %s, to: %s, l0: %s, alpha0: %d%s, w: [1, 1, 1, 1%s]}'
                   % (fmt(round(t0, 1)), fmt(round(w['to'], 1)), fmt(round(w['l0'], 2)), w['alpha0'], h0,
                      ', 1' if levels else ''))
        t0 = round(w['to'], 1)
    out += ['', 'planner: best-first', '', 'render:', '  size: [640, 360]', '  fps: 30', '  samples: 4']
    return '\n'.join(out) + '\n'


# ---------------------------------------------------------------------------

def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seed', type=int, help='random seed (default 1)')
    ap.add_argument('--rows', type=int, help='low rows (default 2)')
    ap.add_argument('--length', type=float, help='the hall\'s inner length along x [m] (default 30)')
    ap.add_argument('--aisle', type=float, help='aisle width between rows [m] (default 5.5)')
    ap.add_argument('--overhead', type=int, help='overhead conveyors (default 1)')
    ap.add_argument('--heights', choices=('single', 'levels'), default='levels',
                    help='the tour\'s camera.height: a plain 1.7 or height levels (default levels)')
    ap.add_argument('--name', help='file names NAME.wrl, NAME.yaml and the tour\'s name (default hall)')
    ap.add_argument('--out', help='output folder (default .; with --demo the repository)')
    ap.add_argument('--demo', action='store_true', help='the demo: models/hall-heights.wrl, tours/hall-heights.yaml')
    ap.add_argument('--list', action='store_true', help='also print every object: its DEF name, x range and height')
    a = ap.parse_args(argv)
    given = [k for k in ('seed', 'rows', 'length', 'aisle', 'overhead', 'name') if getattr(a, k) is not None]
    if a.demo and given:
        ap.error('--demo fixes the parameters; --%s cannot be given with it (only --heights and --out)' % given[0])
    defaults = DEMO if a.demo else dict(seed=1, rows=2, length=30.0, aisle=5.5, overhead=1, name='hall')
    for k, v in defaults.items():
        if getattr(a, k) is None:
            setattr(a, k, v)
    for k, (lo, hi) in LIMITS.items():
        v = getattr(a, k)
        if not lo <= v <= hi:   # also refuses NaN
            ap.error('--%s must be between %s and %s (got %s)' % (k, fmt(lo), fmt(hi), v))
    if a.overhead and (a.length - 2 * CROSS_AISLE) / (a.overhead + 1) < 2 * NEAR_CONVEYOR:
        ap.error('--overhead %d conveyors do not fit along a %s m hall: they need %s m each'
                 % (a.overhead, fmt(a.length), fmt(2 * NEAR_CONVEYOR)))
    if not a.name.replace('-', '').replace('_', '').isalnum():
        ap.error('--name must be letters, digits, - and _ (got %r)' % a.name)
    return a


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    here = os.path.dirname(os.path.abspath(__file__))
    if a.demo:
        root = a.out or os.path.normpath(os.path.join(here, '..', '..'))
        wrl = os.path.join(root, 'models', a.name + '.wrl')
        yaml = os.path.join(root, 'tours', a.name + '.yaml')
        model = '../models/%s.wrl' % a.name
        command = 'python3 tools/hall/make_hall.py --demo --heights {single|levels}'
        params = ('the demo\'s parameters: --seed %d --rows %d --length %s --aisle %s --overhead %d --name %s'
                  % (a.seed, a.rows, fmt(a.length), fmt(a.aisle), a.overhead, a.name))
    else:
        root = a.out or '.'
        wrl, yaml = os.path.join(root, a.name + '.wrl'), os.path.join(root, a.name + '.yaml')
        model = a.name + '.wrl'
        command = ('python3 tools/hall/make_hall.py --seed %d --rows %d --length %s --aisle %s --overhead %d'
                   ' --heights {single|levels}%s --out DIR' % (a.seed, a.rows, fmt(a.length), fmt(a.aisle),
                                                              a.overhead, '' if a.name == 'hall' else ' --name ' + a.name))
        params = None
    hall = plan_hall(a.seed, a.rows, a.length, a.aisle, a.overhead)
    tour = plan_tour(hall, a.length, a.aisle)
    about = ['Generated by tools/hall/make_hall.py; do not edit by hand. To make it again:', '  ' + command]
    if params:
        about.append('  (%s)' % params)
    wrl_text = write_wrl(hall, a.length, about[:1] + [about[1].replace(' --heights {single|levels}', '')] + about[2:])
    yaml_text = tour_text(tour, a.heights, a.name, model, about + [
        'The two --heights variants differ only in camera.height, camera.vertical_speed and the',
        'preferences\' h0 and fifth weight. The guide walks the aisles beside the low rows; each',
        'aisle\'s window asks for the camera across the row on the guide\'s right (tools/hall/make_hall.py).'])
    for path, text in ((wrl, wrl_text), (yaml, yaml_text)):
        try:
            os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
            with open(path, 'w', encoding='utf-8', newline='\n') as f:
                f.write(text)
        except OSError as e:
            print('make_hall: cannot write %s (%s); give --out a folder that can be written' % (path, e),
                  file=sys.stderr)
            return 2
    report(a, hall, tour, wrl, yaml)
    return 0


def report(a, hall, tour, wrl, yaml):
    print('make_hall: seed %d, rows %d, length %s m, aisle %s m, overhead %d, heights %s'
          % (a.seed, a.rows, fmt(a.length), fmt(a.aisle), a.overhead, a.heights))
    print('  hall %s m x %s m (inner faces x = +-%s, z = +-%s), walls %s m, no roof'
          % (fmt(a.length), fmt(hall['width']), fmt(a.length / 2), fmt(hall['width'] / 2), fmt(WALL_H)))
    for r in hall['rows']:
        kinds = {}
        for it in r['items']:
            kinds[it[0]] = kinds.get(it[0], 0) + 1
        hs = [it[3] for it in r['items']]
        print('  row %d: z %s .. %s, %s; heights %s .. %s m' % (
            r['index'] + 1, fmt(r['z0']), fmt(r['z1']), ', '.join('%d %s' % (v, k) for k, v in sorted(kinds.items())),
            fmt(min(hs)) if hs else '-', fmt(max(hs)) if hs else '-'))
        if a.list:
            for name, (kind, x0, x1, h, _) in zip(object_names(r), r['items']):
                print('    %-14s x %6s .. %6s, %s m high' % (name, fmt(x0), fmt(x1), fmt(h)))
    for k, (x, bottom) in enumerate(hall['conveyors']):
        print('  conveyor %d: x %s (width %s), underside %s m, top %s m, posts %s m' % (
            k + 1, fmt(x), fmt(CONVEYOR_W), fmt(bottom), fmt(CONVEYOR_TOP), fmt(POST)))
    for leg in tour['legs']:
        print('  aisle %d: guide at z %s, across row %d (tallest %s m): l0 %s m, alpha0 %d, h0 %s m' % (
            leg['aisle'] + 1, fmt(leg['z']), leg['row'] + 1, fmt(leg['tallest']), fmt(round(leg['l0'], 2)),
            ALPHA0, fmt(leg['h0'])))
    print('  tour: %d stops, about %.0f s (estimated); windows switch at %s s' % (
        len(tour['stops']), tour['duration'], ', '.join(fmt(round(w['to'], 1)) for w in tour['windows'][:-1])))
    print('wrote %s and %s' % (wrl, yaml))


if __name__ == '__main__':
    sys.exit(main())
