#!/usr/bin/env python3
"""Where the Target's panels are during the approach, by spin sign: a geometry check written apart
from the planner (its own Cardan angles, R_pre and flat spin, from the conventions in
planner/target/target_orientation.h and the reference scenario's numbers).

For every key (phi1, phi2, phi3) of a grid and spin +-w, the Target turns about z_T through the approach
and tracking (t in [t0, t_grasp]) into the orientation the key fixes at t_grasp. The "corridor" is the
segment from the arm's shoulder centre (0.9, 0, 0) in O (the Servicer at the Observation Point) to the
grasp point at the same instant: a stand-in for where the arm has to be. Printed per key and spin: the
least distance between the corridor and each panel (box) over the window, and when.

  python3 bench/panel_sweep.py [--spin 4] [--grid protocol-dense|paper-demo] [--grasp-y -0.35]

--grasp-y moves the grasp point to the ring's other rim point (tests/planner/problem/mirrored_grasp):
the keys then mean orientations relative to that point.
"""
import argparse
import math

# The reference scenario (scenarios/reference/scenario.yaml, servicer.urdf).
COM = (2.6, 0.0, 0.0)
GRASP_T = (-0.62, 0.35, 0.0)
PANELS = {"target_panel_pos": ((0.0, 1.05, 0.0), (0.4, 0.55, 0.02)),  # centre, half sides (T axes)
          "target_panel_neg": ((0.0, -1.05, 0.0), (0.4, 0.55, 0.02))}
SHOULDER = (0.9, 0.0, 0.0)  # arm_joint_1 at x = 0.6, arm_joint_2 0.3 further along +x
T_GRASP = 12.5              # phases.t0 + approach + tracking
T_START = 0.0


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rot(axis, angle):
    x, y, z = axis
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s, C = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def pre_rotation(p):
    # The minimal rotation taking p / |p| onto -x.
    n = math.sqrt(sum(c * c for c in p))
    u = tuple(c / n for c in p)
    axis = (0.0, -u[2], u[1])  # u x (-e_x)
    return rot(axis, math.acos(-u[0]))


def orientation_at_grasp(phi_deg):
    # R_OT = Rz(phi1) Ry(phi2) Rx(phi3) R_pre (paper eq. 7).
    p1, p2, p3 = (math.radians(a) for a in phi_deg)
    cardan = mat_mul(mat_mul(rot((0, 0, 1), p1), rot((0, 1, 0), p2)), rot((1, 0, 0), p3))
    return mat_mul(cardan, pre_rotation(GRASP_T))


def point_box_distance(q, centre, half):
    d = [max(abs(q[i] - centre[i]) - half[i], 0.0) for i in range(3)]
    return math.sqrt(sum(c * c for c in d))


def least_distance(phi_deg, spin_deg_s, panel, steps=50, corridor_points=40):
    R_g = orientation_at_grasp(phi_deg)
    centre, half = PANELS[panel]
    best = (float("inf"), None)
    for k in range(steps + 1):
        t = T_START + (T_GRASP - T_START) * k / steps
        R = mat_mul(R_g, rot((0, 0, 1), math.radians(spin_deg_s) * (t - T_GRASP)))  # body-fixed turn about z_T
        RT = transpose(R)
        g = tuple(COM[i] + apply(R, GRASP_T)[i] for i in range(3))
        for j in range(corridor_points + 1):
            s = j / corridor_points
            q_O = tuple(SHOULDER[i] + s * (g[i] - SHOULDER[i]) for i in range(3))
            q_T = apply(RT, tuple(q_O[i] - COM[i] for i in range(3)))
            d = point_box_distance(q_T, centre, half)
            if d < best[0]:
                best = (d, t)
    return best


def grid(name):
    if name == "protocol-dense":
        return [(a, b, c) for a in (30, 40, 50, 60) for b in (0, 15, 30, 45) for c in (0, 15, 30, 45)]
    return [(a, b, c) for a in (30, 45, 60) for b in (0, 22.5, 45) for c in (0, 90, 180, 270)]


def main():
    global GRASP_T
    ap = argparse.ArgumentParser()
    ap.add_argument("--spin", type=float, default=4.0)
    ap.add_argument("--grid", default="protocol-dense")
    ap.add_argument("--grasp-y", type=float, default=GRASP_T[1], help="y_T of the grasp point [m]")
    ap.add_argument("--threshold", type=float, default=0.15, help="count keys whose least distance is below this [m]")
    a = ap.parse_args()
    GRASP_T = (GRASP_T[0], a.grasp_y, GRASP_T[2])
    keys = grid(a.grid)
    print("phi1 phi2 phi3 | spin | panel_pos d [m] at t [s] | panel_neg d [m] at t [s]")
    below = {}
    for phi in keys:
        for spin in (a.spin, -a.spin):
            dp, tp = least_distance(phi, spin, "target_panel_pos")
            dn, tn = least_distance(phi, spin, "target_panel_neg")
            print(f"{phi[0]:4g} {phi[1]:4g} {phi[2]:4g} | {spin:+4g} | {dp:6.3f} at {tp:5.2f} | {dn:6.3f} at {tn:5.2f}")
            for panel, d in (("pos", dp), ("neg", dn)):
                below.setdefault((spin, panel), 0)
                below[(spin, panel)] += d < a.threshold
    print(f"\nkeys (of {len(keys)}) whose corridor comes within {a.threshold} m of a panel:")
    for (spin, panel), count in sorted(below.items()):
        print(f"  spin {spin:+g} deg/s, target_panel_{panel}: {count}")


if __name__ == "__main__":
    main()
