#!/usr/bin/env python3
"""How far a planned camera stays from the tour's viewing preferences.

  python3 tools/hall/preference_gap.py OUTDIR TOUR [--json]

Reads OUTDIR/camera.csv (tourgen plan's output; its header names the columns: t, l, alpha and,
for the height, y or h) and the preferences of TOUR (the tour file it was planned from), and
prints over all the camera's steps the mean |l - l0| [m], the mean |alpha - alpha0| [deg,
wrapped to 0..180] and, when the camera's height is known, the mean |h - h0| [m]. The height h
is camera.csv's h column if it has one, else its y less the floor's y (guide.csv's y in OUTDIR).

The preference at time t is the one tourgen uses: the last window in the list with
from <= t < to; outside every window l0 = camera.start.distance (default camera.distance.neutral,
clamped to min..max) and alpha0 = 0. A window without l0 has the neutral distance, without
alpha0 0. h0 defaults to the camera's neutral height (camera.height's neutral, or the plain
camera.height; 1.7 when absent).

--json prints one JSON object instead (steps, mean_l_gap_m, mean_alpha_gap_deg, mean_h_gap_m or
null). A missing or unreadable file, or a tour this reader cannot read, is one message and exit 2.
Standard library only; the tour reader knows the YAML the tours of this repository use (block
mappings and sequences, one-line flow mappings and sequences, plain and quoted scalars, comments).
"""

import argparse
import csv
import json
import math
import os
import sys


class BadInput(Exception):
    pass


# ---------------------------------------------------------------------------
# A small YAML subset reader

def strip_comment(text):
    quote = None
    for i, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in '"\'':
            quote = c
        elif c == '#' and (i == 0 or text[i - 1] in ' \t'):
            return text[:i].rstrip()
    return text.rstrip()


def scalar(text):
    t = text.strip()
    if len(t) >= 2 and t[0] == t[-1] and t[0] in '"\'':
        return t[1:-1]
    try:
        return float(t)
    except ValueError:
        return t


def parse_flow(text, where):
    """A one-line flow value: {k: v, ...}, [a, b, ...] or a scalar."""
    pos = [0]

    def skip():
        while pos[0] < len(text) and text[pos[0]] == ' ':
            pos[0] += 1

    def value(stops):
        skip()
        if pos[0] < len(text) and text[pos[0]] in '{[':
            close = '}' if text[pos[0]] == '{' else ']'
            pos[0] += 1
            out = {} if close == '}' else []
            while True:
                skip()
                if pos[0] < len(text) and text[pos[0]] == close:
                    pos[0] += 1
                    return out
                if close == '}':
                    key = value(':')
                    if pos[0] >= len(text) or text[pos[0]] != ':':
                        raise BadInput('%s: a flow mapping needs "key: value"' % where)
                    pos[0] += 1
                    out[key] = value(',}')
                else:
                    out.append(value(',]'))
                skip()
                if pos[0] < len(text) and text[pos[0]] == ',':
                    pos[0] += 1
                elif pos[0] >= len(text) or text[pos[0]] != close:
                    raise BadInput('%s: an unclosed or multi-line flow collection (not read here)' % where)
        start, quote = pos[0], None
        while pos[0] < len(text):
            c = text[pos[0]]
            if quote:
                quote = None if c == quote else quote
            elif c in '"\'':
                quote = c
            elif c in stops:
                break
            pos[0] += 1
        return scalar(text[start:pos[0]])

    v = value('')
    skip()
    if pos[0] != len(text):
        raise BadInput('%s: unexpected text after a value' % where)
    return v


def split_key(text, where):
    """'key: value' -> (key, value text); 'key:' -> (key, '')."""
    if text.startswith(('"', "'")):
        end = text.find(text[0], 1)
        if end < 0:
            raise BadInput('%s: an unclosed quote' % where)
        key, rest = text[1:end], text[end + 1:]
    else:
        i = text.find(': ')
        i = i if i >= 0 else (len(text) - 1 if text.endswith(':') else -1)
        if i < 0:
            raise BadInput('%s: expected "key: value"' % where)
        key, rest = text[:i], text[i:]
    if not rest.startswith(':'):
        raise BadInput('%s: expected "key: value"' % where)
    return key.strip(), rest[1:].strip()


def parse_yaml(path):
    try:
        with open(path, encoding='utf-8') as f:
            raw = f.read().split('\n')
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput('%s: cannot read it (%s)' % (path, e))
    lines = []
    for n, s in enumerate(raw, 1):
        s = strip_comment(s)
        if s.strip() and s.strip() != '---':
            lines.append((len(s) - len(s.lstrip(' ')), s.strip(), '%s:%d' % (path, n)))

    def block(i, indent):
        if lines[i][1].startswith('- ') or lines[i][1] == '-':
            return sequence(i, indent)
        return mapping(i, indent, {})

    def nested(i, parent_indent, allow_same_seq):
        """The value of 'key:' with nothing after it: the block below, if any."""
        if i < len(lines) and (lines[i][0] > parent_indent or
                               (allow_same_seq and lines[i][0] == parent_indent and lines[i][1].startswith('-'))):
            return block(i, lines[i][0])
        return None, i

    def mapping(i, indent, out):
        while i < len(lines) and lines[i][0] == indent and not lines[i][1].startswith('- '):
            _, text, where = lines[i]
            key, rest = split_key(text, where)
            if rest:
                out[key] = parse_flow(rest, where)
                i += 1
            else:
                out[key], i = nested(i + 1, indent, True)
        if i < len(lines) and lines[i][0] > indent:
            raise BadInput('%s: unexpected indentation' % lines[i][2])
        return out, i

    def sequence(i, indent):
        out = []
        while i < len(lines) and lines[i][0] == indent and (lines[i][1].startswith('- ') or lines[i][1] == '-'):
            _, text, where = lines[i]
            rest = text[1:].strip()
            if not rest:
                item, i = nested(i + 1, indent, False)
            elif rest[0] in '{["\'' or ': ' not in rest and not rest.endswith(':'):
                item, i = parse_flow(rest, where), i + 1
            else:                         # "- key: value" starts a block mapping at the key's column
                col = indent + (len(text) - len(rest))
                lines[i] = (col, rest, where)
                item, i = mapping(i, col, {})
            out.append(item)
        return out, i

    if not lines:
        raise BadInput('%s: empty' % path)
    value, i = block(0, lines[0][0])
    if i != len(lines) or not isinstance(value, dict):
        raise BadInput('%s: not a mapping of keys this reader can follow' % (lines[min(i, len(lines) - 1)][2]))
    return value


