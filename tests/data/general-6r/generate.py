#!/usr/bin/env python3
"""Writes the URDFs of this folder from the arms' published Denavit-Hartenberg tables.

Ten real six-revolute arms with no spherical wrist, no spherical shoulder and no three
parallel axes: every one needs the general 6R inverse kinematics (tests/ik.rs). Only
the kinematic chain is written (no meshes, no inertia). Lengths in the tables are in
millimetres (converted to metres); angles in radians.

Conventions: "standard" rows are (a_i, alpha_i, d_i, theta_i) with
T = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); "modified" (Craig) rows are
(alpha_{i-1}, a_{i-1}, d_i, theta_i) with T = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i).

Run: python3 tests/data/general-6r/generate.py (rewrites the .urdf files beside it).
"""

import math
import os

PI = math.pi


def jaco(name, source, d1, d2, d3, d4, d5, d6, e2, aa, limits):
    # Kinova's "DH Parameters of Jaco/Mico" (classic DH, curved wrist of half-angle aa).
    sa, s2a = math.sin(aa), math.sin(2 * aa)
    d4b = d3 + sa / s2a * d4
    d5b = sa / s2a * d4 + sa / s2a * d5
    d6b = sa / s2a * d5 + d6
    rows = [
        (0, PI / 2, d1, 0),
        (d2, PI, 0, 0),
        (0, PI / 2, -e2, 0),
        (0, 2 * aa, -d4b, 0),
        (0, 2 * aa, -d5b, 0),
        (0, PI, -d6b, 0),
    ]
    return dict(name=name, source=source, convention="standard", rows=rows, limits=limits)


DEG = PI / 180
FULL = [(-2 * PI, 2 * PI)] * 6
ARMS = [
    dict(
        name="fanuc-crx-10ia",
        source="Abbes and Poisson, Geometric Approach for Inverse Kinematics of the FANUC CRX "
        "Collaborative Robot, Robotics 13 (2024) 91, table 2 (modified DH; J3 taken as its own joint)",
        convention="modified",
        rows=[(0, 0, 0, 0), (-PI / 2, 0, 0, -PI / 2), (PI, 540, 0, 0), (-PI / 2, 0, -540, 0),
              (PI / 2, 0, 150, 0), (-PI / 2, 0, -160, 0)],
        limits=[(-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG), (-270 * DEG, 270 * DEG),
                (-190 * DEG, 190 * DEG), (-180 * DEG, 180 * DEG), (-225 * DEG, 225 * DEG)],
    ),
    dict(
        name="fanuc-crx-10ia-l",
        source="Abbes and Poisson (2024), table 2, with the CRX-10iA/L upper arm a2 = 710 mm",
        convention="modified",
        rows=[(0, 0, 0, 0), (-PI / 2, 0, 0, -PI / 2), (PI, 710, 0, 0), (-PI / 2, 0, -540, 0),
              (PI / 2, 0, 150, 0), (-PI / 2, 0, -160, 0)],
        limits=[(-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG), (-270 * DEG, 270 * DEG),
                (-190 * DEG, 190 * DEG), (-180 * DEG, 180 * DEG), (-225 * DEG, 225 * DEG)],
    ),
    dict(
        name="fanuc-crx-20ia-l",
        source="robotkinematicscatalogue (SaltworkerMLU), Fanuc_CRX_20iAL (modified DH)",
        convention="modified",
        rows=[(0, 0, 0, 0), (-PI / 2, 0, 0, -PI / 2), (0, 710, 0, 0), (-PI / 2, 0, 540, 0),
              (PI / 2, 0, -150, 0), (-PI / 2, 0, 160, 0)],
        limits=[(-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG), (-180 * DEG, 250 * DEG),
                (-190 * DEG, 190 * DEG), (-180 * DEG, 180 * DEG), (-225 * DEG, 225 * DEG)],
    ),
    dict(
        name="abb-crb-15000",
        source="robotkinematicscatalogue (SaltworkerMLU), ABB_CRB_15000 GoFa (modified DH)",
        convention="modified",
        rows=[(0, 0, 265, 0), (-PI / 2, 0, 0, -PI / 2), (0, 444, 0, 0), (-PI / 2, 110, 470, 0),
              (PI / 2, 0, 0, 0), (-PI / 2, 80, 101, PI)],
        limits=[(-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG), (-225 * DEG, 85 * DEG),
                (-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG), (-180 * DEG, 180 * DEG)],
    ),
    dict(
        name="ufactory-xarm6",
        source="UFactory xArm developer documentation, xArm6 kinematic parameters (standard DH; "
        "a2 = sqrt(284.5^2 + 53.5^2), T2_offset = -atan(284.5 / 53.5))",
        convention="standard",
        rows=[(0, -PI / 2, 267, 0),
              (math.hypot(284.5, 53.5), 0, 0, -math.atan(284.5 / 53.5)),
              (77.5, -PI / 2, 0, math.atan(284.5 / 53.5)),
              (0, PI / 2, 342.5, 0), (76, -PI / 2, 0, 0), (0, 0, 97, 0)],
        limits=[(-2 * PI, 2 * PI), (-2.059, 2.0944), (-3.927, 0.19198), (-2 * PI, 2 * PI),
                (-1.69297, PI), (-2 * PI, 2 * PI)],
    ),
    jaco("kinova-jaco2-6dof-curved",
         "Kinova, DH parameters of the JACO2 6-DOF curved wrist (j2n6s300): D1..D6, e2, aa = 30 deg",
         275.5, 410, 207.3, 74.1, 74.1, 160, 9.8, PI / 6, FULL),
    jaco("kinova-jaco-v1",
         "Kinova, DH Parameters of Jaco v1.0.8 (2013), as in Corke's mdl_jaco: aa = 11 pi / 72",
         275.5, 410, 207.3, 74.3, 74.3, 168.7, 9.8, 11 * PI / 72, FULL),
    jaco("kinova-mico",
         "Kinova, DH Parameters of Mico v1.0.1 (2013), as in Corke's mdl_mico: aa = pi / 6",
         275.5, 290, 123.3, 74.1, 74.1, 160, 7.0, PI / 6, FULL),
    dict(
        name="kinova-link-6",
        source="robotkinematicscatalogue (SaltworkerMLU), Kinova_Link_6 (modified DH)",
        convention="modified",
        rows=[(0, 0, 190.5, 0), (-PI / 2, 110.24, -22.447, -PI / 2), (0, 485, 0, -PI / 2),
              (-PI / 2, 0, 374.91, 0), (PI / 2, 0, 139.879, PI / 2), (-PI / 2, 86, 179.028, PI / 2)],
        limits=FULL,
    ),
    dict(
        name="automata-eva",
        source="robotkinematicscatalogue (SaltworkerMLU), Automata_EVA (modified DH)",
        convention="modified",
        rows=[(0, 0, 283, 0), (-PI / 2, 56, 0, -PI / 2), (0, 205, 0, 0), (-PI / 2, 56, 291, 0),
              (PI / 2, 0, 0, 0), (-PI / 2, 65, 104, PI)],
        limits=[(-179 * DEG, 179 * DEG), (-155 * DEG, 70 * DEG), (-160 * DEG, 45 * DEG),
                (-179 * DEG, 179 * DEG), (-155 * DEG, 10 * DEG), (-179 * DEG, 179 * DEG)],
    ),
]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]


