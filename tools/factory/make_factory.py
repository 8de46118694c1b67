#!/usr/bin/env python3
"""Generate the tourgen demo factory hall, models/factory.wrl (VRML97).

Usage:  python3 tools/factory/make_factory.py [-o OUTPUT] [--map]

Standard library only; the output is deterministic (fixed random seed), so
running the script again gives a byte-identical file.

Frame: Y up, metres. The floor slab's top surface is at y = 0. The hall's inner
wall faces are at x = +-32 and z = +-22 (64 m x 44 m), the walls are 0.3 m thick
and 8.6 m high, and the roof is left open so that views from above see in.
North is -z, south is +z (the main entrance), east is +x.

--map prints a coarse ASCII plan of the object footprints (1 char = 0.5 m), which
is handy when moving things around; it is a sketch from the generator's own
footprint list, not a measurement of the written geometry.
"""

import argparse
import math
import os
import random
import sys
from contextlib import contextmanager

# ---------------------------------------------------------------------------
# Hall dimensions [m]
HALL_X = 32.0          # inner faces at x = +-HALL_X
HALL_Z = 22.0          # inner faces at z = +-HALL_Z
WALL_T = 0.3           # wall thickness
WALL_H = 8.6           # wall height
PLINTH_H = 1.0         # concrete plinth, cladding above
FLOOR_MARGIN = 2.5     # floor slab reaches this far beyond the inner wall faces
COLUMN_XS = [-25.0, -15.0, -5.0, 5.0, 15.0, 25.0]
COLUMN_ZS = [-3.5, 3.5]          # row A (north of the main aisle), row B (south)
TRUSS_Y0 = 7.6                   # underside of the trusses = top of the columns
TRUSS_Y1 = 8.4                   # top of the top chord

# ---------------------------------------------------------------------------
# Colours. Key -> (diffuse, specular, shininess, emissive, transparency)
PALETTE = {
    'appFloor':       ((0.56, 0.56, 0.54), None, None, None),
    'appPaintYellow': ((0.95, 0.78, 0.06), None, None, None),
    'appPaintWhite':  ((0.88, 0.88, 0.86), None, None, None),
    'appPaintBlack':  ((0.06, 0.06, 0.06), None, None, None),
    'appPaintGreen':  ((0.15, 0.55, 0.25), None, None, None),
    'appWallPlinth':  ((0.62, 0.61, 0.58), None, None, None),
    'appWallClad':    ((0.76, 0.79, 0.82), (0.2, 0.2, 0.2), 0.15, None),
    'appWallCoping':  ((0.30, 0.31, 0.33), None, None, None),
    'appWindowFrame': ((0.25, 0.27, 0.30), (0.4, 0.4, 0.4), 0.3, None),
    'appSteel':       ((0.40, 0.45, 0.52), (0.45, 0.45, 0.45), 0.35, None),
    'appSteelBright': ((0.70, 0.72, 0.75), (0.8, 0.8, 0.8), 0.6, None),
    'appSafetyYellow': ((0.96, 0.78, 0.05), (0.3, 0.3, 0.2), 0.25, None),
    'appSafetyBlack': ((0.07, 0.07, 0.07), None, None, None),
    'appDoorFrame':   ((0.28, 0.29, 0.31), (0.3, 0.3, 0.3), 0.3, None),
    'appDoorLeaf':    ((0.22, 0.38, 0.33), (0.2, 0.2, 0.2), 0.2, None),
    'appRollerHousing': ((0.62, 0.64, 0.67), (0.4, 0.4, 0.4), 0.3, None),
    'appRollerSlat':  ((0.74, 0.76, 0.79), (0.5, 0.5, 0.5), 0.4, None),
    'appExitSign':    ((0.0, 0.55, 0.2), None, None, (0.0, 0.45, 0.15)),
    'appLampHousing': ((0.30, 0.32, 0.35), (0.5, 0.5, 0.5), 0.4, None),
    'appLampGlow':    ((1.0, 1.0, 0.92), None, None, (0.95, 0.95, 0.85)),
    'appOfficeWall':  ((0.92, 0.91, 0.87), None, None, None),
    'appOfficeTrim':  ((0.35, 0.37, 0.40), (0.3, 0.3, 0.3), 0.3, None),
    'appCarpet':      ((0.30, 0.34, 0.40), None, None, None),
    'appWood':        ((0.62, 0.48, 0.32), (0.1, 0.1, 0.1), 0.1, None),
    'appCabinetGrey': ((0.78, 0.79, 0.78), (0.3, 0.3, 0.3), 0.3, None),
    'appDarkGrey':    ((0.18, 0.19, 0.20), (0.3, 0.3, 0.3), 0.3, None),
    'appPlantPot':    ((0.55, 0.30, 0.20), None, None, None),
    'appPlant':       ((0.20, 0.50, 0.18), None, None, None),
    'appGranite':     ((0.16, 0.16, 0.17), (0.5, 0.5, 0.5), 0.6, None),
    'appWireBin':     ((0.45, 0.47, 0.50), (0.4, 0.4, 0.4), 0.3, None),
    'appPartMetal':   ((0.65, 0.67, 0.70), (0.8, 0.8, 0.8), 0.7, None),
    'appBinBlue':     ((0.15, 0.32, 0.62), None, None, None),
    'appBinRed':      ((0.70, 0.12, 0.10), None, None, None),
}


def fmt(x):
    s = ('%.4f' % x).rstrip('0').rstrip('.')
    return '0' if s in ('-0', '') else s


def vec(*xs):
    return ' '.join(fmt(x) for x in xs)


def material_text(diffuse, spec=None, shin=None, emis=None, transp=None, is_diffuse=None):
    parts = []
    parts.append('diffuseColor ' + ('IS ' + is_diffuse if is_diffuse else vec(*diffuse)))
    if spec is not None:
        parts.append('specularColor ' + vec(*spec))
    if shin is not None:
        parts.append('shininess ' + fmt(shin))
    if emis is not None:
        parts.append('emissiveColor ' + vec(*emis))
    if transp is not None:
        parts.append('transparency ' + fmt(transp))
    return 'Appearance { material Material { ' + ' '.join(parts) + ' } }'


# ---------------------------------------------------------------------------
class Emitter:
    """Writes VRML text in file order, so DEF always precedes USE."""

    def __init__(self):
        self.out = []
        self.ind = 0
        self.scopes = [dict()]      # appearance key -> text, per DEF scope
        self.extra = [dict()]       # scope-local appearance definitions (PROTO fields)
        self.top_defs = set()
        self.proto_uses = {}
        self.footprints = []        # (name, x0, z0, x1, z1) world, for --map
        self.animations = []        # (comment, lines) blocks written at the end of the file
        self.xf = [(0.0, 0.0, 0.0)]  # (tx, tz, yaw) stack, only for footprints

    def line(self, s):
        self.out.append('  ' * self.ind + s)

    def open(self, s):
        self.line(s)
        self.ind += 1

    def close(self, s):
        self.ind -= 1
        self.line(s)

    def text(self):
        return '\n'.join(self.out) + '\n'

    # --- DEF names ------------------------------------------------------
    def defname(self, name):
        if name is None:
            return ''
        if len(self.scopes) == 1:
            assert name not in self.top_defs, 'duplicate DEF ' + name
            self.top_defs.add(name)
        return 'DEF %s ' % name

    # --- appearances ----------------------------------------------------
    def define_local(self, key, text):
        self.extra[-1][key] = text

    def app(self, key):
        sc = self.scopes[-1]
        if key in sc:
            return 'USE ' + key
        if key in self.extra[-1]:
            t = self.extra[-1][key]
        else:
            d, s, sh, em = PALETTE[key][:4]
            t = material_text(d, s, sh, em)
        sc[key] = t
        if len(self.scopes) == 1:
            self.top_defs.add(key)
        return 'DEF %s %s' % (key, t)

    # --- PROTO scopes ---------------------------------------------------
    @contextmanager
    def proto(self, name, fields):
        self.open('PROTO %s [' % name)
        for kind, typ, fname, default in fields:
            self.line('%s %s %s %s' % (kind, typ, fname, default))
        self.close(']')
        self.open('{')
        self.scopes.append(dict())
        self.extra.append(dict())
        self.open('Group { children [')
        yield
        self.close('] }')
        self.scopes.pop()
        self.extra.pop()
        self.close('}')

    def use_proto(self, name, fields=None, defname=None):
        if len(self.scopes) == 1:          # count instances in the scene, not in PROTO bodies
            self.proto_uses[name] = self.proto_uses.get(name, 0) + 1
        body = ' '.join('%s %s' % (k, v) for k, v in (fields or {}).items())
        self.line('%s%s { %s }' % (self.defname(defname), name, body))

    # --- transforms -----------------------------------------------------
    @contextmanager
    def tf(self, t=(0, 0, 0), r=None, s=None, name=None):
        parts = []
        if any(abs(c) > 1e-9 for c in t):
            parts.append('translation ' + vec(*t))
        if r is not None and abs(r[3]) > 1e-9:
            parts.append('rotation ' + vec(*r))
        if s is not None:
            parts.append('scale ' + vec(*s))
        head = self.defname(name) + 'Transform { '
        if parts:
            head += ' '.join(parts) + ' '
        self.open(head + 'children [')
        # footprint frame (only yaw about y is tracked)
        ptx, ptz, pyaw = self.xf[-1]
        yaw = 0.0
        if r is not None and abs(r[3]) > 1e-9:
            if abs(r[0]) < 1e-9 and abs(r[2]) < 1e-9:
                yaw = r[3] * (1 if r[1] > 0 else -1)
        c, s_ = math.cos(pyaw), math.sin(pyaw)
        wx = ptx + t[0] * c + t[2] * s_
        wz = ptz - t[0] * s_ + t[2] * c
        self.xf.append((wx, wz, pyaw + yaw))
        yield
        self.xf.pop()
        self.close('] }')

    def footprint(self, name, x0, z0, x1, z1):
        """Record a local-frame footprint rectangle in world coordinates."""
        tx, tz, yaw = self.xf[-1]
        c, s = math.cos(yaw), math.sin(yaw)
        pts = []
        for (x, z) in ((x0, z0), (x1, z0), (x0, z1), (x1, z1)):
            pts.append((tx + x * c + z * s, tz - x * s + z * c))
        xs = [p[0] for p in pts]
        zs = [p[1] for p in pts]
        self.footprints.append((name, min(xs), min(zs), max(xs), max(zs)))

    # --- geometry -------------------------------------------------------
    def shape(self, key, geom):
        self.line('Shape { appearance %s geometry %s }' % (self.app(key), geom))

    def box(self, key, size, center=(0, 0, 0), rot=None, name=None):
        geom = 'Box { size %s }' % vec(*size)
        if any(abs(c) > 1e-9 for c in center) or rot is not None or name:
            with self.tf(center, rot, name=name):
                self.shape(key, geom)
        else:
            self.shape(key, geom)

    def boxmm(self, key, p0, p1, name=None):
        size = [abs(b - a) for a, b in zip(p0, p1)]
        center = [(a + b) / 2.0 for a, b in zip(p0, p1)]
        assert min(size) > 0, (key, p0, p1)
        self.box(key, size, center, name=name)

    def bar(self, key, p0, p1, w, d=None):
        """Box of cross-section w x d whose long axis runs from p0 to p1."""
        d = w if d is None else d
        dx, dy, dz = (p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2])
        L = math.sqrt(dx * dx + dy * dy + dz * dz)
        c = ((p0[0] + p1[0]) / 2, (p0[1] + p1[1]) / 2, (p0[2] + p1[2]) / 2)
        ux, uy, uz = dx / L, dy / L, dz / L
        # rotation taking +y onto u: axis = y x u = (uz, 0, -ux)
        ax, az = uz, -ux
        n = math.hypot(ax, az)
        if n < 1e-9:
            rot = None if uy > 0 else (1, 0, 0, math.pi)
        else:
            rot = (ax / n, 0, az / n, math.acos(max(-1.0, min(1.0, uy))))
        self.box(key, (w, L, d), c, rot)

    def cyl(self, key, r, h, center=(0, 0, 0), axis='y', caps=True):
        g = 'Cylinder { radius %s height %s%s }' % (
            fmt(r), fmt(h), '' if caps else ' top FALSE bottom FALSE')
        rot = None
        if axis == 'x':
            rot = (0, 0, 1, math.pi / 2)
        elif axis == 'z':
            rot = (1, 0, 0, math.pi / 2)
        if any(abs(c) > 1e-9 for c in center) or rot:
            with self.tf(center, rot):
                self.shape(key, g)
        else:
            self.shape(key, g)

    def cone(self, key, r, h, center=(0, 0, 0)):
        with self.tf(center):
            self.shape(key, 'Cone { bottomRadius %s height %s }' % (fmt(r), fmt(h)))

    def sphere(self, key, r, center=(0, 0, 0)):
        with self.tf(center):
            self.shape(key, 'Sphere { radius %s }' % fmt(r))