# ---------------------------------------------------------------------------

def number(d, keys, default, path):
    v = d
    for k in keys:
        if not isinstance(v, dict) or k not in v:
            return default
        v = v[k]
    if not isinstance(v, float) or not math.isfinite(v):
        raise BadInput('%s: %s must be a number (got %r)' % (path, '.'.join(keys), v))
    return v


def preferences_of(tour, path):
    """(default (l0, alpha0, h0), windows [(from, to, l0, alpha0, h0)])."""
    cam = tour.get('camera') or {}
    neutral = number(tour, ('camera', 'distance', 'neutral'), 3.0, path)
    lmin = number(tour, ('camera', 'distance', 'min'), 1.0, path)
    lmax = number(tour, ('camera', 'distance', 'max'), 6.0, path)
    start = number(tour, ('camera', 'start', 'distance'), neutral, path)
    height = cam.get('height', 1.7) if isinstance(cam, dict) else 1.7
    h_neutral = height if isinstance(height, float) else number(tour, ('camera', 'height', 'neutral'), 1.7, path)
    windows = []
    prefs = tour.get('preferences') or []
    if not isinstance(prefs, list):
        raise BadInput('%s: preferences must be a list' % path)
    for i, w in enumerate(prefs):
        if not isinstance(w, dict) or 'to' not in w:
            raise BadInput('%s: preferences[%d] must be a mapping with to' % (path, i))
        windows.append((number(w, ('from',), 0.0, path), number(w, ('to',), 0.0, path),
                        number(w, ('l0',), neutral, path), number(w, ('alpha0',), 0.0, path),
                        number(w, ('h0',), h_neutral, path)))
    return (min(max(start, lmin), lmax), 0.0, h_neutral), windows


def read_csv(path, needed):
    try:
        with open(path, newline='', encoding='utf-8') as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput('%s: cannot read it (%s)' % (path, e))
    if not rows:
        raise BadInput('%s: no rows' % path)
    missing = [c for c in needed if c not in rows[0]]
    if missing:
        raise BadInput('%s: no %s column (header: %s)' % (path, missing[0], ','.join(rows[0].keys())))
    return rows


def value(row, key, path, n):
    try:
        v = float(row[key])
    except (TypeError, ValueError):
        v = float('nan')
    if not math.isfinite(v):
        raise BadInput('%s:%d: %s is not a number (%r)' % (path, n + 2, key, row[key]))
    return v


def gaps(outdir, tour_path):
    cam_path = os.path.join(outdir, 'camera.csv')
    rows = read_csv(cam_path, ('t', 'l', 'alpha'))
    default, windows = preferences_of(parse_yaml(tour_path), tour_path)
    heights = None
    if 'h' in rows[0]:
        heights = [value(r, 'h', cam_path, n) for n, r in enumerate(rows)]
    elif 'y' in rows[0] and os.path.exists(os.path.join(outdir, 'guide.csv')):
        g_path = os.path.join(outdir, 'guide.csv')
        guide = read_csv(g_path, ('y',))
        if len(guide) != len(rows):
            raise BadInput('%s: %d rows, camera.csv has %d' % (g_path, len(guide), len(rows)))
        heights = [value(r, 'y', cam_path, n) - value(g, 'y', g_path, n) for n, (r, g) in enumerate(zip(rows, guide))]
    sl = sa = sh = 0.0
    for n, r in enumerate(rows):
        t = value(r, 't', cam_path, n)
        l0, a0, h0 = default
        for w in windows:
            if w[0] - 1e-9 <= t < w[1] - 1e-9:
                l0, a0, h0 = w[2], w[3], w[4]
        sl += abs(value(r, 'l', cam_path, n) - l0)
        sa += abs((value(r, 'alpha', cam_path, n) - a0 + 180.0) % 360.0 - 180.0)
        if heights is not None:
            sh += abs(heights[n] - h0)
    k = len(rows)
    return dict(steps=k, mean_l_gap_m=sl / k, mean_alpha_gap_deg=sa / k,
                mean_h_gap_m=None if heights is None else sh / k)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('outdir', help='tourgen plan\'s output folder (camera.csv, guide.csv)')
    ap.add_argument('tour', help='the tour file it was planned from')
    ap.add_argument('--json', action='store_true', help='print one JSON object')
    a = ap.parse_args(argv)
    try:
        r = gaps(a.outdir, a.tour)
    except BadInput as e:
        print('preference_gap: %s' % e, file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(r, sort_keys=True))
    else:
        h = 'n/a (no height in camera.csv)' if r['mean_h_gap_m'] is None else '%.3f m' % r['mean_h_gap_m']
        print('%s: %d steps, mean |l - l0| %.3f m, mean |alpha - alpha0| %.2f deg, mean |h - h0| %s'
              % (a.outdir, r['steps'], r['mean_l_gap_m'], r['mean_alpha_gap_deg'], h))
    return 0


if __name__ == '__main__':
    sys.exit(main())