def rx(t):
    c, s = math.cos(t), math.sin(t)
    return [[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]]


def tr(x, y, z):
    return [[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]


def origin(m):
    # URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
    pitch = math.atan2(-m[2][0], math.hypot(m[0][0], m[1][0]))
    if abs(math.cos(pitch)) > 1e-9:
        roll = math.atan2(m[2][1], m[2][2])
        yaw = math.atan2(m[1][0], m[0][0])
    else:
        roll, yaw = math.atan2(-m[1][2], m[1][1]), 0.0
    xyz = " ".join(f"{m[i][3]:.9g}" for i in range(3))
    rpy = " ".join(f"{v:.17g}" for v in (roll, pitch, yaw))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def urdf(arm):
    mm = 1e-3
    before = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    joints = []
    for i, row in enumerate(arm["rows"]):
        if arm["convention"] == "standard":
            a, alpha, d, theta = row
            place = mul(before, rz(theta))
            before = mul(tr(0, 0, d * mm), mul(tr(a * mm, 0, 0), rx(alpha)))
        else:
            alpha, a, d, theta = row
            place = mul(before, mul(rx(alpha), mul(tr(a * mm, 0, 0), rz(theta))))
            before = tr(0, 0, d * mm)
        joints.append(place)
    out = ['<?xml version="1.0"?>',
           f'<!-- {arm["name"]}: written by generate.py from {arm["source"]}. -->',
           f'<robot name="{arm["name"]}">', '  <link name="base"/>']
    parent = "base"
    for i, place in enumerate(joints):
        lo, hi = arm["limits"][i]
        out += [f'  <link name="link{i + 1}"/>',
                f'  <joint name="j{i + 1}" type="revolute">',
                f'    <parent link="{parent}"/>', f'    <child link="link{i + 1}"/>',
                f'    {origin(place)}', '    <axis xyz="0 0 1"/>',
                f'    <limit lower="{lo:.9g}" upper="{hi:.9g}" effort="100" velocity="3"/>',
                '  </joint>']
        parent = f"link{i + 1}"
    out += ['  <link name="tool"/>', '  <joint name="tool_joint" type="fixed">',
            f'    <parent link="{parent}"/>', '    <child link="tool"/>',
            f'    {origin(before)}', '  </joint>', '</robot>', '']
    return "\n".join(out)


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    for arm in ARMS:
        with open(os.path.join(here, arm["name"] + ".urdf"), "w") as f:
            f.write(urdf(arm))
        print(arm["name"])
