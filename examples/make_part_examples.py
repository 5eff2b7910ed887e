#!/usr/bin/env python3
"""Writes the shipped part examples: a bear cub (a new body stroke, without ears) with two thin ears, two
fat arms, two fat legs and its bottom cut flat (through the legs too, so it sits on its feet), and a bunny with two long thin ears, a flat bottom too. The strokes imitate a hand:
uneven spacing, a little jitter, a pen that rests.
Run from this folder: python3 make_part_examples.py"""
import json, math, random

from make_examples import catmull_rom, hand
from make_cut_examples import hand_line

def open_curve(ctrl, per_segment):
    """A Catmull-Rom curve through ctrl from its first point to its last (ends repeated as their own
    neighbours)."""
    pts = [ctrl[0]] + list(ctrl) + [ctrl[-1]]
    out = []
    for i in range(1, len(pts) - 2):
        p0, p1, p2, p3 = pts[i - 1], pts[i], pts[i + 1], pts[i + 2]
        for k in range(per_segment):
            t = k / per_segment
            t2, t3 = t * t, t * t * t
            out.append(tuple(0.5 * (2 * p1[d] + (-p0[d] + p2[d]) * t + (2 * p0[d] - 5 * p1[d] + 4 * p2[d] - p3[d]) * t2
                                    + (-p0[d] + 3 * p1[d] - 3 * p2[d] + p3[d]) * t3) for d in range(2)))
    out.append(ctrl[-1])
    return out

def hand_open(ctrl, seed, per_segment=8, jitter=0.03):
    pts = hand(open_curve(ctrl, per_segment), seed, jitter)
    # A part's stroke must start and end on the model: its ends are where the hand put them down.
    pts[0] = [round(ctrl[0][0], 3), round(ctrl[0][1], 3)]
    pts[-1] = [round(ctrl[-1][0], 3), round(ctrl[-1][1], 3)]
    return pts

def write(name, ops):
    with open(name, "w") as f:
        json.dump({"plushie": 1, "ops": ops}, f)
        f.write("\n")

# A bear cub seen from the front: a round head on a plump body, no ears in the outline.
cub_ctrl = [(0, 10.6), (3.2, 10.1), (5.4, 8.2), (5.8, 6.2), (5.0, 4.6), (7.0, 3.2), (8.2, 0.2), (8.3, -3.5),
            (7.2, -6.6), (4.6, -8.0), (0, -7.6), (-4.6, -8.0), (-7.2, -6.6), (-8.3, -3.5), (-8.2, 0.2),
            (-7.0, 3.2), (-5.0, 4.6), (-5.8, 6.2), (-5.4, 8.2), (-3.2, 10.1)]
cub_ear_left = [(-4.9, 7.6), (-6.3, 9.3), (-6.0, 11.3), (-4.4, 12.0), (-2.9, 10.9), (-2.6, 9.2)]
cub_ear_right = [(2.6, 9.2), (2.9, 10.9), (4.4, 12.0), (6.0, 11.3), (6.3, 9.3), (4.9, 7.6)]
cub_arm_right = [(6.0, 1.1), (7.6, 1.7), (9.2, 1.5), (10.6, 0.7), (11.0, -0.5), (10.2, -1.3), (8.6, -1.5), (7.2, -1.3), (6.2, -0.9)]
cub_arm_left = [(-x, y) for x, y in reversed(cub_arm_right)]
cub_leg_left = [(-5.6, -3.4), (-6.6, -4.6), (-7.0, -6.4), (-6.2, -7.9), (-4.6, -8.2), (-3.4, -7.2), (-3.2, -5.4), (-3.6, -4.2)]
cub_leg_right = [(-x, y) for x, y in reversed(cub_leg_left)]
cub_ops = [
    {"op": "create", "stroke": hand(catmull_rom(cub_ctrl, 6), 21)},
    {"op": "part", "kind": "thin", "name": "ear-1", "stroke": hand_open(cub_ear_left, 22)},
    {"op": "part", "kind": "thin", "name": "ear-2", "stroke": hand_open(cub_ear_right, 23)},
    {"op": "part", "kind": "fat", "name": "arm-1", "stroke": hand_open(cub_arm_left, 25)},
    {"op": "part", "kind": "fat", "name": "arm-2", "stroke": hand_open(cub_arm_right, 26)},
    {"op": "part", "kind": "fat", "name": "leg-1", "stroke": hand_open(cub_leg_left, 27)},
    {"op": "part", "kind": "fat", "name": "leg-2", "stroke": hand_open(cub_leg_right, 28)},
    {"op": "cut", "stroke": hand_line((-12.0, -5.9), (12.0, -5.7), 24)},
]
write("bear-cub.json", cub_ops)

# The cub with its left ear pulled larger (docs/ops/pull.md): its tip grabbed just above the seam and
# dragged up and out, the drag as the designer records it (every cursor position; the last one counts).
ear_top = max(cub_ops[1]["stroke"], key=lambda p: p[1])
drag = [[round(ear_top[0] - 0.1 * k, 3), round(ear_top[1] + 0.15 + 0.25 * k, 3)] for k in range(1, 7)]
write("bear-cub-big-ear.json", cub_ops + [
    {"op": "pull", "grab": [ear_top[0], round(ear_top[1] + 0.15, 3)], "drag": drag},
])

# A bunny: an egg-shaped body, two long ears leaning apart, a flat bottom.
bunny_ctrl = [(0, 8.2), (3.0, 7.6), (5.0, 5.4), (6.0, 2.0), (6.2, -1.8), (5.4, -5.2), (3.2, -7.4), (0, -8.0),
              (-3.2, -7.4), (-5.4, -5.2), (-6.2, -1.8), (-6.0, 2.0), (-5.0, 5.4), (-3.0, 7.6)]
bunny_ear_left = [(-2.9, 6.6), (-4.4, 9.6), (-5.6, 13.6), (-5.2, 16.4), (-3.8, 16.6), (-2.6, 14.0), (-1.9, 10.4), (-1.0, 7.4)]
bunny_ear_right = [(1.0, 7.4), (1.9, 10.4), (2.6, 14.0), (3.8, 16.6), (5.2, 16.4), (5.6, 13.6), (4.4, 9.6), (2.9, 6.6)]
write("bunny.json", [
    {"op": "create", "stroke": hand(catmull_rom(bunny_ctrl, 6), 31)},
    {"op": "part", "kind": "thin", "name": "ear-1", "stroke": hand_open(bunny_ear_left, 32)},
    {"op": "part", "kind": "thin", "name": "ear-2", "stroke": hand_open(bunny_ear_right, 33)},
    {"op": "cut", "stroke": hand_line((-10.0, -6.2), (10.0, -6.0), 34)},
])
