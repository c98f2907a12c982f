#!/usr/bin/python3
"""PNG plots of a grasp_bench run: success per condition for both controllers, with Wilson 95 %
intervals. Standard library only (a tiny PNG writer and a 5x7 bitmap font), so that no plotting
package is needed.

    /usr/bin/python3 scripts/plot_results.py DIR

reads DIR/trials.csv and writes DIR/success_by_condition.png (all objects pooled) and
DIR/success_by_condition_<object>.png (one per object), and DIR/success_by_magnitude.png:
success against the error's magnitude (the paper's conditions grouped by their per-axis
magnitude, Monte Carlo trials mc_rDEG_tFRAC_K binned by 5 deg and 0.1). grasp_bench --out DIR
calls it.
"""
import csv
import math
import os
import re
import struct
import sys
import zlib

Z95 = 1.959963984540054
COLORS = {"robust": (31, 119, 180), "naive": (255, 127, 14)}
OTHER = (120, 120, 120)

# 5x7 glyphs, one string of 7 rows of 5 bits each ('#' = ink).
_F = {
    "A": ".###.#...##...#######...##...##...#", "B": "####.#...#####.#...##...##...#####.",
    "C": ".###.#...##....#....#....#...#.###.", "D": "####.#...##...##...##...##...#####.",
    "E": "######....####.#....#....#....#####", "F": "######....####.#....#....#....#....",
    "G": ".###.#....#....#.####...##...#.####", "H": "#...##...#######...##...##...##...#",
    "I": ".###...#....#....#....#....#...###.", "J": "..###...#....#....#....#.#..#..##..",
    "K": "#...##..#.#.#..##...#.#..#..#.#...#", "L": "#....#....#....#....#....#....#####",
    "M": "#...###.###.#.##...##...##...##...#", "N": "#...###..##.#.##..###...##...##...#",
    "O": ".###.#...##...##...##...##...#.###.", "P": "####.#...##...#####.#....#....#....",
    "Q": ".###.#...##...##...##.#.##..#..##.#", "R": "####.#...##...#####.#.#..#..#.#...#",
    "S": ".####.....#.....###.....#.....####.", "T": "#####..#....#....#....#....#....#..",
    "U": "#...##...##...##...##...##...#.###.", "V": "#...##...##...##...##...#.#.#...#..",
    "W": "#...##...##...##.#.##.#.##.#..#.#..", "X": "#...##...#.#.#...#...#.#.#...##...#",
    "Y": "#...##...#.#.#...#....#....#....#..", "Z": "#####....#...#...#...#...#....#####",
    "0": ".###.#...##..###.#.###..##...#.###.", "1": "..#...##....#....#....#....#...###.",
    "2": ".###.#...#....#...#...#...#...#####", "3": ".###.#...#....#..##.....##...#.###.",
    "4": "...#...##..#.#.#..#.#####...#....#.", "5": "######....####.....#....##...#.###.",
    "6": "..##..#...#....####.#...##...#.###.", "7": "#####....#...#...#...#....#....#...",
    "8": ".###.#...##...#.###.#...##...#.###.", "9": ".###.#...##...#.####....#...#..##..",
    "_": "..............................#####", "%": "##...##..#...#...#...#...#..##...##",
    "/": "....#....#...#...#...#...#....#....", ".": ".........................##...##...",
    "-": "...............###...............", ":": ".....##...##.........##...##.......",
    "(": "...#...#...#....#....#.....#.....#.", ")": ".#.....#.....#....#....#...#...#...",
    ",": "....................##...##....#...", " ": "." * 35,
    "[": ".###..#....#....#....#....#....###.", "]": ".###....#....#....#....#....#..###.",
    "+": ".......#....#..#####..#....#.......", "=": "..........#####.....#####..........",
    "?": ".###.#...#....#...#...#.........#..",
}
_F["-"] = "...............#####..............."


class Image:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray(b"\xff" * (w * h * 3))

    def rect(self, x0, y0, x1, y1, c):
        x0, x1 = sorted((int(round(x0)), int(round(x1))))
        y0, y1 = sorted((int(round(y0)), int(round(y1))))
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, self.w - 1), min(y1, self.h - 1)
        row = bytes(c) * (x1 - x0 + 1)
        for y in range(y0, y1 + 1):
            i = (y * self.w + x0) * 3
            self.px[i:i + len(row)] = row

    def text(self, x, y, s, c=(0, 0, 0), scale=2, vertical=False):
        """Draws s with its top-left at (x, y); vertical = rotated 90 deg, reading bottom-up
        from (x, y) as the bottom-left corner."""
        for k, ch in enumerate(s.upper()):
            g = _F.get(ch, _F["?"])
            for r in range(7):
                for col in range(5):
                    if g[r * 5 + col] != "#":
                        continue
                    if vertical:
                        px = x + r * scale
                        py = y - (k * 6 + col) * scale
                        self.rect(px, py - scale + 1, px + scale - 1, py, c)
                    else:
                        px = x + (k * 6 + col) * scale
                        py = y + r * scale
                        self.rect(px, py, px + scale - 1, py + scale - 1, c)

    def png(self, path):
        raw = b"".join(b"\x00" + bytes(self.px[y * self.w * 3:(y + 1) * self.w * 3])
                       for y in range(self.h))

        def chunk(t, d):
            return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)

        data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", self.w, self.h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
        with open(path, "wb") as f:
            f.write(data)