def rot_y(a):
    return (0, 1, 0, a)


def look_at(pos, target):
    """VRML orientation (axis, angle) for a camera at pos looking at target, +y up."""
    d = [t - p for p, t in zip(pos, target)]
    n = math.sqrt(sum(c * c for c in d))
    d = [c / n for c in d]
    up = (0.0, 1.0, 0.0)
    rgt = (d[1] * up[2] - d[2] * up[1], d[2] * up[0] - d[0] * up[2], d[0] * up[1] - d[1] * up[0])
    rn = math.sqrt(sum(c * c for c in rgt))
    if rn < 1e-9:            # straight down / up
        return (1, 0, 0, -math.pi / 2 if d[1] < 0 else math.pi / 2)
    rgt = [c / rn for c in rgt]
    u = (rgt[1] * d[2] - rgt[2] * d[1], rgt[2] * d[0] - rgt[0] * d[2], rgt[0] * d[1] - rgt[1] * d[0])
    b = [-c for c in d]
    # rotation matrix columns: rgt, u, b
    m = [[rgt[0], u[0], b[0]], [rgt[1], u[1], b[1]], [rgt[2], u[2], b[2]]]
    tr = m[0][0] + m[1][1] + m[2][2]
    ang = math.acos(max(-1.0, min(1.0, (tr - 1) / 2)))
    if ang < 1e-9:
        return (0, 1, 0, 0)
    if abs(ang - math.pi) < 1e-6:
        # axis from the diagonal
        ax = [math.sqrt(max(0.0, (m[i][i] + 1) / 2)) for i in range(3)]
        return (ax[0], ax[1], ax[2], ang)
    ax = (m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1])
    an = math.sqrt(sum(c * c for c in ax))
    return (ax[0] / an, ax[1] / an, ax[2] / an, ang)


# ---------------------------------------------------------------------------
# PROTO definitions

def proto_pallet(e):
    """EUR pallet 0.8 (x) x 1.2 (z) x 0.144 m, centred on x/z, bottom at y = 0."""
    with e.proto('Pallet', [('exposedField', 'SFColor', 'woodColor', '0.72 0.58 0.38')]):
        e.define_local('mWood', material_text(None, (0.05, 0.05, 0.05), 0.05, is_diffuse='woodColor'))
        for x in (-0.35, 0.0, 0.35):              # runners (blocks + bottom board)
            e.boxmm('mWood', (x - 0.05, 0, -0.6), (x + 0.05, 0.1, 0.6))
        for z in (-0.55, 0.0, 0.55):              # stringer boards
            e.boxmm('mWood', (-0.4, 0.1, z - 0.05), (0.4, 0.122, z + 0.05))
        for x in (-0.35, -0.175, 0.0, 0.175, 0.35):   # top deck boards
            e.boxmm('mWood', (x - 0.05, 0.122, -0.6), (x + 0.05, 0.144, 0.6))


def proto_loads(e):
    with e.proto('CartonPallet', [
            ('exposedField', 'SFColor', 'cartonColor', '0.70 0.55 0.35'),
            ('exposedField', 'SFColor', 'woodColor', '0.72 0.58 0.38')]):
        e.define_local('mCarton', material_text(None, is_diffuse='cartonColor'))
        e.use_proto('Pallet', {'woodColor': 'IS woodColor'})
        for layer in range(2):
            y0 = 0.144 + layer * 0.32
            for ix in (-0.2, 0.2):
                for iz in (-0.3, 0.3):
                    e.boxmm('mCarton', (ix - 0.19, y0, iz - 0.29), (ix + 0.19, y0 + 0.315, iz + 0.29))
        e.boxmm('mCarton', (-0.395, 0.784, -0.595), (0.395, 0.79, 0.595))   # cover sheet

    with e.proto('WrappedPallet', [
            ('exposedField', 'SFColor', 'wrapColor', '0.82 0.85 0.88'),
            ('exposedField', 'SFVec3f', 'loadScale', '1 0.9 1'),
            ('exposedField', 'SFColor', 'woodColor', '0.72 0.58 0.38')]):
        e.define_local('mWrap', material_text(None, (0.5, 0.5, 0.5), 0.5, is_diffuse='wrapColor'))
        e.use_proto('Pallet', {'woodColor': 'IS woodColor'})
        e.line('Transform { translation 0 0.144 0 children [')
        e.ind += 1
        e.line('Transform { scale IS loadScale children [')
        e.ind += 1
        e.box('mWrap', (0.78, 1.0, 1.18), (0, 0.5, 0))
        e.close('] }')
        e.close('] }')

    with e.proto('DrumPallet', [
            ('exposedField', 'SFColor', 'drumColor', '0.12 0.30 0.65'),
            ('exposedField', 'SFColor', 'woodColor', '0.72 0.58 0.38')]):
        e.define_local('mDrum', material_text(None, (0.4, 0.4, 0.4), 0.3, is_diffuse='drumColor'))
        e.use_proto('Pallet', {'woodColor': 'IS woodColor'})
        for z in (-0.3, 0.3):
            e.cyl('mDrum', 0.285, 0.88, (0, 0.144 + 0.44, z))


def proto_rack(e):
    """Pallet rack: RackFrame (upright frame at x = 0..0.1) and RackBay (frame + 2.7 m beams)."""
    H = 6.5
    levels = (1.6, 3.2, 4.8)
    fields = [('exposedField', 'SFColor', 'uprightColor', '0.10 0.30 0.70')]
    with e.proto('RackFrame', fields):
        e.define_local('mUpright', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='uprightColor'))
        for z0, z1 in ((-0.55, -0.47), (0.47, 0.55)):
            e.boxmm('mUpright', (0, 0, z0), (0.1, H, z1))
            e.boxmm('appDarkGrey', (-0.02, 0, z0 - 0.02), (0.12, 0.012, z1 + 0.02))
        for y in (0.15, H - 0.15):
            e.boxmm('mUpright', (0.03, y - 0.02, -0.47), (0.07, y + 0.02, 0.47))
        n = 4
        dy = (H - 0.3) / n
        for k in range(n):
            y0 = 0.15 + k * dy
            za, zb = (-0.47, 0.47) if k % 2 == 0 else (0.47, -0.47)
            e.bar('mUpright', (0.05, y0, za), (0.05, y0 + dy, zb), 0.035)
    fields = [('exposedField', 'SFColor', 'uprightColor', '0.10 0.30 0.70'),
              ('exposedField', 'SFColor', 'beamColor', '0.95 0.45 0.05')]
    with e.proto('RackBay', fields):
        e.define_local('mBeam', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='beamColor'))
        e.use_proto('RackFrame', {'uprightColor': 'IS uprightColor'})
        for y in levels:
            for z0, z1 in ((-0.53, -0.48), (0.48, 0.53)):
                e.boxmm('mBeam', (0.1, y - 0.06, z0), (2.8, y + 0.06, z1))


def proto_cnc(e):
    fields = [('exposedField', 'SFColor', 'bodyColor', '0.85 0.86 0.84'),
              ('exposedField', 'SFColor', 'accentColor', '0.10 0.42 0.33'),
              ('exposedField', 'SFColor', 'doorColor', '0.68 0.70 0.69')]
    with e.proto('CncMachiningCentre', fields):
        e.define_local('mBody', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='bodyColor'))
        e.define_local('mAccent', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='accentColor'))
        e.define_local('mDoor', material_text(None, (0.4, 0.4, 0.4), 0.35, is_diffuse='doorColor'))
        e.define_local('mGlass', material_text((0.12, 0.17, 0.22), (0.9, 0.9, 0.9), 0.9))
        e.define_local('mScreen', material_text((0.05, 0.08, 0.15), (0.6, 0.6, 0.6), 0.8, (0.05, 0.18, 0.35)))
        e.define_local('mRed', material_text((0.85, 0.05, 0.05), (0.5, 0.5, 0.5), 0.5))
        e.define_local('mAmber', material_text((0.95, 0.6, 0.05), None, None, (0.5, 0.3, 0.0)))
        e.define_local('mGreen', material_text((0.1, 0.8, 0.2), None, None, (0.05, 0.5, 0.1)))
        # base and enclosure
        e.boxmm('appDarkGrey', (-1.55, 0, -1.05), (1.55, 0.15, 1.05))
        e.boxmm('mBody', (-1.5, 0.15, -1.0), (1.5, 2.45, 1.0))
        e.boxmm('mAccent', (-1.52, 2.45, -1.02), (1.52, 2.55, 1.02))
        e.boxmm('mAccent', (-1.5, 0.15, 1.0), (1.5, 0.6, 1.04))
        e.boxmm('mAccent', (-1.51, 0.15, -1.0), (-1.5, 2.45, 1.0))  # side stripe plane
        # sliding doors with windows
        e.boxmm('mDoor', (-1.3, 0.6, 1.0), (0.05, 2.25, 1.06))
        e.boxmm('mDoor', (-0.05, 0.6, 1.06), (1.25, 2.25, 1.11))
        e.boxmm('mGlass', (-1.1, 1.1, 1.06), (-0.15, 2.05, 1.075))
        e.boxmm('mGlass', (0.15, 1.1, 1.11), (1.05, 2.05, 1.125))
        e.boxmm('appSteelBright', (-0.12, 1.2, 1.06), (-0.08, 1.7, 1.1))
        e.boxmm('appSteelBright', (0.0, 1.2, 1.11), (0.04, 1.7, 1.15))
        # Z-axis housing and spindle motor on the roof
        e.boxmm('mBody', (-0.45, 2.55, -0.85), (0.45, 2.95, -0.1))
        e.cyl('appDarkGrey', 0.16, 0.3, (0, 3.1, -0.48))
        # control pendant on a swing arm, front right
        e.boxmm('appDarkGrey', (1.5, 2.0, 0.72), (1.9, 2.06, 0.8))
        e.boxmm('appDarkGrey', (1.85, 1.9, 0.74), (1.9, 2.0, 0.84))
        e.boxmm('mAccent', (1.6, 1.05, 0.84), (2.2, 1.95, 0.98))
        e.boxmm('mScreen', (1.68, 1.48, 0.98), (2.12, 1.88, 0.99))
        e.boxmm('appDarkGrey', (1.68, 1.12, 0.98), (2.12, 1.42, 0.995))
        e.cyl('mRed', 0.035, 0.04, (2.06, 1.22, 1.01), 'z')
        # electrical cabinet at the back right
        e.boxmm('mBody', (0.45, 0, -1.75), (1.5, 2.1, -1.0))
        e.boxmm('appDarkGrey', (0.97, 0.2, -1.76), (0.98, 1.9, -1.75))
        e.boxmm('mAccent', (0.45, 2.1, -1.75), (1.5, 2.16, -1.0))
        # chip conveyor out of the left side and chip bin
        e.box('appDarkGrey', (1.2, 0.25, 0.5), (-1.95, 0.75, 0.2), (0, 0, 1, -0.7))
        e.boxmm('appBinBlue', (-2.55, 0, -0.1), (-1.95, 0.6, 0.5))
        # coolant tank and pump at the back left
        e.boxmm('appDarkGrey', (-1.45, 0, -1.55), (0.3, 0.7, -1.0))
        e.cyl('appSteelBright', 0.1, 0.25, (-1.0, 0.82, -1.28))
        # signal tower
        e.cyl('appSteelBright', 0.02, 0.2, (1.3, 2.65, 0.8))
        e.cyl('mGreen', 0.05, 0.1, (1.3, 2.8, 0.8))
        e.cyl('mAmber', 0.05, 0.1, (1.3, 2.9, 0.8))
        e.cyl('mRed', 0.05, 0.1, (1.3, 3.0, 0.8))


