#!/usr/bin/env python3
"""Writes the designer's recorded sessions in examples/replays/ from examples/bear.json's stroke.

The 3D view of a 1280 x 720 window is x 0-793, y 36-694 (toolbar 36 px, status bar 26 px, 62% of the
width); with the designer's start camera (view-plane origin at the view's centre, 0.06 cm per pixel) a
stroke at pixel p is the view-plane point ((p.x - 396.5) * 0.06, -(p.y - 365) * 0.06) cm.
"""
import json, math, os, struct, zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CX, CY, CM = 396.5, 365.0, 0.06


def thumbnail(i, n=2):
    """The centre of thumbnail i of n (designer::layout_thumbnails for this window's 3D view)."""
    vx, vy, vw, vh = 0, 36, 793, 658
    margin = 10
    side = max(32, min(200, vh // 3, (vw - margin) // n - margin))
    x = vx + vw - (n - i) * (side + margin)
    return [x + side / 2, vy + margin + side / 2]


def px(x, y):
    return [round(CX + x / CM, 2), round(CY - y / CM, 2)]


def main():
    bear = json.load(open(os.path.join(ROOT, "examples", "bear.json")))["ops"][0]["stroke"]
    body = [px(x, y - 2.4) for x, y in bear]  # centred in the view
    cut = [px(-14, -6.5), px(0, -7.0), px(14, -6.5)]
    events = [
        {"stroke": body},
        {"frames": 8},
        {"screenshot": "inflating.png"},
        {"wait": "idle"},
        {"stroke": cut},    # a cut: runs; undone, redone and undone again, so the body alone stays
        {"wait": "idle"},
        {"key": "Z", "ctrl": True},
        {"key": "Z", "ctrl": True, "shift": True},
        {"wait": "idle"},
        {"key": "Z", "ctrl": True},
        {"key": "C"},
        {"frames": 2},
    ]
    write("bear-session.json", events)
    # The screenshots of docs/ops/designer.md (run from docs/images/): inflation, an orbited model, help.
    tour = [
        {"stroke": body},
        {"frames": 8},
        {"screenshot": "designer-inflating.png"},
        {"wait": "idle"},
        {"drag": [[560, 430], [620, 415], [680, 400]], "button": "right"},
        {"key": "C"},
        {"frames": 2},
        {"screenshot": "designer-model.png"},
        {"key": "F1"},
        {"frames": 2},
        {"screenshot": "designer-help.png"},
        {"key": "F1"},
        {"texture": "gingham.png", "piece": 0},
        {"frames": 2},
        {"screenshot": "designer-texture.png"},
        {"key": "P"},
        {"frames": 2},
        {"screenshot": "designer-pages.png"},
        {"dialog": "open", "folder": "../../examples"},
        {"frames": 2},
        {"screenshot": "designer-open.png"},
    ]
    write("bear-tour.json", tour)
    # The cut's screenshot (docs/ops/cut.md, run from docs/images/): the bear's bottom cut flat, turned to
    # show the sewn-in sole, with its three pieces.
    bottom = [px(-14, -6.2), px(-4, -6.35), px(5, -6.3), px(14, -6.2)]
    write("bear-cut.json", [
        {"stroke": body},
        {"wait": "idle"},
        {"stroke": bottom},
        {"frames": 6},
        {"screenshot": "designer-cut-inflating.png"},
        {"wait": "idle"},
        {"drag": [[560, 330], [600, 300], [640, 270]], "button": "right"},
        {"key": "C"},
        {"frames": 2},
        {"screenshot": "designer-cut.png"},
    ])
    # The part issue's session (tests/gui/e2e.cpp): a bear cub's body drawn without ears, both ears added as
    # thin parts, the bottom cut, the cut undone and redone; the test saves the design and checks it.
    cub = json.load(open(os.path.join(ROOT, "examples", "bear-cub.json")))["ops"]
    shift = -1.5  # centred in the view
    cub_body = [px(x, y + shift) for x, y in cub[0]["stroke"]]
    cub_ears = [[px(x, y + shift) for x, y in op["stroke"]] for op in cub if op.get("kind") == "thin"]
    cub_cut = [px(x, y + shift) for x, y in next(op for op in cub if op["op"] == "cut")["stroke"]]
    write("bear-cub-session.json", [
        {"stroke": cub_body},
        {"wait": "idle"},
        {"stroke": cub_ears[0]},
        {"wait": "idle"},
        {"click": thumbnail(1)},  # the thin suggestion
        {"wait": "idle"},
        {"stroke": cub_ears[1]},
        {"click": thumbnail(1)},  # chosen while both still inflate
        {"wait": "idle"},
        {"stroke": cub_cut},
        {"wait": "idle"},
        {"key": "Z", "ctrl": True},
        {"key": "Z", "ctrl": True, "shift": True},
        {"wait": "idle"},
        {"frames": 2},
    ])
    # The part's two suggestions (docs/ops/part.md, run from docs/images/): an arm drawn on the cub, both
    # suggestions in their thumbnails, then the fat one kept.
    cub_arm = [px(x, y + shift) for x, y in next(op for op in cub if op.get("kind") == "fat")["stroke"]]
    write("bear-cub-parts.json", [
        {"stroke": cub_body},
        {"wait": "idle"},
        {"stroke": cub_arm},
        {"wait": "idle"},
        {"frames": 3},
        {"screenshot": "designer-part-choice.png"},
        {"click": thumbnail(0)},
        {"wait": "idle"},
        {"frames": 3},
        {"screenshot": "designer-part-kept.png"},
    ])
    # A 3D pull (docs/ops/pull.md, tests/gui/e2e.cpp): the cub's body drawn, its rim grabbed just outside
    # its right side and dragged out, the model following; the pulled body, turned a little.
    right = max(cub_body, key=lambda p: p[0])
    grab = [right[0] + 5, right[1]]
    write("bear-cub-pull.json", [
        {"stroke": cub_body},
        {"wait": "idle"},
        {"stroke": [[grab[0] + 4 * k, grab[1] - 1.5 * k] for k in range(0, 13)]},
        {"wait": "idle"},
        {"frames": 2},
        {"screenshot": "designer-pull.png"},
    ])
    write_gingham(os.path.join(ROOT, "docs", "images", "gingham.png"))


def write_gingham(path, size=96, square=12):
    """A pink gingham fabric swatch (a PNG written with zlib alone), the tour's texture image."""
    rows = bytearray()
    for y in range(size):
        rows.append(0)
        for x in range(size):
            a, b = (x // square) % 2, (y // square) % 2
            shade = 255 - 70 * (a + b)
            rows += bytes([255, max(0, shade - 40), max(0, shade - 10)])

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", size, size, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)
    print("wrote", path)


def write(name, events):
    out = {"plushie-replay": 1, "window": [1280, 720], "events": events}
    path = os.path.join(ROOT, "examples", "replays", name)
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