def wilson(n, total, z=Z95):
    if total == 0:
        return 0.0, 1.0
    p = n / total
    d = 1 + z * z / total
    c = (p + z * z / (2 * total)) / d
    h = z / d * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total))
    return max(0.0, c - h), min(1.0, c + h)


def plot(cells, conditions, controllers, title, path):
    """cells[(condition, controller)] = (successes, trials)."""
    left, right, top, bottom = 70, 20, 50, 150
    group_w = 16 * max(2, len(controllers)) + 12
    w = left + right + group_w * len(conditions)
    h = top + bottom + 300
    img = Image(max(w, 420, left + 12 * len(title) + 20), h)
    y_of = lambda p: top + (1 - p) * 300
    for p in (0, 0.25, 0.5, 0.75, 1.0):
        img.rect(left, y_of(p), img.w - right, y_of(p), (220, 220, 220))
        img.text(left - 50, y_of(p) - 7, "%d%%" % round(100 * p))
    img.rect(left, top, left, top + 300, (0, 0, 0))
    img.rect(left, top + 300, img.w - right, top + 300, (0, 0, 0))
    for i, cond in enumerate(conditions):
        gx = left + 6 + i * group_w
        for j, ctl in enumerate(controllers):
            n, total = cells.get((cond, ctl), (0, 0))
            if total == 0:
                continue
            x0 = gx + j * 16
            color = COLORS.get(ctl, OTHER)
            img.rect(x0, y_of(n / total), x0 + 13, y_of(0), color)
            lo, hi = wilson(n, total)
            xm = x0 + 6
            img.rect(xm, y_of(hi), xm + 1, y_of(lo), (0, 0, 0))
            img.rect(xm - 3, y_of(hi), xm + 4, y_of(hi) + 1, (0, 0, 0))
            img.rect(xm - 3, y_of(lo), xm + 4, y_of(lo) + 1, (0, 0, 0))
        img.text(gx + group_w // 2 - 9, top + 300 + 8 + 6 * 2 * len(cond), cond, vertical=True)
    img.text(left, 10, title)
    lx = img.w - right - 10
    for ctl in reversed(controllers):
        label = "%s" % ctl
        lx -= 12 * len(label) + 30
        img.rect(lx, 32, lx + 14, 44, COLORS.get(ctl, OTHER))
        img.text(lx + 20, 31, label)
    img.png(path)


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        sys.stderr.write(__doc__)
        return 2
    out = argv[1]
    with open(os.path.join(out, "trials.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    conditions, objects, controllers = [], [], []
    for r in rows:  # trials.csv is in canonical order already
        for v, lst in ((r["condition"], conditions), (r["object"], objects), (r["controller"], controllers)):
            if v not in lst:
                lst.append(v)
    controllers.sort(key=lambda c: {"robust": 0, "naive": 1}.get(c, 2))

    def tally(pred):
        cells = {}
        for r in rows:
            if pred(r):
                k = (r["condition"], r["controller"])
                n, t = cells.get(k, (0, 0))
                cells[k] = (n + (r["success"] == "1"), t + 1)
        return cells

    written = []
    p = os.path.join(out, "success_by_condition.png")
    plot(tally(lambda r: True), conditions, controllers,
         "SUCCESS PER CONDITION, ALL OBJECTS (WILSON 95%)", p)
    written.append(p)
    for o in objects:
        p = os.path.join(out, "success_by_condition_%s.png" % o)
        plot(tally(lambda r, o=o: r["object"] == o), conditions, controllers,
             "SUCCESS PER CONDITION, %s (WILSON 95%%)" % o, p)
        written.append(p)
    # Success against error magnitude: a label per magnitude group, in increasing order.
    def magnitude(cond):
        m = re.match(r"mc_r([0-9.]+)_t([0-9.]+)_\d+$", cond)
        if m:
            rot, trans = float(m.group(1)), float(m.group(2))
            # The larger of the two, each relative to its bench maximum (20 deg, 0.4).
            if rot / 20.0 >= trans / 0.4:
                b = int(rot // 5)
                return (1, b, "ROT %d-%d" % (5 * b, 5 * b + 5))
            b = int(trans // 0.1)
            return (2, b, "TRANS %.1f-%.1f" % (0.1 * b, 0.1 * b + 0.1))
        m = re.match(r"rot(\d+)_", cond)
        if m:
            return (1, int(m.group(1)) // 5, "ROT %s" % m.group(1))
        m = re.match(r"trans(\d+)_", cond)
        if m:
            return (2, int(m.group(1)) // 10, "TRANS %.1f" % (int(m.group(1)) / 100.0))
        if cond == "optimal":
            return (0, 0, "OPTIMAL")
        return None

    groups = {}
    for r in rows:
        g = magnitude(r["condition"])
        if g is None:
            continue
        k = (g[2], r["controller"])
        n, t = groups.get(k, (0, 0))
        groups[k] = (n + (r["success"] == "1"), t + 1)
        groups.setdefault(("__order__", g[2]), g)
    labels = sorted({g[2]: g for (lab, _), g in groups.items() if lab == "__order__"}.values())
    cells = {k: v for k, v in groups.items() if k[0] != "__order__"}
    if labels:
        p = os.path.join(out, "success_by_magnitude.png")
        plot(cells, [g[2] for g in labels], controllers,
             "SUCCESS AGAINST ERROR MAGNITUDE (WILSON 95%)", p)
        written.append(p)
    print("wrote " + ", ".join(written))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