def proto_press(e):
    fields = [('exposedField', 'SFColor', 'frameColor', '0.18 0.42 0.30'),
              ('exposedField', 'SFColor', 'ramColor', '0.80 0.55 0.10'),
              ('exposedField', 'SFColor', 'guardColor', '0.96 0.78 0.05')]
    with e.proto('HydraulicPress', fields):
        e.define_local('mFrame', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='frameColor'))
        e.define_local('mRam', material_text(None, (0.4, 0.4, 0.4), 0.4, is_diffuse='ramColor'))
        e.define_local('mGuard', material_text(None, (0.2, 0.2, 0.2), 0.2, is_diffuse='guardColor'))
        e.define_local('mDie', material_text((0.35, 0.37, 0.40), (0.6, 0.6, 0.6), 0.5))
        e.define_local('mMotor', material_text((0.18, 0.28, 0.52), (0.4, 0.4, 0.4), 0.4))
        e.define_local('mRed', material_text((0.85, 0.05, 0.05), (0.5, 0.5, 0.5), 0.5))
        e.define_local('mGreen', material_text((0.1, 0.7, 0.2), (0.5, 0.5, 0.5), 0.5))
        # bed, uprights, crown
        e.boxmm('mFrame', (-1.2, 0, -0.8), (1.2, 1.0, 0.8))
        e.boxmm('mFrame', (-1.2, 1.0, -0.7), (-0.7, 4.2, 0.7))
        e.boxmm('mFrame', (0.7, 1.0, -0.7), (1.2, 4.2, 0.7))
        e.boxmm('mFrame', (-1.25, 4.2, -0.8), (1.25, 5.1, 0.8))
        for x in (-1.0, 1.0):
            for z in (-0.6, 0.6):
                e.cyl('appSteelBright', 0.08, 0.12, (x, 5.16, z))
        # main cylinder and prefill tanks
        e.cyl('appSteelBright', 0.4, 0.8, (0, 5.5, 0))
        e.cyl('mFrame', 0.45, 0.08, (0, 5.94, 0))
        for x in (-0.85, 0.85):
            e.cyl('appSteelBright', 0.15, 0.6, (x, 5.4, 0))
        # tooling
        e.boxmm('appSteelBright', (-0.7, 1.0, -0.65), (0.7, 1.2, 0.65))
        e.boxmm('mDie', (-0.55, 1.2, -0.5), (0.55, 1.45, 0.5))
        e.boxmm('mDie', (-0.55, 2.35, -0.5), (0.55, 2.6, 0.5))
        e.boxmm('mRam', (-0.68, 2.6, -0.6), (0.68, 3.4, 0.6))
        e.cyl('appSteelBright', 0.15, 0.8, (0, 3.8, 0))
        for x in (-0.69, 0.66):                      # slide guides
            e.boxmm('appSteelBright', (x, 1.2, -0.45), (x + 0.03, 4.2, -0.35))
            e.boxmm('appSteelBright', (x, 1.2, 0.35), (x + 0.03, 4.2, 0.45))
        # light curtain
        for x in (-0.85, 0.77):
            e.boxmm('mGuard', (x, 1.0, 0.82), (x + 0.08, 2.6, 0.92))
            e.boxmm('appDarkGrey', (x + 0.02, 1.1, 0.92), (x + 0.06, 2.5, 0.93))
        # side guards (yellow frames, dark mesh)
        for x0, x1 in ((-1.25, -1.2), (1.2, 1.25)):
            e.boxmm('mGuard', (x0, 1.0, 0.7), (x1, 2.6, 0.8))
        # two-hand control station in front right
        e.boxmm('appDarkGrey', (0.85, 0, 1.25), (0.95, 1.0, 1.35))
        e.boxmm('appDarkGrey', (0.7, 0, 1.15), (1.1, 0.02, 1.45))
        e.boxmm('mGuard', (0.55, 1.0, 1.15), (1.25, 1.2, 1.45))
        e.cyl('mGreen', 0.035, 0.04, (0.68, 1.22, 1.3))
        e.cyl('mGreen', 0.035, 0.04, (1.12, 1.22, 1.3))
        e.cyl('mRed', 0.045, 0.05, (0.9, 1.225, 1.3))
        # control cabinet at the right side
        e.boxmm('appCabinetGrey', (1.3, 0, -0.6), (1.9, 2.0, 0.2))
        e.boxmm('appDarkGrey', (1.9, 1.2, -0.4), (1.91, 1.6, 0.0))
        # hydraulic power unit behind
        e.boxmm('mFrame', (-1.0, 0, -2.4), (0.6, 0.9, -1.2))
        e.cyl('mMotor', 0.22, 0.6, (-0.35, 1.15, -1.8), 'x')
        e.cyl('appSteelBright', 0.12, 0.3, (0.1, 1.15, -1.8), 'x')
        e.cyl('appSteelBright', 0.07, 0.3, (0.4, 1.05, -1.4))
        e.cyl('appDarkGrey', 0.04, 4.2, (0.4, 3.0, -1.3))
        e.cyl('appDarkGrey', 0.04, 0.55, (0.4, 4.95, -1.05), 'z')
        # ladder on the left upright
        for z in (-0.22, 0.22):
            e.boxmm('mGuard', (-1.32, 1.0, z - 0.02), (-1.28, 5.1, z + 0.02))
        for k in range(13):
            y = 1.25 + 0.3 * k
            e.boxmm('mGuard', (-1.315, y - 0.015, -0.2), (-1.285, y + 0.015, 0.2))
        # hazard marking on the floor around the machine
        for p0, p1 in (((-1.6, 0, 1.5), (1.6, 0.01, 1.6)), ((-1.6, 0, -2.6), (1.6, 0.01, -2.5)),
                       ((-1.6, 0, -2.5), (-1.5, 0.01, 1.5)), ((2.0, 0, -2.5), (2.1, 0.01, 1.5))):
            e.boxmm('mGuard', p0, p1)


def proto_conveyor(e):
    fields = [('exposedField', 'SFColor', 'frameColor', '0.30 0.32 0.36'),
              ('exposedField', 'SFColor', 'rollerColor', '0.75 0.76 0.78'),
              ('exposedField', 'SFColor', 'legColor', '0.18 0.42 0.30')]
    with e.proto('ConveyorSection', fields):
        e.define_local('mFrame', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='frameColor'))
        e.define_local('mRoller', material_text(None, (0.8, 0.8, 0.8), 0.6, is_diffuse='rollerColor'))
        e.define_local('mLeg', material_text(None, (0.2, 0.2, 0.2), 0.2, is_diffuse='legColor'))
        for z0 in (-0.45, 0.41):
            e.boxmm('mFrame', (0, 0.7, z0), (2.0, 0.88, z0 + 0.04))
            e.boxmm('mFrame', (0, 0.96, z0), (2.0, 0.99, z0 + 0.04))       # side guide
            for x in (0.5, 1.5):
                e.boxmm('mFrame', (x - 0.02, 0.88, z0 + 0.01), (x + 0.02, 0.96, z0 + 0.03))
        for k in range(10):
            e.cyl('mRoller', 0.03, 0.82, (0.1 + 0.2 * k, 0.82, 0), 'z', caps=False)   # ends hidden by the frame
        for x in (0.15, 1.85):
            for z in (-0.4, 0.4):
                e.boxmm('mLeg', (x - 0.025, 0, z - 0.025), (x + 0.025, 0.7, z + 0.025))
            e.boxmm('mLeg', (x - 0.02, 0.2, -0.4), (x + 0.02, 0.24, 0.4))
        e.boxmm('mLeg', (0.15, 0.2, -0.02), (1.85, 0.24, 0.02))


