"""Regenerate torpedo.xml from remus100.toml: hull mesh (Myring-like profile) and the hull's
inertial, chosen so that hull + gimbal + propeller + fins total exactly the table's rigid-body
values (mass, CG, inertia about the CB). Run: python models/make_torpedo.py
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import mujoco  # noqa: E402

from auv_mj.model import hull_inertial  # noqa: E402
from auv_mj.params import load_params  # noqa: E402

NOSE, TAIL_END_R = 0.191, 0.02     # nose length (Prestero's a), tail-cone end radius


def profile(p, n_nose=8, n_tail=8):
    """(x, r) stations from nose tip to tail, hull frame (origin at the CB, x forward)."""
    R, L = p["D"] / 2, p["L"]
    x_nose = 0.611                   # CB is 0.611 m aft of the nose (Prestero)
    x_tail = x_nose - L
    x_cyl_end = x_nose - NOSE - 0.654
    pts = [(x_nose, 0.004)]
    for i in range(1, n_nose + 1):   # elliptic nose
        s = i / n_nose
        pts.append((x_nose - NOSE * s, R * math.sqrt(1 - (1 - s) ** 2)))
    for i in range(1, n_tail + 1):   # parabolic tail taper
        s = i / n_tail
        pts.append((x_cyl_end + (x_tail - x_cyl_end) * s, R - (R - TAIL_END_R) * s * s))
    return pts


def mesh_vertices(p, n_theta=16):
    verts = []
    for x, r in profile(p):
        for k in range(n_theta):
            a = 2 * math.pi * k / n_theta
            verts.append(f"{x:.4f} {r * math.cos(a):.4f} {r * math.sin(a):.4f}")
    return "  ".join(verts)


def main():
    p = load_params()
    path = HERE / "torpedo.xml"
    xml = path.read_text()
    xml = re.sub(r'(<mesh name="hull" vertex=")[^"]*(")', lambda m: m.group(1) + mesh_vertices(p) + m.group(2), xml)
    model = mujoco.MjModel.from_xml_string(xml)
    mass, com, full = hull_inertial(model, p)
    line = (f'<inertial pos="{com[0]:.10g} {com[1]:.10g} {com[2]:.10g}" mass="{mass:.10g}" '
            f'fullinertia="{full[0]:.10g} {full[1]:.10g} {full[2]:.10g} {full[3]:.10g} {full[4]:.10g} {full[5]:.10g}"/>')
    xml = re.sub(r'<inertial pos="[^"]*" mass="[^"]*" fullinertia="[^"]*"/><!-- hull -->', line + "<!-- hull -->", xml)
    path.write_text(xml)
    print(f"wrote {path}: hull mass {mass:.6f} kg, COM {com}")


if __name__ == "__main__":
    main()
