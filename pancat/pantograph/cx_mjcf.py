"""Writer of models/cx_pantograph.xml from the reconstructed CX geometry.

The shipped XML is generated, not hand-edited: `python -m pancat.pantograph.cx_mjcf` rewrites
it, and a test checks that the shipped file matches this writer. Every number in the XML is
traceable to `cx_geometry` (Tables 1-6 of Pombo et al. 2009, as reconstructed) or to a
documented default below.

Kinematic tree (hinges about -y, the planar raising direction): base -> lower_arm (RJ1)
-> top_arm (RJ2) -> stabilisation_arm (RJ3) -> strip (three joints); base -> lower_link
(SJ1); lower_arm -> top_link (SJ3). Loops closed by `equality connect` at SJ2 (top arm
lever / lower link) and SJ4 (top link / stabilisation arm) between explicit sites.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import mujoco

from pancat.constants import GRAVITY_MS2
from pancat.pantograph import cx_geometry as g

# Default time step [s] and the stiff loop-closure parameters (docs/design.md, measured):
# solref = (2 dt, 1), solimp = (0.99, 0.999, 0.001).
TIMESTEP = 5e-4
SOLIMP = (0.99, 0.999, 0.001)
# Nominal static contact force [N]: EN 50367 AC pantographs 60-90 N, about 70 N nominal.
F_STATIC_N = 70.0
GRAVITY = GRAVITY_MS2  # [m/s^2] (`pancat.constants`)

_TREE = {  # child: (parent, joint, joint point on child as Table 2 entry index)
    "lower_arm": ("base", "RJ1"),
    "top_arm": ("lower_arm", "RJ2"),
    "stabilisation_arm": ("top_arm", "RJ3"),
    "lower_link": ("base", "SJ1"),
    "top_link": ("lower_arm", "SJ3"),
}
_CONNECTS = ("SJ2", "SJ4")
_JOINT_NAME = {"RJ1": "raising", "RJ2": "knee", "RJ3": "head_pivot",
               "SJ1": "lower_link_pivot", "SJ3": "top_link_pivot"}


def _f(*v: float) -> str:
    return " ".join(f"{x:.12g}" for x in v)


def _quat(theta: float) -> str:
    """Quaternion of a planar angle theta (rotation of -theta about +y)."""
    return _f(math.cos(theta / 2), 0.0, -math.sin(theta / 2), 0.0)


def _relative(child: g.PlanarPose, parent: g.PlanarPose) -> tuple[float, float, float]:
    dx, dz = child.x - parent.x, child.z - parent.z
    c, s = math.cos(parent.theta), math.sin(parent.theta)
    return (dx * c + dz * s, -dx * s + dz * c, child.theta - parent.theta)


def _sites_of(body: str) -> list[str]:
    out = [f'<site name="{body}_com" pos="0 0 0"/>']
    for jname, (bi, pi, bj, pj) in g.TABLE2_POINTS.items():
        for b, p in ((bi, pi), (bj, pj)):
            if b == body:
                out.append(f'<site name="{jname}_{body}" pos="{_f(p[0], 0, p[1])}"/>')
    for sname, (_, _, si, qi, sj, qj) in g.TABLE3_SPRINGS.items():
        for sb, q, end in ((si, qi, "i"), (sj, qj, "j")):
            if sb == body:
                out.append(f'<site name="{sname}_{end}" pos="{_f(*q)}"/>')
    for lname, (lb, lq) in g.TABLE4_LOADS.items():
        if lb == body:
            out.append(f'<site name="load_{lname}" pos="{_f(*lq)}"/>')
    return out


def _inertial(body: str) -> str:
    mass, inertia, _, _ = g.TABLE1[body]
    return f'<inertial pos="0 0 0" mass="{mass:.12g}" diaginertia="{_f(*inertia)}"/>'


def _body_xml(name: str, poses: dict[str, g.PlanarPose], children: dict[str, list[str]],
              indent: int) -> list[str]:
    pad = "  " * indent
    parent = next((p for c, (p, _) in _TREE.items() if c == name), None)
    if name == "strip":
        parent = "stabilisation_arm"
    if parent is None:  # base: world (train) frame origin = base attachment point
        pos, quat = _f(0, 0, -g.BASE_ATTACHMENT[2]), _quat(0.0)
    else:
        rx, rz, rth = _relative(poses[name], poses[parent])
        pos, quat = _f(rx, 0, rz), _quat(rth)
    lines = [f"{pad}<!-- {_citation(name)} -->",
             f'{pad}<body name="{name}" pos="{pos}" quat="{quat}">', f"{pad}  {_inertial(name)}"]
    if name in _TREE:
        jn = _TREE[name][1]
        p = g.TABLE2_POINTS[jn][3]
        lines.append(f'{pad}  <joint name="{_JOINT_NAME[jn]}" class="planar" '
                     f'pos="{_f(p[0], 0, p[1])}"/>')
    if name == "strip":
        lines += [f'{pad}  <joint name="strip_longitudinal" type="slide" axis="1 0 0"/>',
                  f'{pad}  <joint name="strip_vertical" type="slide" axis="0 0 1"/>',
                  f'{pad}  <joint name="strip_roll" type="hinge" axis="1 0 0"/>',
                  f'{pad}  <site name="strip_P" pos="{_f(*g.STRIP_P)}"/>',
                  f'{pad}  <site name="strip_Q" pos="{_f(*g.STRIP_Q)}"/>']
    lines += [f"{pad}  {s}" for s in _sites_of(name)]
    lines.append(f'{pad}  <geom name="{name}_visual" class="visual" {_visual_geom(name)}/>')
    for child in children.get(name, []):
        lines += _body_xml(child, poses, children, indent + 1)
    lines.append(f"{pad}</body>")
    return lines


def _citation(name: str) -> str:
    """Where a body's numbers come from (its Table 1 row, its joint's Table 2 row)."""
    k = g.BODY_ORDER.index(name) + 1
    text = (f"{name}: Pombo et al. 2009 Table 1 row {k} (mass, inertias; pose from the "
            "Table 1 fit, cx_geometry.assemble_planar)")
    if name in _TREE:
        text += f"; joint {_TREE[name][1]} at its Table 2 points"
    elif name == "strip":
        text += "; contact ends P, Q of Table 6"
    springs = [n for n, sp in g.TABLE3_SPRINGS.items() if name in (sp[2], sp[4])]
    if springs:
        text += f"; Table 3 spring ends: {', '.join(springs)}"
    return text


def _visual_geom(name: str) -> str:
    """A simple visual primitive (no collision, no mass) sized from the joint points."""
    if name == "base":
        return 'type="box" size="0.45 0.35 0.06" pos="0.1 0 0.07"'
    if name == "strip":
        return 'type="box" size="0.03 0.8 0.02"'
    if name == "stabilisation_arm":
        return 'type="box" size="0.05 0.4 0.03"'
    pts = [p for (bi, pi, bj, pj) in g.TABLE2_POINTS.values() for b, p in ((bi, pi), (bj, pj))
           if b == name]
    a, b = min(pts), max(pts)
    return f'type="capsule" size="0.025" fromto="{_f(a[0], 0, a[1], b[0], 0, b[1])}"'


def spring_lengths(alpha: float) -> dict[str, float]:
    """Assembled length of every Table 3 spring at raising angle alpha [m]."""
    poses = g.assemble_planar(alpha)
    out = {}
    for name, (_, _, bi, pi, bj, pj) in g.TABLE3_SPRINGS.items():
        a, b = poses[bi].point(pi[0], pi[2]), poses[bj].point(pj[0], pj[2])
        out[name] = math.sqrt((a[0] - b[0]) ** 2 + (pi[1] - pj[1]) ** 2 + (a[1] - b[1]) ** 2)
    return out


def build_xml() -> str:
    """The CX MJCF text at the Table 1 fit, spring rest lengths in static equilibrium.

    Two passes: the first text carries the assembled spring lengths; it is compiled and
    equilibrated (`Pantograph.assemble`, contact force F_STATIC_N at the home height), and
    the equilibrium rest lengths go into the final text, so the `home` keyframe is at rest.
    """
    from pancat.pantograph.wrapper import Pantograph

    alpha = g.table1_alpha()
    first = _xml_text(alpha, spring_lengths(alpha))
    panto = Pantograph(mujoco.MjModel.from_xml_string(first), "cx", "cx_mjcf", "knee_leading")
    panto.assemble()
    rest = dict(zip(g.TABLE3_SPRINGS, panto.model.tendon_lengthspring[:, 0], strict=True))
    return _xml_text(alpha, rest)


def _xml_text(alpha: float, lengths: dict[str, float]) -> str:
    poses = g.assemble_planar(alpha)
    children: dict[str, list[str]] = {}
    for child, (parent, _) in _TREE.items():
        children.setdefault(parent, []).append(child)
    children.setdefault("stabilisation_arm", []).append("strip")
    lines = [
        '<mujoco model="cx_pantograph">',
        "  <!-- Generated by pancat.pantograph.cx_mjcf from Pombo et al. 2009 Tables 1-6;",
        "       see models/README.md for every reconstruction decision. Do not hand-edit. -->",
        '  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>',
        f'  <option timestep="{TIMESTEP:g}" integrator="implicitfast" '
        f'gravity="0 0 {-GRAVITY:g}"/>',
        "  <default>",
        '    <site size="0.01" group="3"/>',
        f'    <equality solref="{_f(2 * TIMESTEP, 1)}" solimp="{_f(*SOLIMP)}"/>',
        '    <default class="planar"><joint type="hinge" axis="0 -1 0"/></default>',
        '    <default class="visual"><geom contype="0" conaffinity="0" group="1" '
        'rgba="0.6 0.6 0.65 1"/></default>',
        "  </default>",
        "  <worldbody>",
        '    <site name="train_frame" pos="0 0 0"/>',
    ]
    lines += _body_xml("base", poses, children, 2)
    lines += ["  </worldbody>", "  <equality>"]
    for jn in _CONNECTS:
        bi, _, bj, _ = g.TABLE2_POINTS[jn]
        lines.append(f'    <connect name="{jn}" site1="{jn}_{bi}" site2="{jn}_{bj}"/>')
    lines += ["  </equality>", "  <tendon>"]
    for name, (k, c, *_rest) in g.TABLE3_SPRINGS.items():
        lines += [f'    <spatial name="{name}" stiffness="{k:g}" damping="{c:g}" '
                  f'springlength="{lengths[name]:.12g}">',
                  f'      <site site="{name}_i"/>', f'      <site site="{name}_j"/>',
                  "    </spatial>"]
    lines += ["  </tendon>", "  <actuator>",
              '    <motor name="static_force" site="stabilisation_arm_com" refsite="train_frame" '
              'gear="0 0 1 0 0 0"/>',
              "  </actuator>", "  <custom>",
              f'    <numeric name="pancat_static_force_N" data="{F_STATIC_N:g}"/>',
              f'    <numeric name="pancat_height_range_m" data="{_f(*g.height_range())}"/>',
              f'    <numeric name="pancat_reference_height_m" '
              f'data="{g.strip_height(alpha):.12g}"/>',
              "  </custom>", "  <keyframe>",
              f'    <key name="home" ctrl="{F_STATIC_N:g}"/>',
              "  </keyframe>", "</mujoco>", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Write the CX model: `python -m pancat.pantograph.cx_mjcf [OUT.xml]`."""
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(__file__).resolve().parents[2] / "models" / (
        "cx_pantograph.xml")
    out.write_text(build_xml())
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