def proto_robot_cell(e):
    fields = [('exposedField', 'SFColor', 'robotColor', '1.0 0.45 0.05'),
              ('exposedField', 'SFColor', 'postColor', '0.96 0.78 0.05'),
              ('exposedField', 'SFColor', 'meshColor', '0.14 0.14 0.15'),
              ('exposedField', 'SFRotation', 'baseRotation', '0 1 0 0'),
              ('exposedField', 'SFRotation', 'shoulderRotation', '0 0 1 -0.4'),
              ('exposedField', 'SFRotation', 'elbowRotation', '0 0 1 -0.24')]
    with e.proto('RobotCell', fields):
        # Cell: fence x in [-3, 3], z in [-2.25, 2.25] (2 m high), gate in the
        # front (+z) side between x = -1.5 and 0, controller outside front right.
        e.define_local('mRobot', material_text(None, (0.5, 0.5, 0.5), 0.5, is_diffuse='robotColor'))
        e.define_local('mPost', material_text(None, (0.2, 0.2, 0.2), 0.2, is_diffuse='postColor'))
        e.define_local('mMesh', material_text(None, (0.2, 0.2, 0.2), 0.2, is_diffuse='meshColor'))
        e.define_local('mMotor', material_text((0.35, 0.36, 0.38), (0.5, 0.5, 0.5), 0.5))
        e.define_local('mFixture', material_text((0.15, 0.35, 0.65), (0.4, 0.4, 0.4), 0.4))
        e.define_local('mScreen', material_text((0.05, 0.08, 0.15), (0.6, 0.6, 0.6), 0.8, (0.05, 0.18, 0.35)))
        e.define_local('mRed', material_text((0.85, 0.05, 0.05), (0.5, 0.5, 0.5), 0.5))
        X, Z = 3.0, 2.25
        xs = [-3.0, -1.5, 0.0, 1.5, 3.0]
        zs = [-2.25, -0.75, 0.75, 2.25]
        posts = set()
        for x in xs:
            posts.add((x, -Z))
            posts.add((x, Z))
        for z in zs:
            posts.add((-X, z))
            posts.add((X, z))
        for (x, z) in sorted(posts):
            e.boxmm('mPost', (x - 0.03, 0, z - 0.03), (x + 0.03, 2.0, z + 0.03))
            e.boxmm('mPost', (x - 0.07, 0, z - 0.07), (x + 0.07, 0.01, z + 0.07))
        panel_defined = [False]

        def panel():
            if panel_defined[0]:
                e.line('USE mPanel')
                return
            panel_defined[0] = True
            e.open('DEF mPanel Group { children [')
            e.boxmm('mMesh', (0.03, 0.15, -0.012), (1.47, 0.18, 0.012))
            e.boxmm('mMesh', (0.03, 1.92, -0.012), (1.47, 1.95, 0.012))
            e.boxmm('mMesh', (0.03, 0.18, -0.012), (0.06, 1.92, 0.012))
            e.boxmm('mMesh', (1.44, 0.18, -0.012), (1.47, 1.92, 0.012))
            for k in range(11):
                x = 0.15 + 0.12 * k
                e.boxmm('mMesh', (x - 0.003, 0.18, -0.003), (x + 0.003, 1.92, 0.003))
            for k in range(6):
                y = 0.42 + 0.25 * k
                e.boxmm('mMesh', (0.06, y - 0.003, -0.003), (1.44, y + 0.003, 0.003))
            e.close('] }')

        for x0 in xs[:-1]:
            for z in (-Z, Z):
                if z == Z and x0 == -1.5:
                    continue                      # gate opening
                with e.tf((x0, 0, z)):
                    panel()
        for z0 in zs[:-1]:
            for x in (-X, X):
                with e.tf((x, 0, z0), rot_y(-math.pi / 2)):
                    panel()
        # open gate leaf, hinged on the post at x = -1.5, swung into the cell
        with e.tf((-1.45, 0, Z - 0.04), rot_y(math.pi / 2)):
            panel()
        e.boxmm('mRed', (0.03, 1.0, Z - 0.06), (0.09, 1.12, Z - 0.02))      # gate interlock
        # operator panel on the front post
        e.boxmm('mPost', (0.05, 1.05, Z + 0.03), (0.5, 1.5, Z + 0.12))
        e.boxmm('mScreen', (0.1, 1.2, Z + 0.12), (0.45, 1.45, Z + 0.125))
        # robot on a pedestal
        px, pz = 0.4, -0.3
        e.boxmm('appDarkGrey', (px - 0.45, 0, pz - 0.45), (px + 0.45, 0.04, pz + 0.45))
        e.cyl('appDarkGrey', 0.32, 0.46, (px, 0.27, pz))
        with e.tf((px, 0.5, pz)):
            e.line('Transform { rotation IS baseRotation children [')
            e.ind += 1
            e.cyl('mRobot', 0.3, 0.25, (0, 0.125, 0))
            e.boxmm('mMotor', (-0.38, 0.05, -0.14), (-0.2, 0.32, 0.14))
            e.line('Transform { translation 0 0.45 0 children [')
            e.ind += 1
            e.line('Transform { rotation IS shoulderRotation children [')
            e.ind += 1
            e.boxmm('mRobot', (-0.2, -0.2, -0.24), (0.2, 0.05, 0.24))
            e.cyl('mRobot', 0.18, 0.44, (0, 0, 0), 'z')
            e.cyl('mMotor', 0.1, 0.12, (0, 0, 0.28), 'z')
            e.boxmm('mRobot', (-0.11, 0, -0.14), (0.11, 1.05, 0.14))
            e.line('Transform { translation 0 1.05 0 children [')
            e.ind += 1
            e.line('Transform { rotation IS elbowRotation children [')
            e.ind += 1
            e.cyl('mRobot', 0.15, 0.36, (0, 0, 0), 'z')
            e.boxmm('mMotor', (-0.45, -0.12, -0.12), (-0.14, 0.12, 0.12))
            e.boxmm('mRobot', (0, -0.09, -0.1), (0.95, 0.09, 0.1))
            e.cyl('mMotor', 0.07, 0.15, (1.02, 0, 0), 'x')
            e.cyl('appSteelBright', 0.09, 0.03, (1.11, 0, 0), 'x')
            e.boxmm('appDarkGrey', (1.125, -0.08, -0.06), (1.23, 0.08, 0.06))
            e.boxmm('appSteelBright', (1.23, 0.04, -0.02), (1.35, 0.07, 0.02))
            e.boxmm('appSteelBright', (1.23, -0.07, -0.02), (1.35, -0.04, 0.02))
            for _ in range(5):
                e.close('] }')
        # fixture table (left) and positioner (right)
        e.boxmm('appSteelBright', (-1.7, 0.8, -1.4), (-0.4, 0.85, -0.4))
        for x in (-1.65, -0.45):
            for z in (-1.35, -0.45):
                e.boxmm('appDarkGrey', (x - 0.03, 0, z - 0.03), (x + 0.03, 0.8, z + 0.03))
        e.boxmm('mFixture', (-1.5, 0.85, -1.2), (-1.3, 1.0, -0.6))
        e.boxmm('mFixture', (-0.8, 0.85, -1.2), (-0.6, 1.0, -0.6))
        e.boxmm('appPartMetal', (-1.35, 0.88, -1.1), (-0.75, 0.98, -0.7))
        e.cyl('mFixture', 0.3, 0.7, (1.6, 0.35, 0.6))
        e.cyl('appSteelBright', 0.45, 0.05, (1.6, 0.725, 0.6))
        e.boxmm('appPartMetal', (1.35, 0.75, 0.4), (1.85, 0.95, 0.8))
        # floor plate inside the cell
        e.boxmm('appPaintBlack', (-2.95, 0, -2.2), (2.95, 0.006, 2.2))
        # controller cabinet outside, front right, with beacon
        e.boxmm('appCabinetGrey', (1.6, 0, Z + 0.15), (2.6, 1.9, Z + 0.65))
        e.boxmm('appDarkGrey', (2.09, 0.1, Z + 0.65), (2.11, 1.8, Z + 0.66))
        e.boxmm('appDarkGrey', (1.7, 1.2, Z + 0.66), (1.95, 1.55, Z + 0.72))    # teach pendant
        e.cyl('mRed', 0.06, 0.12, (2.45, 1.96, Z + 0.4))


def proto_forklift(e):
    fields = [('exposedField', 'SFColor', 'bodyColor', '0.96 0.70 0.05')]
    with e.proto('Forklift', fields):
        # Forks point to +z; footprint x in [-0.6, 0.6], z in [-1.35, 2.0].
        e.define_local('mBody', material_text(None, (0.4, 0.4, 0.4), 0.4, is_diffuse='bodyColor'))
        e.define_local('mTyre', material_text((0.05, 0.05, 0.05), None, None))
        e.boxmm('mBody', (-0.55, 0.15, -1.0), (0.55, 1.05, 0.65))
        e.boxmm('appDarkGrey', (-0.56, 0.15, -1.35), (0.56, 1.2, -0.95))
        e.boxmm('appDarkGrey', (-0.3, 1.05, -0.7), (0.3, 1.15, -0.2))       # seat
        e.boxmm('appDarkGrey', (-0.3, 1.15, -0.75), (0.3, 1.6, -0.65))
        e.bar('appDarkGrey', (0, 1.05, 0.45), (0, 1.45, 0.3), 0.05)        # steering column
        e.cyl('appDarkGrey', 0.16, 0.03, (0, 1.46, 0.28))
        for x in (-0.5, 0.5):                                            # overhead guard
            e.boxmm('appDarkGrey', (x - 0.03, 1.05, -0.95), (x + 0.03, 2.15, -0.89))
            e.bar('appDarkGrey', (x, 1.05, 0.6), (x, 2.15, 0.35), 0.06)
        e.boxmm('appDarkGrey', (-0.55, 2.12, -0.95), (0.55, 2.17, 0.4))
        for x in (-0.35, 0.35):                                          # mast
            e.boxmm('appDarkGrey', (x - 0.05, 0.1, 0.7), (x + 0.05, 2.3, 0.8))
        e.boxmm('appDarkGrey', (-0.4, 2.2, 0.7), (0.4, 2.26, 0.8))
        e.boxmm('appDarkGrey', (-0.45, 0.12, 0.82), (0.45, 0.6, 0.86))       # carriage
        for x in (-0.25, 0.25):                                          # forks
            e.boxmm('appSteelBright', (x - 0.05, 0.12, 0.86), (x + 0.05, 0.6, 0.9))
            e.boxmm('appSteelBright', (x - 0.05, 0.06, 0.86), (x + 0.05, 0.11, 2.0))
        for x, z, r in ((-0.48, 0.4, 0.25), (0.48, 0.4, 0.25), (-0.45, -0.95, 0.2), (0.45, -0.95, 0.2)):
            e.cyl('mTyre', r, 0.2, (x, r, z), 'x')
        e.cyl('appSafetyYellow', 0.05, 0.06, (0, 2.2, -0.9))


def proto_workshop(e):
    fields = [('exposedField', 'SFColor', 'frameColor', '0.15 0.35 0.60')]
    with e.proto('Workbench', fields):
        # 2.0 x 0.75 m bench, worker side +z, pegboard on -z.
        e.define_local('mFrame', material_text(None, (0.3, 0.3, 0.3), 0.3, is_diffuse='frameColor'))
        e.boxmm('appWood', (-1.0, 0.85, -0.375), (1.0, 0.9, 0.375))
        for x in (-0.95, 0.95):
            for z in (-0.33, 0.33):
                e.boxmm('mFrame', (x - 0.03, 0, z - 0.03), (x + 0.03, 0.85, z + 0.03))
        e.boxmm('mFrame', (-0.95, 0.15, -0.33), (0.95, 0.18, 0.33))
        e.boxmm('mFrame', (0.3, 0.2, -0.33), (0.92, 0.82, 0.33))
        for k in range(4):
            y = 0.25 + 0.145 * k
            e.boxmm('appSteelBright', (0.55, y + 0.06, 0.33), (0.67, y + 0.08, 0.35))
        e.boxmm('appCabinetGrey', (-1.0, 0.9, -0.375), (1.0, 1.8, -0.35))
        for k in range(5):
            e.boxmm('appDarkGrey', (-0.8 + 0.35 * k, 1.3, -0.35), (-0.75 + 0.35 * k, 1.55, -0.33))
        e.boxmm('appDarkGrey', (-0.85, 0.9, 0.15), (-0.6, 1.02, 0.3))      # vice
        e.cyl('appSteelBright', 0.015, 0.3, (-0.725, 0.96, 0.35), 'x')
    fields = [('exposedField', 'SFColor', 'cabinetColor', '0.72 0.10 0.10')]
    with e.proto('ToolCabinet', fields):
        e.define_local('mCab', material_text(None, (0.4, 0.4, 0.4), 0.4, is_diffuse='cabinetColor'))
        e.boxmm('mCab', (-0.4, 0.05, -0.25), (0.4, 1.0, 0.25))
        e.boxmm('appDarkGrey', (-0.4, 0, -0.25), (0.4, 0.05, 0.25))
        for k in range(6):
            y = 0.12 + 0.145 * k
            e.boxmm('appSteelBright', (-0.3, y, 0.25), (0.3, y + 0.02, 0.26))
        e.boxmm('appDarkGrey', (-0.42, 1.0, -0.27), (0.42, 1.03, 0.27))


