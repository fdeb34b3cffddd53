"""The set-point a controller tracks: a point to hold, or a polyline followed at a set speed.

`Path(points, speed)` gives position, velocity and acceleration (NED) at time t: the reference
moves from the first point through the others at `speed` (m/s) and stops at the last; a single
point (or speed 0) is station keeping.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from .frames import wrap_scalar


class Path:
    def __init__(self, points, speed: float = 0.0):
        self.points = np.atleast_2d(np.asarray(points, dtype=float))
        if self.points.shape[1] != 3 or len(self.points) < 1:
            raise ValueError("reference points must be a list of [x, y, z] (m, NED)")
        self.speed = float(speed)
        seg = np.diff(self.points, axis=0)
        self.lengths = np.linalg.norm(seg, axis=1)
        self.cum = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.dirs = seg / np.where(self.lengths > 0, self.lengths, 1.0)[:, None]

    def __call__(self, t: float):
        zero = np.zeros(3)
        s = self.speed * t
        if len(self.points) == 1 or self.speed <= 0 or s >= self.cum[-1]:
            return self.points[-1].copy(), zero, zero
        i = int(np.searchsorted(self.cum, s, side="right") - 1)
        pos = self.points[i] + self.dirs[i] * (s - self.cum[i])
        return pos, self.dirs[i] * self.speed, zero

    def position(self, t: float) -> np.ndarray:
        """The reference position at t (NED, m), as __call__(t)[0] (a view: copy to keep it)."""
        s = self.speed * t
        if len(self.points) == 1 or self.speed <= 0 or s >= self.cum[-1]:
            return self.points[-1]
        return self(t)[0]

    @property
    def duration(self) -> float:
        """Time for the reference to reach its last point."""
        return float(self.cum[-1] / self.speed) if self.speed > 0 else 0.0


class RoundedPath:
    """`path` with each corner replaced by a circular arc of radius `radius` (m) tangent to both
    legs, followed at the same speed: a reference a hull whose tightest turn is `radius` can
    follow, its velocity turning at speed / radius and its acceleration the centripetal one.
    The arc is shrunk where a leg is shorter than the two tangent lengths it must hold. With
    `decel` > 0 (m/s^2) the reference slows down at that rate to stop at the last point instead
    of stopping dead there."""

    def __init__(self, path: Path, radius: float, decel: float = 0.0):
        self.points, self.speed, self.radius = path.points, path.speed, float(radius)
        self.decel = float(decel)
        pts = [p for p, L in zip(path.points, [1.0, *path.lengths]) if L > 0]   # no repeats
        pieces = []                      # (kind, length, data)
        start = pts[0]
        for i in range(1, len(pts) - 1):
            a = pts[i] - pts[i - 1]
            b = pts[i + 1] - pts[i]
            la, lb = np.linalg.norm(a), np.linalg.norm(b)
            a, b = a / la, b / lb
            turn = float(np.arccos(np.clip(a @ b, -1.0, 1.0)))
            if turn < 1e-9 or self.radius <= 0:
                continue
            # the tangent length R tan(turn / 2), at most half of either leg
            d = min(self.radius * np.tan(turn / 2), 0.5 * la, 0.5 * lb)
            R = d / np.tan(turn / 2)
            p0, p1 = pts[i] - a * d, pts[i] + b * d
            pieces.append(("line", float(np.linalg.norm(p0 - start)), (start, p0)))
            n = b - a * (a @ b)          # toward the centre, in the plane of the two legs
            n /= np.linalg.norm(n)
            pieces.append(("arc", R * turn, (p0 + n * R, -n * R, a * R, turn)))
            start = p1
        pieces.append(("line", float(np.linalg.norm(pts[-1] - start)), (start, pts[-1])))
        self.pieces = [p for p in pieces if p[1] > 0]
        self.cum = np.concatenate([[0.0], np.cumsum([p[1] for p in self.pieces])])
        self.end = pts[-1]
        V, total = self.speed, float(self.cum[-1])
        # the braking distance, and the time it starts at (at most the whole path)
        self._s_brake = min(total, V * V / (2 * self.decel)) if self.decel > 0 and V > 0 else 0.0
        self._t_brake = (total - self._s_brake) / V if V > 0 else 0.0
        # the unwrapped horizontal direction of travel, for track_rate (called each control
        # period: plain floats). Per piece: (direction at its start, None) for a line, or
        # (direction at its start, sense of the turn, (r0, t0) north and east) for an arc. A leg
        # with no horizontal extent (straight down) keeps the direction before it.
        self._cum = [float(x) for x in self.cum]
        self._track = []
        chi = None
        for kind, L, data in self.pieces:
            if kind == "line":
                d = data[1] - data[0]
                if math.hypot(d[0], d[1]) > 1e-9 * L:
                    a = math.atan2(d[1], d[0])
                    chi = a if chi is None else chi + wrap_scalar(a - chi)
                self._track.append((chi, None))
            else:
                _, r0, t0, turn = data
                arc = (float(r0[0]), float(r0[1]), float(t0[0]), float(t0[1]))
                # sense: +1 to starboard (the centre, along -r0, to the right of the tangent
                # t0: -r0 . (-t0_e, t0_n) > 0), 0 for a corner in a vertical plane
                cross = arc[0] * arc[3] - arc[1] * arc[2]
                sense = math.copysign(1.0, cross) if abs(cross) > 1e-9 * L * L else 0.0
                a = math.atan2(arc[3], arc[2]) if math.hypot(arc[2], arc[3]) > 1e-9 * L else chi
                chi = a if chi is None else (chi if a is None else chi + wrap_scalar(a - chi))
                self._track.append((chi, (sense, turn, arc)))
                chi = self._arc_angle(chi, sense, turn, arc, 1.0)
        # (a path that starts straight down: the first direction it has, no turn before it)
        first = next((c for c, _ in self._track if c is not None), 0.0)
        self._track = [(first if c is None else c, arc) for c, arc in self._track]

    @staticmethod
    def _arc_angle(chi0, sense, turn, arc, f):
        """The unwrapped direction of travel a fraction f along an arc starting at chi0."""
        if chi0 is None:
            return None
        rn, re, tn, te = arc
        phi = f * turn
        cp, sp = math.cos(phi), math.sin(phi)
        dn, de = -rn * sp + tn * cp, -re * sp + te * cp
        scale = 1e-12 * (abs(rn) + abs(re) + abs(tn) + abs(te))
        if math.hypot(dn, de) <= scale:
            return chi0
        # measured from the arc's own start direction (chi0 is it unwrapped, with its rounding:
        # at the arc's start d must come out 0, not -1e-15 and a turn)
        a0 = math.atan2(te, tn) if math.hypot(tn, te) > scale else chi0
        d = wrap_scalar(math.atan2(de, dn) - a0)
        # the horizontal direction turns one way along the arc, by at most pi
        if sense > 0 and d < 0:
            d += 2 * math.pi
        elif sense < 0 and d > 0:
            d -= 2 * math.pi
        return chi0 + wrap_scalar(a0 - chi0) + d

    def _progress(self, t: float) -> tuple:
        """Arc length, speed and tangential acceleration along the path at time t."""
        V, a = self.speed, self.decel
        if t <= self._t_brake or self._s_brake <= 0:
            return V * t, V, 0.0
        tb = t - self._t_brake
        if tb >= V / a:
            return float(self.cum[-1]), 0.0, 0.0
        return V * self._t_brake + V * tb - 0.5 * a * tb * tb, V - a * tb, -a

    def __call__(self, t: float):
        zero = np.zeros(3)
        s, V, at = self._progress(t)
        if self.speed <= 0 or len(self.pieces) == 0 or s >= self.cum[-1] or V <= 0:
            return self.end.copy(), zero, zero
        i = int(np.searchsorted(self.cum, s, side="right") - 1)
        kind, L, data = self.pieces[i]
        f = (s - self.cum[i]) / L
        if kind == "line":
            p0, p1 = data
            tangent = (p1 - p0) / L
            return p0 + (p1 - p0) * f, tangent * V, tangent * at
        c, r0, t0, turn = data           # centre, radius vector and tangent (times R) at start
        phi = f * turn
        R = L / turn
        cp, sp = np.cos(phi), np.sin(phi)
        pos = c + r0 * cp + t0 * sp
        tangent = (-r0 * sp + t0 * cp) / R
        # centripetal (V^2 / R toward the centre) plus the tangential
        acc = -(r0 * cp + t0 * sp) / R * (V * V / R) + tangent * at
        return pos, tangent * V, acc

    def track_angle(self, t: float) -> float:
        """The horizontal direction of travel (rad from north, NED) of the path at time t,
        unwrapped along the path (a U-turn to port goes from 0 to -pi, not to +pi); the last
        leg's once it has stopped."""
        s = min(self._progress(t)[0], self._cum[-1])
        i = min(max(bisect.bisect_right(self._cum, s) - 1, 0), len(self._track) - 1)
        chi, arc = self._track[i]
        if arc is None:
            return chi
        sense, turn, vec = arc
        f = (s - self._cum[i]) / (self._cum[i + 1] - self._cum[i])
        return self._arc_angle(chi, sense, turn, vec, f)

    def track_rate(self, t: float, h: float) -> float:
        """The mean turn rate of the direction of travel over [t - h, t + h] (rad/s): V / R on
        an arc's interior, ramped over 2 h at its ends (h > 0, s)."""
        a, b = max(t - h, 0.0), t + h
        if self.speed <= 0 or not self._track:
            return 0.0
        return (self.track_angle(b) - self.track_angle(a)) / (b - a)

    @property
    def duration(self) -> float:
        if self.speed <= 0:
            return 0.0
        return self._t_brake + (self.speed / self.decel if self._s_brake > 0 else 0.0)
