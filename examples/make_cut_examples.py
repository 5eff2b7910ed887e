#!/usr/bin/env python3
"""Writes the shipped cut examples from the create examples: the bear with its bottom cut flat so that
it sits, and the fish with a flat belly cut in a side view. The cut strokes imitate a hand: uneven
spacing, a wandering line, ends that run on past the model.
Run from this folder, after make_examples.py: python3 make_cut_examples.py"""
import json, math, random

def hand_line(a, b, seed, wander=0.05):
    rnd = random.Random(seed)
    out, t = [], -0.03
    phase = rnd.uniform(0, 6.28)
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy)
    nx, ny = -dy / length, dx / length
    while t <= 1.03:
        w = wander * math.sin(3 * t + phase) + rnd.gauss(0, wander * 0.3)
        out.append([round(a[0] + t * dx + w * nx, 3), round(a[1] + t * dy + w * ny, 3)])
        t += rnd.uniform(0.005, 0.025)
    return out

def with_cut(source, target, stroke, view=None):
    design = json.load(open(source))
    op = {"op": "cut", "stroke": stroke}
    if view:
        op["view"] = view
    design["ops"].append(op)
    with open(target, "w") as f:
        json.dump(design, f)
        f.write("\n")

# The bear sits: everything below y = -5.5 is cut off (drawn left to right: the right of it is below).
with_cut("bear.json", "bear-sits.json", hand_line((-12.0, -5.6), (12.0, -5.4), 11))
# The fish's belly, flat, cut in a side view (yaw 90: the view's x is the world's -z).
with_cut("fish.json", "fish-flat-belly.json", hand_line((-9.0, -3.2), (9.0, -3.0), 12), {"yaw": 90, "pitch": 0})