def proto_office_furniture(e):
    fields = [('exposedField', 'SFColor', 'topColor', '0.82 0.78 0.70')]
    with e.proto('Desk', fields):
        # 1.6 x 0.8 m desk, user side +z, monitor at the back.
        e.define_local('mTop', material_text(None, (0.1, 0.1, 0.1), 0.1, is_diffuse='topColor'))
        e.boxmm('mTop', (-0.8, 0.72, -0.4), (0.8, 0.75, 0.4))
        e.boxmm('appCabinetGrey', (-0.8, 0, -0.38), (-0.77, 0.72, 0.38))
        e.boxmm('appCabinetGrey', (0.77, 0, -0.38), (0.8, 0.72, 0.38))
        e.boxmm('appCabinetGrey', (-0.77, 0.3, -0.38), (0.77, 0.7, -0.36))
        e.boxmm('appCabinetGrey', (0.3, 0, -0.3), (0.74, 0.62, 0.3))
        e.boxmm('appDarkGrey', (-0.1, 0.75, -0.3), (0.1, 0.76, -0.16))
        e.boxmm('appDarkGrey', (-0.02, 0.76, -0.25), (0.02, 0.95, -0.22))
        e.boxmm('appDarkGrey', (-0.3, 0.93, -0.26), (0.3, 1.28, -0.23))
        e.boxmm('appDarkGrey', (-0.22, 0.75, 0.0), (0.22, 0.77, 0.15))
    fields = [('exposedField', 'SFColor', 'seatColor', '0.15 0.20 0.35')]
    with e.proto('OfficeChair', fields):
        # seat faces -z (the user looks towards -z), back rest at +z
        e.define_local('mSeat', material_text(None, None, None, is_diffuse='seatColor'))
        e.boxmm('mSeat', (-0.24, 0.44, -0.24), (0.24, 0.52, 0.24))
        e.boxmm('mSeat', (-0.22, 0.58, 0.2), (0.22, 0.98, 0.26))
        e.boxmm('appDarkGrey', (-0.03, 0.5, 0.18), (0.03, 0.62, 0.22))
        e.cyl('appDarkGrey', 0.03, 0.36, (0, 0.26, 0))
        e.boxmm('appDarkGrey', (-0.3, 0.03, -0.025), (0.3, 0.08, 0.025))
        e.boxmm('appDarkGrey', (-0.025, 0.03, -0.3), (0.025, 0.08, 0.3))


PROTO_KINDS = ['Pallet', 'CartonPallet', 'WrappedPallet', 'DrumPallet', 'RackFrame', 'RackBay',
               'CncMachiningCentre', 'HydraulicPress', 'ConveyorSection', 'RobotCell',
               'Forklift', 'Workbench', 'ToolCabinet', 'Desk', 'OfficeChair']


# ---------------------------------------------------------------------------
# Building

def wall(e, name, along, c0, c1, s0, s1, openings):
    """Wall from boxes around rectangular openings.

    along 'x': the wall spans x in [s0, s1] and z in [c0, c1]; along 'z' likewise.
    openings: list of (a0, a1, y0, y1, kind) with a along the wall, kind 'door' or 'window'.
    """
    def put(key, a0, a1, y0, y1, grow=0.0):
        if along == 'x':
            e.boxmm(key, (a0, y0, c0 - grow), (a1, y1, c1 + grow))
        else:
            e.boxmm(key, (c0 - grow, y0, a0), (c1 + grow, y1, a1))

    cuts = sorted(set([s0, s1] + [o[0] for o in openings] + [o[1] for o in openings]))
    segs = []
    for a, b in zip(cuts, cuts[1:]):
        mid = (a + b) / 2
        ivs = [(0.0, WALL_H)]
        for o in openings:
            if o[0] < mid < o[1]:
                nxt = []
                for (y0, y1) in ivs:
                    if o[3] <= y0 or o[2] >= y1:
                        nxt.append((y0, y1))
                        continue
                    if o[2] > y0:
                        nxt.append((y0, o[2]))
                    if o[3] < y1:
                        nxt.append((o[3], y1))
                ivs = nxt
        if segs and segs[-1][2] == ivs:
            segs[-1][1] = b
        else:
            segs.append([a, b, ivs])
    with e.tf(name=name):
        for a, b, ivs in segs:
            for (y0, y1) in ivs:
                if y0 < PLINTH_H:
                    put('appWallPlinth', a, b, y0, min(y1, PLINTH_H))
                if y1 > PLINTH_H:
                    put('appWallClad', a, b, max(y0, PLINTH_H), y1)
        put('appWallCoping', s0, s1, WALL_H, WALL_H + 0.08, 0.03)
        for (a0, a1, y0, y1, kind) in openings:
            if kind == 'window':
                put('appWindowFrame', a0 - 0.05, a1 + 0.05, y0 - 0.05, y0 + 0.02, 0.04)   # sill
                put('appWindowFrame', a0 - 0.05, a1 + 0.05, y1 - 0.02, y1 + 0.05, 0.02)   # head
                m = (a0 + a1) / 2
                put('appWindowFrame', m - 0.03, m + 0.03, y0, y1, -0.1)            # mullion


def door_local(e, kind, w, h):
    """Door hardware in the door's local frame: wall along x, inner face z = 0, hall on +z."""
    if kind == 'roller':
        for sgn in (-1, 1):
            x0 = sgn * (w / 2)
            x1 = sgn * (w / 2 + 0.15)
            e.boxmm('appDoorFrame', (min(x0, x1), 0, 0), (max(x0, x1), h + 0.1, 0.15))
            e.cyl('appSafetyYellow', 0.08, 1.1, (sgn * (w / 2 + 0.5), 0.55, 0.45))
            e.cyl('appSafetyBlack', 0.085, 0.12, (sgn * (w / 2 + 0.5), 0.85, 0.45))
        e.boxmm('appRollerHousing', (-w / 2 - 0.2, h + 0.1, 0), (w / 2 + 0.2, h + 0.65, 0.55))
        e.boxmm('appRollerSlat', (-w / 2, h - 0.15, -0.2), (w / 2, h, -0.1))
        e.boxmm('appDarkGrey', (w / 2 + 0.25, 1.2, 0), (w / 2 + 0.45, 1.5, 0.08))   # push button box
        n = 8
        for k in range(n):                                   # yellow/black floor hatch
            key = 'appPaintYellow' if k % 2 == 0 else 'appPaintBlack'
            x0 = -w / 2 + k * w / n
            e.boxmm(key, (x0, 0, 0), (x0 + w / n, 0.008, 1.2))
    else:
        t = 0.08
        for sgn in (-1, 1):
            x0, x1 = sorted((sgn * (w / 2 - 0.02), sgn * (w / 2 + t)))
            e.boxmm('appDoorFrame', (x0, 0, -WALL_T - 0.03), (x1, h, 0.03))
            # door leaf opened outwards, lying against the outer wall face
            lx0, lx1 = sorted((sgn * w / 2, sgn * (w / 2 + w / 2)))
            e.boxmm('appDoorLeaf', (lx0, 0.02, -WALL_T - 0.08), (lx1, h - 0.02, -WALL_T - 0.03))
        e.boxmm('appDoorFrame', (-w / 2 - t, h - 0.02, -WALL_T - 0.03), (w / 2 + t, h + t, 0.03))
        e.boxmm('appExitSign', (-0.2, h + 0.15, 0.0), (0.2, h + 0.35, 0.06))
        e.boxmm('appPaintGreen', (-w / 2, 0, 0), (w / 2, 0.008, 1.0))


def build_hall(e, doors):
    """Floor slab, walls with openings, door hardware, columns, trusses, purlins, lamps."""
    fx, fz = HALL_X + FLOOR_MARGIN, HALL_Z + FLOOR_MARGIN
    e.boxmm('appFloor', (-fx, -0.2, -fz), (fx, 0.0, fz), name='Floor')

    # window band in all four walls
    def windows(centres, width=4.0, y0=5.2, y1=6.8):
        return [(c - width / 2, c + width / 2, y0, y1, 'window') for c in centres]

    op = {'N': [], 'S': [], 'W': [], 'E': []}
    for d in doors:
        op[d['wall']].append((d['c'] - d['w'] / 2, d['c'] + d['w'] / 2, 0.0, d['h'], 'door'))
    op['N'] += windows([-28 + 8 * k for k in range(8)])
    op['S'] += windows([-28 + 8 * k for k in range(8)])
    op['W'] += windows([-16, -8, 8, 16])
    op['E'] += windows([-16, -8, 8, 16])
    # office windows to the outside (office in the south-east corner)
    op['S'] += [(22.3, 24.3, 1.0, 2.1, 'window'), (29.0, 31.0, 1.0, 2.1, 'window')]
    op['E'] += [(14.0, 16.0, 1.0, 2.1, 'window'), (18.5, 20.5, 1.0, 2.1, 'window')]
    X, Z, T = HALL_X, HALL_Z, WALL_T
    wall(e, 'Wall_North', 'x', -Z - T, -Z, -X - T, X + T, op['N'])
    wall(e, 'Wall_South', 'x', Z, Z + T, -X - T, X + T, op['S'])
    wall(e, 'Wall_West', 'z', -X - T, -X, -Z, Z, op['W'])
    wall(e, 'Wall_East', 'z', X, X + T, -Z, Z, op['E'])

    frames = {'N': ((0, 0, -Z), 0.0), 'S': ((0, 0, Z), math.pi),
              'W': ((-X, 0, 0), math.pi / 2), 'E': ((X, 0, 0), -math.pi / 2)}
    for d in doors:
        (tx, ty, tz), yaw = frames[d['wall']]
        if d['wall'] in 'NS':
            tx = d['c']
        else:
            tz = d['c']
        with e.tf((tx, ty, tz), rot_y(yaw), name=d['name']):
            door_local(e, d['kind'], d['w'], d['h'])

    # columns (HEB 300 I-profile as an Extrusion) with yellow base guards
    cs = [(-0.15, -0.15), (0.15, -0.15), (0.15, -0.13), (0.006, -0.13), (0.006, 0.13), (0.15, 0.13),
          (0.15, 0.15), (-0.15, 0.15), (-0.15, 0.13), (-0.006, 0.13), (-0.006, -0.13), (-0.15, -0.13),
          (-0.15, -0.15)]
    first = True
    for row, z in zip('AB', COLUMN_ZS):
        for i, x in enumerate(COLUMN_XS):
            with e.tf((x, 0, z), name='Column_%s%d' % (row, i + 1)):
                if not first:
                    e.line('USE geoColumn')
                    continue
                first = False
                e.open('DEF geoColumn Group { children [')
                e.line('Shape { appearance %s geometry Extrusion { crossSection [ %s ] '
                       'spine [ 0 0 0, 0 %s 0 ] convex FALSE } }'
                       % (e.app('appSteel'), ', '.join(vec(a, b) for a, b in cs), fmt(TRUSS_Y0)))
                e.boxmm('appSteel', (-0.25, 0, -0.25), (0.25, 0.025, 0.25))
                e.boxmm('appSteel', (-0.2, TRUSS_Y0 - 0.03, -0.2), (0.2, TRUSS_Y0, 0.2))
                for (p0, p1) in (((-0.25, 0, -0.25), (0.25, 1.2, -0.21)), ((-0.25, 0, 0.21), (0.25, 1.2, 0.25)),
                                 ((-0.25, 0, -0.21), (-0.21, 1.2, 0.21)), ((0.21, 0, -0.21), (0.25, 1.2, 0.21))):
                    e.boxmm('appSafetyYellow', p0, p1)
                for (p0, p1) in (((-0.255, 0.55, -0.255), (0.255, 0.75, -0.245)),
                                 ((-0.255, 0.55, 0.245), (0.255, 0.75, 0.255)),
                                 ((-0.255, 0.55, -0.245), (-0.245, 0.75, 0.245)),
                                 ((0.245, 0.55, -0.245), (0.255, 0.75, 0.245))):
                    e.boxmm('appSafetyBlack', p0, p1)
                e.close('] }')
            e.footprint('col', x - 0.25, z - 0.25, x + 0.25, z + 0.25)

    # roof trusses over each column line, spanning north-south wall to wall
    first = True
    for i, x in enumerate(COLUMN_XS):
        with e.tf((x, 0, 0), name='Truss_%d' % (i + 1)):
            if not first:
                e.line('USE geoTruss')
                continue
            first = False
            e.open('DEF geoTruss Group { children [')
            y0, y1, w = TRUSS_Y0, TRUSS_Y1, 0.16
            e.boxmm('appSteel', (-w / 2, y0, -Z), (w / 2, y0 + 0.15, Z))
            e.boxmm('appSteel', (-w / 2, y1 - 0.15, -Z), (w / 2, y1, Z))
            n = 22
            for k in range(n + 1):
                zk = -Z + k * (2 * Z / n)
                e.boxmm('appSteel', (-0.05, y0 + 0.15, zk - 0.04), (0.05, y1 - 0.15, zk + 0.04))
                if k < n:
                    za, zb = (zk, zk + 2 * Z / n) if k % 2 == 0 else (zk + 2 * Z / n, zk)
                    e.bar('appSteel', (0, y0 + 0.15, za), (0, y1 - 0.15, zb), 0.08)
            e.close('] }')
    with e.tf(name='Roof_Purlins'):
        for k in range(11):
            z = -20 + 4 * k
            e.boxmm('appSteel', (-X, TRUSS_Y1, z - 0.07), (X, TRUSS_Y1 + 0.16, z + 0.07))
        for z in COLUMN_ZS:                                 # eaves beams along the column rows
            e.boxmm('appSteel', (-X, TRUSS_Y0 - 0.25, z - 0.1), (X, TRUSS_Y0 - 0.03, z + 0.1))
        # diagonal roof bracing in the two end bays
        for (xa, xb) in ((-X, COLUMN_XS[0]), (COLUMN_XS[-1], X)):
            e.bar('appSteel', (xa, TRUSS_Y1 + 0.08, -20), (xb, TRUSS_Y1 + 0.08, -4), 0.05)
            e.bar('appSteel', (xb, TRUSS_Y1 + 0.08, 4), (xa, TRUSS_Y1 + 0.08, 20), 0.05)

    # high-bay lamps hanging from the trusses
    first = True
    with e.tf(name='Hall_Lamps'):
        for x in COLUMN_XS:
            for z in (-16.0, -9.0, 0.0, 9.0, 16.0):
                with e.tf((x, 0, z)):
                    if not first:
                        e.line('USE geoLamp')
                        continue
                    first = False
                    e.open('DEF geoLamp Group { children [')
                    e.boxmm('appLampHousing', (-0.01, 7.1, -0.01), (0.01, TRUSS_Y0, 0.01))
                    e.cone('appLampHousing', 0.32, 0.26, (0, 6.98, 0))
                    e.cyl('appLampGlow', 0.29, 0.01, (0, 6.85, 0), caps=True)
                    e.close('] }')


def floor_markings(e):
    """Yellow walkway lines (1 cm thick, top at y = 0.01)."""
    def line_x(x0, x1, z, key='appPaintYellow'):
        e.boxmm(key, (x0, 0, z - 0.05), (x1, 0.01, z + 0.05))

    def line_z(z0, z1, x, key='appPaintYellow'):
        e.boxmm(key, (x - 0.05, 0, z0), (x + 0.05, 0.01, z1))

    with e.tf(name='Floor_Markings'):
        # main east-west aisle between the column rows
        line_x(-31.5, -2.6, -2.9)
        line_x(2.6, 31.5, -2.9)
        line_x(-31.5, -2.6, 2.9)
        line_x(2.6, 31.5, 2.9)
        # entrance aisle (south door) and goods-in aisle (north door)
        line_z(2.9, 21.8, -2.6)
        line_z(2.9, 21.8, 2.6)
        line_z(-21.8, -2.9, -2.6)
        line_z(-21.8, -2.9, 2.6)
        # pedestrian crossing at the crossroads
        for k in range(9):
            x = -2.2 + 0.55 * k
            e.boxmm('appPaintWhite', (x - 0.15, 0, -2.6), (x + 0.15, 0.01, -1.6))
            e.boxmm('appPaintWhite', (x - 0.15, 0, 1.6), (x + 0.15, 0.01, 2.6))
        # staging area rectangle
        line_x(-7.0, -3.4, -19.6)
        line_x(-7.0, -3.4, -8.4)
        line_z(-19.6, -8.4, -7.0)
        line_z(-19.6, -8.4, -3.4)


# ---------------------------------------------------------------------------
# Areas

CARTON_COLOURS = ['0.70 0.55 0.35', '0.66 0.50 0.32', '0.76 0.62 0.42', '0.60 0.46 0.30',
                  '0.80 0.78 0.72']
WRAP_COLOURS = ['0.82 0.85 0.88', '0.20 0.22 0.25', '0.78 0.82 0.86']
DRUM_COLOURS = ['0.12 0.30 0.65', '0.70 0.12 0.10', '0.15 0.50 0.25']


def random_load(e, rng, rotate=False, allow_tall=True):
    """One pallet load at the current origin, a random kind. Returns its height [m]."""
    r = rng.random()
    if r < 0.45:
        e.use_proto('CartonPallet', {'cartonColor': rng.choice(CARTON_COLOURS)})
        return 0.79
    if r < 0.75:
        h = rng.choice([0.6, 0.8, 1.0, 1.2] if allow_tall else [0.5, 0.6, 0.8])
        e.use_proto('WrappedPallet', {'wrapColor': rng.choice(WRAP_COLOURS), 'loadScale': '1 %s 1' % fmt(h)})
        return 0.144 + h
    if r < 0.88:
        e.use_proto('DrumPallet', {'drumColor': rng.choice(DRUM_COLOURS)})
        return 1.024
    e.use_proto('Pallet', {})
    return 0.144


def build_storage(e, rng):
    """Pallet racks in the north-west quadrant: rows along x, aisles 3 m wide."""
    bays = 7
    x_start = -29.6
    length = bays * 2.8 + 0.1
    # (name, z of the row's centre); back-to-back pairs have a 0.1 m flue
    rows = [('Rack_R1', -21.3), ('Rack_R2', -17.2), ('Rack_R3', -16.0),
            ('Rack_R4', -11.9), ('Rack_R5', -10.7), ('Rack_R6', -6.6)]
    colours = {'uprightColor': '0.10 0.30 0.70', 'beamColor': '0.95 0.45 0.05'}
    levels = (0.0, 1.66, 3.26, 4.86)           # top of the beams (pallet bottoms)
    with e.tf(name='Storage'):
        for name, zc in rows:
            with e.tf((x_start, 0, zc), name=name):
                for b in range(bays):
                    with e.tf((b * 2.8, 0, 0)):
                        e.use_proto('RackBay', colours)
                with e.tf((bays * 2.8, 0, 0)):
                    e.use_proto('RackFrame', {'uprightColor': colours['uprightColor']})
                # end protectors at both row ends
                for x0, x1 in ((-0.12, -0.02), (length + 0.02, length + 0.12)):
                    e.boxmm('appSafetyYellow', (x0, 0, -0.58), (x1, 0.4, 0.58))
                # pallets: 3 EUR pallets per bay and level, 0.8 m side along the beams
                for b in range(bays):
                    for li, y in enumerate(levels):
                        fill = 0.7 if li == 0 else 0.42
                        for k in range(3):
                            if rng.random() > fill:
                                continue
                            with e.tf((b * 2.8 + 0.1 + 0.45 + 0.9 * k, y, 0)):
                                random_load(e, rng)
                e.footprint(name, -0.12, -0.6, length + 0.12, 0.6)
        # floor staging next to the north (goods-in) door
        with e.tf(name='Staging_North'):
            for i, z in enumerate([-18.5, -17.5, -16.5, -15.5, -14.5, -13.5]):
                for x in (-5.95, -4.65):
                    if rng.random() < 0.15:
                        continue
                    with e.tf((x, 0, z), rot_y(math.pi / 2)):
                        h = random_load(e, rng, allow_tall=False)
                    if h < 0.8 and rng.random() < 0.5:
                        with e.tf((x, h, z), rot_y(math.pi / 2)):
                            e.use_proto('CartonPallet', {'cartonColor': rng.choice(CARTON_COLOURS)})
            # stacks of empty pallets
            for x in (-5.95, -4.65):
                for z in (-11.5, -10.3):
                    n = rng.randint(4, 9)
                    for k in range(n):
                        with e.tf((x, 0.144 * k, z), rot_y(math.pi / 2)):
                            e.use_proto('Pallet', {})
            e.footprint('staging', -6.6, -19.0, -4.0, -9.8)
        with e.tf((3.9, 0, -10.5), rot_y(math.pi), name='Forklift_2'):
            e.use_proto('Forklift', {})
            e.footprint('fork', -0.6, -1.35, 0.6, 2.0)


def build_machining(e, rng):
    """CNC machining centres in two rows in the south-west quadrant."""
    xs = [-28.0, -21.5, -15.0, -8.5]
    # one machine of each row from another builder: blue accent instead of green
    colours = {3: ('0.80 0.82 0.84', '0.15 0.30 0.55'), 6: ('0.80 0.82 0.84', '0.15 0.30 0.55')}
    with e.tf(name='Machining'):
        n = 1
        for row_z, yaw in ((8.8, 0.0), (17.2, math.pi)):
            for i, x in enumerate(xs):
                body, acc = colours.get(n, ('0.85 0.86 0.84', '0.10 0.42 0.33'))
                with e.tf((x, 0, row_z), rot_y(yaw), name='CNC_%d' % n):
                    e.use_proto('CncMachiningCentre', {'bodyColor': body, 'accentColor': acc})
                    e.footprint('CNC_%d' % n, -2.55, -1.75, 2.2, 1.15)
                n += 1
        # chip/part bins next to the row 1 machines
        for i, x in enumerate(xs):
            with e.tf((x + 2.6, 0, 9.6)):
                e.boxmm('appWireBin', (-0.3, 0, -0.4), (0.3, 0.7, 0.4))
        with e.tf(name='Workshop_Benches'):
            for i, x in enumerate((-29.0, -26.6)):
                with e.tf((x, 0, 21.5), rot_y(math.pi), name='Workbench_%d' % (i + 1)):
                    e.use_proto('Workbench', {})
            for i, x in enumerate((-24.6, -23.7)):
                with e.tf((x, 0, 21.65), rot_y(math.pi), name='ToolCabinet_%d' % (i + 1)):
                    e.use_proto('ToolCabinet', {'cabinetColor': '0.72 0.10 0.10' if i == 0 else '0.15 0.32 0.62'})
            e.footprint('benches', -30.0, 21.1, -23.3, 22.0)


def build_presses(e, rng):
    """Hydraulic presses (south-east), finished-goods floor store, inspection area, forklift."""
    with e.tf(name='PressShop'):
        for i, x in enumerate((6.5, 12.0, 17.5)):
            with e.tf((x, 0, 9.8), rot_y(math.pi), name='Press_%d' % (i + 1)):
                e.use_proto('HydraulicPress', {'frameColor': ['0.18 0.42 0.30', '0.18 0.42 0.30', '0.20 0.32 0.55'][i]})
                e.footprint('Press_%d' % (i + 1), -1.6, -2.6, 2.1, 1.6)
            # parts bins beside each press (on the press's left when facing it)
            with e.tf((x - 2.6, 0, 9.0)):
                e.boxmm('appWireBin', (-0.4, 0, -0.6), (0.4, 0.8, 0.6))
                e.boxmm('appPartMetal', (-0.35, 0.5, -0.55), (0.35, 0.7, 0.55))
        with e.tf(name='FloorStore_South'):
            for ix in range(6):
                for iz in range(3):
                    if (ix, iz) in ((5, 0), (0, 2)):
                        continue
                    x = 5.4 + 1.0 * ix
                    z = 17.6 + 1.4 * iz
                    with e.tf((x, 0, z)):
                        random_load(e, rng, allow_tall=True)
            e.footprint('floorstore', 5.0, 17.0, 10.8, 21.0)
        with e.tf(name='Inspection_Area'):
            # granite surface plate on a stand and a small gantry measuring machine
            e.boxmm('appDarkGrey', (14.2, 0, 15.6), (16.4, 0.7, 16.8))
            e.boxmm('appGranite', (14.0, 0.7, 15.4), (16.6, 0.9, 17.0))
            for x in (14.3, 16.3):
                e.boxmm('appCabinetGrey', (x - 0.08, 0.9, 15.5), (x + 0.08, 1.9, 15.7))
            e.boxmm('appCabinetGrey', (14.2, 1.9, 15.45), (16.4, 2.05, 15.75))
            e.boxmm('appCabinetGrey', (15.1, 1.2, 15.4), (15.3, 2.0, 15.8))
            e.boxmm('appPartMetal', (15.0, 0.9, 16.0), (15.6, 1.05, 16.5))
            with e.tf((15.3, 0, 18.2), rot_y(math.pi), name='Workbench_3'):
                e.use_proto('Workbench', {'frameColor': '0.35 0.36 0.38'})
            with e.tf((17.2, 0, 18.2), name='InspectionChair'):
                e.use_proto('OfficeChair', {})
            e.footprint('inspection', 14.0, 15.4, 16.6, 18.6)
        with e.tf((13.2, 0, 19.8), rot_y(-math.pi / 2), name='Forklift_1'):
            e.use_proto('Forklift', {'bodyColor': '0.90 0.35 0.08'})
            e.footprint('fork', -0.6, -1.35, 0.6, 2.0)


def build_robots(e, rng):
    """Three fenced robot cells along the north wall (east half) and two conveyor lines."""
    cells = [('RobotCell_A', 8.5, {'baseRotation': '0 1 0 2.74', 'shoulderRotation': '0 0 1 -0.4',
                                   'elbowRotation': '0 0 1 -0.24'}),
             ('RobotCell_B', 17.0, {'baseRotation': '0 1 0 -0.64', 'shoulderRotation': '0 0 1 -0.45',
                                    'elbowRotation': '0 0 1 -0.2', 'robotColor': '0.95 0.80 0.05'}),
             ('RobotCell_C', 25.5, {'baseRotation': '0 1 0 1.3', 'shoulderRotation': '0 0 1 0.15',
                                    'elbowRotation': '0 0 1 0.55'})]
    with e.tf(name='RobotArea'):
        for name, x, f in cells:
            with e.tf((x, 0, -16.5), name=name):
                e.use_proto('RobotCell', f, defname='pose' + name)   # the DEF the arm's ROUTEs name
                e.animations.append(arm_swing(name, f))
                e.footprint(name, -3.07, -2.32, 3.07, 2.32)
                e.footprint(name + '_ctrl', 1.6, 2.32, 2.6, 2.9)
        for name, x0, n in (('ConveyorLine_1', 4.5, 4), ('ConveyorLine_2', 15.0, 7)):
            with e.tf((x0, 0, -7.0), name=name):
                for k in range(n):
                    with e.tf((2.0 * k, 0, 0)):
                        e.use_proto('ConveyorSection', {})
                # drive unit under the first section, end stops, photo-eye
                e.boxmm('appDarkGrey', (0.5, 0.35, 0.45), (0.8, 0.6, 0.6))
                e.cyl('appBinBlue', 0.1, 0.3, (0.65, 0.48, 0.75), 'z')
                for xe in (-0.04, 2.0 * n):
                    e.boxmm('appSafetyYellow', (xe, 0.7, -0.45), (xe + 0.04, 1.0, 0.45))
                e.boxmm('appSafetyYellow', (2.0 * n - 0.3, 0.7, 0.45), (2.0 * n - 0.26, 1.2, 0.5))
                # a few parts travelling on the line, each in a Transform of its own (at rest: none)
                parts = []
                for k in range(n):
                    if rng.random() < 0.6:
                        xp = 2.0 * k + 0.4 + rng.random() * 1.2
                        parts.append(xp)
                        with e.tf(name='%s_Part_%d' % (name, len(parts))):
                            e.boxmm('appPartMetal', (xp, 0.85, -0.25), (xp + PART_LEN, 1.0, 0.25))
                e.animations.append(conveyor_flow(name, 2.0 * n, parts))
                e.footprint(name, -0.05, -0.46, 2.0 * n + 0.05, 0.5)
        # parts racks between the cells and the conveyor
        for i, x in enumerate((8.5, 17.0, 25.5)):
            with e.tf((x - 1.6, 0, -11.0)):
                e.boxmm('appWireBin', (-0.4, 0, -0.6), (0.4, 0.8, 0.6))
                e.boxmm('appPartMetal', (-0.35, 0.5, -0.55), (0.35, 0.7, 0.55))
                e.footprint('bin', -0.4, -0.6, 0.4, 0.6)


# ---------------------------------------------------------------------------
# Animation: the robots' arms swing, the conveyors' parts travel. Every curve's first key
# value is its target's rest value, so the model as loaded (before any time passes) is the
# still model, triangle for triangle.

PART_LEN = 0.5         # a conveyor part's length along the line [m]
PART_SPEED = 0.25      # the conveyors' speed [m/s]
PART_END_GAP = 0.05    # the parts stay this far inside the line's ends [m]
# Per cell: cycle [s], and the swing of base, shoulder and elbow about their rest angles [rad].
# tests/scene/test_demo_factory.cpp checks that every arm stays inside its fence at every time.
ARM_SWING = {'RobotCell_A': (7.0, 0.6, 0.3, 0.4),
             'RobotCell_B': (9.0, 0.6, 0.3, 0.4),
             'RobotCell_C': (11.0, 0.6, 0.3, 0.4)}


def rotation_curve(defname, rest, keys, offsets):
    """An OrientationInterpolator turning about the rest rotation's axis by `offsets` [rad]
    at `keys`; its first value is the rest text itself."""
    ax = [float(v) for v in rest.split()]
    values = [rest if k == 0 else vec(ax[0], ax[1], ax[2], ax[3] + d) for k, d in zip(keys, offsets)]
    assert keys[0] == 0 and offsets[0] == 0
    return 'DEF %s OrientationInterpolator { key [ %s ] keyValue [ %s ] }' % (
        defname, ' '.join(fmt(k) for k in keys), ', '.join(values))


def arm_swing(cell, fields):
    """The TimeSensor and interpolators that swing cell's robot (the RobotCell instance DEF'd
    pose<cell>): base, shoulder and elbow each sweep out and back once a cycle, with their
    turning points at different fractions."""
    cycle, a_base, a_shoulder, a_elbow = ARM_SWING[cell]
    clock = 'clock' + cell
    lines = ['DEF %s TimeSensor { cycleInterval %s loop TRUE startTime 0 }' % (clock, fmt(cycle))]
    joints = (('baseRotation', (0, 0.25, 0.75, 1), (0, a_base, -a_base, 0)),
              ('shoulderRotation', (0, 0.3, 0.7, 1), (0, a_shoulder, -a_shoulder, 0)),
              ('elbowRotation', (0, 0.2, 0.6, 1), (0, a_elbow, -a_elbow, 0)))
    for field, keys, offsets in joints:
        curve = 'swing%s_%s' % (cell, field[:-len('Rotation')])
        lines.append(rotation_curve(curve, fields[field], keys, offsets))
        lines.append('ROUTE %s.fraction_changed TO %s.set_fraction' % (clock, curve))
        lines.append('ROUTE %s.value_changed TO pose%s.set_%s' % (curve, cell, field))
    return ('%s: the arm swings, one cycle in %s s' % (cell, fmt(cycle)), lines)


def conveyor_flow(line, length, parts):
    """A TimeSensor and one PositionInterpolator per part of the line (DEF'd
    <line>_Part_<k>): every part moves along +x at PART_SPEED from where it lies to the end of
    the line, is put back at its start and comes on to where it lay, a cycle a loop."""
    x_lo, x_hi = PART_END_GAP, length - PART_END_GAP - PART_LEN
    travel = x_hi - x_lo
    cycle = travel / PART_SPEED
    clock = 'clock' + line
    lines = ['DEF %s TimeSensor { cycleInterval %s loop TRUE startTime 0 }' % (clock, fmt(cycle))]
    for a, b in zip(parts, parts[1:] + [parts[0] + travel]):
        assert b - a >= PART_LEN, (line, a, b)   # the same speed: no part ever reaches another
    for k, xp in enumerate(parts, 1):
        assert x_lo <= xp < x_hi, (line, xp)   # on the line at rest, not at its end
        jump = (x_hi - xp) / travel
        curve = 'flow%s_%d' % (line, k)
        lines.append('DEF %s PositionInterpolator { key [ 0 %s %s 1 ] keyValue [ 0 0 0, %s, %s, 0 0 0 ] }'
                     % (curve, fmt(jump), fmt(jump), vec(x_hi - xp, 0, 0), vec(x_lo - xp, 0, 0)))
        lines.append('ROUTE %s.fraction_changed TO %s.set_fraction' % (clock, curve))
        lines.append('ROUTE %s.value_changed TO %s_Part_%d.set_translation' % (curve, line, k))
    return ('%s: %d parts travel at %s m/s, one cycle in %s s' % (line, len(parts), fmt(PART_SPEED), fmt(cycle)),
            lines)


def write_animations(e):
    """The clocks, interpolators and ROUTEs collected on the way, at the end of the file."""
    e.line('# Animation (world time starts at 0 when the model is loaded): the curves\' first values')
    e.line('# are the rest pose above.')
    for comment, lines in e.animations:
        e.line('# ' + comment)
        for text in lines:
            if text.startswith('DEF '):
                e.top_defs.add(text.split()[1])
            e.line(text)


def build_office(e, rng):
    """Office block in the south-east corner: x in [21, 32], z in [12.5, 22], walls 3 m."""
    x0, z0 = 21.0, 12.5
    H, T = 3.0, 0.15
    X, Z = HALL_X, HALL_Z

    def owall(along, c0, c1, s0, s1, openings, name=None):
        """Office wall with openings (a0, a1, y0, y1)."""
        cuts = sorted(set([s0, s1] + [o[0] for o in openings] + [o[1] for o in openings]))
        with e.tf(name=name):
            for a, b in zip(cuts, cuts[1:]):
                mid = (a + b) / 2
                ivs = [(0.0, H)]
                for o in openings:
                    if o[0] < mid < o[1]:
                        ivs = [iv for iv in [(0.0, o[2]), (o[3], H)] if iv[1] - iv[0] > 1e-6]
                for (y0, y1) in ivs:
                    if along == 'x':
                        e.boxmm('appOfficeWall', (a, y0, c0), (b, y1, c1))
                    else:
                        e.boxmm('appOfficeWall', (c0, y0, a), (c1, y1, b))
            # top cap and skirting, frames round the openings
            if along == 'x':
                e.boxmm('appOfficeTrim', (s0, H, c0 - 0.02), (s1, H + 0.05, c1 + 0.02))
            else:
                e.boxmm('appOfficeTrim', (c0 - 0.02, H, s0), (c1 + 0.02, H + 0.05, s1))
            for (a0, a1, y0, y1) in openings:
                if along == 'x':
                    if y0 > 0:
                        e.boxmm('appOfficeTrim', (a0, y0 - 0.04, c0 - 0.03), (a1, y0 + 0.01, c1 + 0.03))
                    e.boxmm('appOfficeTrim', (a0, y1 - 0.01, c0 - 0.01), (a1, y1 + 0.04, c1 + 0.01))
                else:
                    if y0 > 0:
                        e.boxmm('appOfficeTrim', (c0 - 0.03, y0 - 0.04, a0), (c1 + 0.03, y0 + 0.01, a1))
                    e.boxmm('appOfficeTrim', (c0 - 0.01, y1 - 0.01, a0), (c1 + 0.01, y1 + 0.04, a1))

    with e.tf(name='Office'):
        e.boxmm('appCarpet', (x0, 0, z0), (X, 0.012, Z))
        # outer office walls (the hall walls close the south and east sides)
        owall('x', z0, z0 + T, x0, X,
              [(22.0, 24.0, 1.0, 2.2), (24.4, 25.8, 1.0, 2.2), (27.5, 29.5, 1.0, 2.2), (30.0, 31.5, 1.0, 2.2)],
              name='Office_Wall_North')
        owall('z', x0, x0 + T, z0 + T, Z,
              [(13.3, 14.7, 1.0, 2.2), (15.1, 16.9, 0.0, 2.2), (17.6, 19.4, 1.0, 2.2), (19.9, 21.4, 1.0, 2.2)],
              name='Office_Wall_West')
        # meeting room partition: x in [26.1, 32], z in [12.65, 17]
        owall('z', 26.0, 26.0 + 0.1, z0 + T, 17.1, [(13.1, 14.5, 1.0, 2.2), (15.0, 16.8, 0.0, 2.2)],
              name='Office_MeetingRoom_Wall_W')
        owall('x', 17.0, 17.1, 26.1, X, [(28.0, 30.5, 1.0, 2.2)], name='Office_MeetingRoom_Wall_S')
        with e.tf((21.0, 0, 16.0), name='Office_Door'):
            e.boxmm('appOfficeTrim', (-0.02, 0, 0.88), (0.17, 2.25, 0.95))
            e.boxmm('appOfficeTrim', (-0.02, 0, -0.95), (0.17, 2.25, -0.88))
            e.boxmm('appDoorLeaf', (0.17, 0.02, 0.9), (1.05, 2.15, 0.94))   # leaf opened into the office
        e.footprint('office', x0, z0, X, Z)
        # open-plan office: two desk clusters
        n = 1
        for cx in (23.2, 29.2):
            for dx in (-0.8, 0.8):
                for dz, yaw in ((-0.4, math.pi), (0.4, 0.0)):
                    with e.tf((cx + dx, 0, 19.6 + dz), rot_y(yaw), name='Desk_%d' % n):
                        e.use_proto('Desk', {})
                        with e.tf((0, 0, 0.75)):
                            e.use_proto('OfficeChair', {})
                    n += 1
        # filing cabinets along the north wall of the open office
        with e.tf(name='Office_Cabinets'):
            for k in range(5):
                xc = 21.7 + 0.85 * k
                e.boxmm('appCabinetGrey', (xc - 0.4, 0, 12.7), (xc + 0.4, 1.25, 13.15))
                for j in range(3):
                    e.boxmm('appDarkGrey', (xc - 0.1, 0.3 + 0.38 * j, 13.15), (xc + 0.1, 0.33 + 0.38 * j, 13.18))
            e.boxmm('appCabinetGrey', (25.5, 0, 12.7), (26.3, 1.0, 13.3))                  # printer
            e.boxmm('appDarkGrey', (25.6, 1.0, 12.8), (26.2, 1.15, 13.2))
        with e.tf((21.6, 0, 21.5), name='Office_Plant_1'):
            e.cyl('appPlantPot', 0.2, 0.4, (0, 0.2, 0))
            e.sphere('appPlant', 0.35, (0, 0.75, 0))
        # meeting room
        with e.tf((29.9, 0, 14.8), name='Office_MeetingTable'):
            e.boxmm('appWood', (-1.2, 0.72, -0.55), (1.2, 0.76, 0.55))
            for x in (-1.0, 1.0):
                e.boxmm('appDarkGrey', (x - 0.05, 0, -0.35), (x + 0.05, 0.72, 0.35))
            for x in (-0.6, 0.6):
                for z, yaw in ((-0.85, math.pi), (0.85, 0.0)):
                    with e.tf((x, 0, z), rot_y(yaw)):
                        e.use_proto('OfficeChair', {'seatColor': '0.45 0.12 0.12'})
            e.boxmm('appDarkGrey', (2.0, 1.0, -1.0), (2.06, 1.9, 1.0))    # screen on the east wall


def build_world(e):
    rng = random.Random(862)
    e.line('#VRML V2.0 utf8')
    e.line('# tourgen demo factory hall -- generated by tools/factory/make_factory.py; do not edit by hand.')
    e.line('# Y up, metres, floor top at y = 0; hall inner faces at x = +-32, z = +-22.')
    e.line('WorldInfo { title "tourgen demo factory" info [ "Generated by tools/factory/make_factory.py" '
           '"Units: metres, +Y up, floor top surface at y = 0" '
           '"Written for the tourgen project; same licence as the tourgen repository" ] }')
    e.line('NavigationInfo { type [ "EXAMINE" "WALK" "FLY" "ANY" ] avatarSize [ 0.25 1.6 0.75 ] '
           'speed 1.5 headlight TRUE visibilityLimit 0 }')
    e.line('Background { skyColor [ 0.36 0.55 0.85, 0.62 0.75 0.92, 0.86 0.90 0.95 ] skyAngle [ 0.9, 1.57 ] '
           'groundColor [ 0.30 0.31 0.28, 0.42 0.42 0.38 ] groundAngle [ 1.57 ] }')
    vps = [('Overview from above the south-east corner', (52, 42, 44), (0, 0, 0), 0.9),
           ('Entrance: outside the south roller door', (0, 1.7, 30), (0, 1.5, 0), 0.9),
           ('Rack aisle between Rack_R3 and Rack_R4, looking east', (-31.0, 1.7, -13.95), (0, 1.7, -13.95), 0.9),
           ('Top view of the whole hall', (0, 95, 0), (0, 0, 0), 0.8)]
    for desc, pos, tgt, fov in vps:
        e.line('Viewpoint { position %s orientation %s fieldOfView %s description "%s" }'
               % (vec(*pos), vec(*look_at(pos, tgt)), fmt(fov), desc))
    e.line('DirectionalLight { direction -0.4 -1 -0.3 intensity 0.55 ambientIntensity 0.2 }')
    e.line('DirectionalLight { direction 0.5 -1 0.45 intensity 0.3 }')
    for (x, z) in ((-18, -13), (18, -13), (-18, 12), (12, 11), (0, 0)):
        e.line('PointLight { location %s radius 28 intensity 0.4 ambientIntensity 0.05 attenuation 1 0 0 }'
               % vec(x, 7.0, z))
    e.line('PointLight { location 24 2.8 17.5 radius 9 intensity 0.35 }')

    proto_pallet(e)
    proto_loads(e)
    proto_rack(e)
    proto_cnc(e)
    proto_press(e)
    proto_conveyor(e)
    proto_robot_cell(e)
    proto_forklift(e)
    proto_workshop(e)
    proto_office_furniture(e)

    doors = [
        dict(name='Door_South_Main', wall='S', c=0.0, w=4.0, h=4.5, kind='roller'),
        dict(name='Door_North_Loading', wall='N', c=0.0, w=4.0, h=4.5, kind='roller'),
        dict(name='Door_West', wall='W', c=0.0, w=1.8, h=2.2, kind='personnel'),
        dict(name='Door_East', wall='E', c=0.0, w=1.8, h=2.2, kind='personnel'),
        dict(name='Door_Office_South', wall='S', c=26.5, w=1.8, h=2.2, kind='personnel'),
    ]
    with e.tf(name='Building'):
        build_hall(e, doors)
        floor_markings(e)
    build_storage(e, rng)
    build_machining(e, rng)
    build_presses(e, rng)
    build_robots(e, rng)
    build_office(e, rng)
    write_animations(e)


def ascii_map(footprints, cell=0.5):
    nx = int(2 * HALL_X / cell)
    nz = int(2 * HALL_Z / cell)
    g = [['.'] * nx for _ in range(nz)]
    for (name, x0, z0, x1, z1) in footprints:
        ch = name[0] if name[0].isalpha() else '#'
        for j in range(nz):
            zc = -HALL_Z + (j + 0.5) * cell
            if not z0 <= zc <= z1:
                continue
            for i in range(nx):
                xc = -HALL_X + (i + 0.5) * cell
                if x0 <= xc <= x1:
                    g[j][i] = ch
    return '\n'.join(''.join(r) for r in g)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_out = os.path.normpath(os.path.join(here, '..', '..', 'models', 'factory.wrl'))
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('-o', '--output', default=default_out)
    ap.add_argument('--map', action='store_true', help='print an ASCII footprint plan')
    args = ap.parse_args()
    e = Emitter()
    build_world(e)
    text = e.text()
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    with open(args.output, 'w', encoding='utf-8', newline='\n') as f:
        f.write(text)
    print('wrote %s (%d bytes)' % (args.output, len(text.encode('utf-8'))))
    print('%d PROTOs; top-level instances: ' % len(PROTO_KINDS)
          + ', '.join('%s %d' % (k, e.proto_uses.get(k, 0)) for k in PROTO_KINDS))
    print('%d top-level DEF names' % len(e.top_defs))
    if args.map:
        print(ascii_map(e.footprints))
    return 0


if __name__ == '__main__':
    sys.exit(main())
