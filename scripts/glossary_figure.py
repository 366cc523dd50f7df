#!/usr/bin/env python3
"""Draws docs/images/glossary.svg: the words of docs/glossary.md on one 2D cut
of a volume (matplotlib, Debian's python3-matplotlib). Run from anywhere."""
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Polygon, Rectangle

out = pathlib.Path(__file__).resolve().parents[1] / "docs/images/glossary.svg"
fig, ax = plt.subplots(figsize=(10, 6.2))
ax.set_aspect("equal")
ax.axis("off")

N = 32      # voxels across the volume's cut
BRICK = 8   # voxels per brick side
PAGE = 16   # voxels per page side
CELL = 4    # voxels per cell side
# The volume's box and its voxels' grid, faintly.
ax.add_patch(Rectangle((0, 0), N, N, fill=False, lw=2.0, ec="black"))
for i in range(0, N + 1):
    ax.plot([i, i], [0, N], color="0.93", lw=0.4, zorder=0)
    ax.plot([0, N], [i, i], color="0.93", lw=0.4, zorder=0)
# Bricks, and the bricks the transfer function leaves empty (not drawn).
occupied = {(1, 1), (2, 1), (1, 2), (2, 2), (3, 2), (2, 3)}
for bx in range(N // BRICK):
    for by in range(N // BRICK):
        ax.add_patch(Rectangle((bx * BRICK, by * BRICK), BRICK, BRICK, fill=(bx, by) in occupied,
                               fc="0.88", ec="0.55", lw=0.8, zorder=1))
# Pages (each a slot of the pool when resident).
for p in range(0, N + 1, PAGE):
    ax.plot([p, p], [0, N], color="tab:blue", lw=2.2, ls=(0, (6, 3)), zorder=2)
    ax.plot([0, N], [p, p], color="tab:blue", lw=2.2, ls=(0, (6, 3)), zorder=2)
# Cells inside one occupied brick.
for c in range(1, BRICK // CELL):
    ax.plot([8 + c * CELL, 8 + c * CELL], [8, 16], color="tab:green", lw=1.0, zorder=3)
    ax.plot([8, 16], [8 + c * CELL, 8 + c * CELL], color="tab:green", lw=1.0, zorder=3)
# Samples at the voxel centres of one corner, and the cell between four of them.
for i in range(5):
    ax.plot([i + 0.5] * 5, [j + 0.5 for j in range(5)], ls="none", marker="o", ms=2.2, color="tab:brown", zorder=3)
ax.add_patch(Rectangle((1.5, 1.5), 1, 1, fc="tab:brown", alpha=0.45, ec="tab:brown", lw=1.2, zorder=3))
# Boxes: leaves of the brick tree over the occupied bricks, inside one page each.
for (x, y, w, h) in [(8, 8, 8, 8), (16, 8, 8, 8), (8, 16, 8, 8), (16, 16, 8, 16), (24, 16, 8, 8)]:
    ax.add_patch(Rectangle((x + 0.3, y + 0.3), w - 0.6, h - 0.6, fill=False, ec="tab:red", lw=2.0, zorder=4))
# The lattice: view-aligned planes at k * d along the view direction n, and one slab.
n = (0.8, 0.6)
d = 2.2
for k in range(-2, 23):
    off = k * d
    # the line x n.x + y n.y = off, drawn across the box
    pts = []
    for x in (0, N):
        y = (off - x * n[0]) / n[1]
        if 0 <= y <= N:
            pts.append((x, y))
    for y in (0, N):
        x = (off - y * n[1]) / n[0]
        if 0 <= x <= N:
            pts.append((x, y))
    if len(pts) >= 2:
        (x0, y0), (x1, y1) = pts[0], pts[1]
        ax.plot([x0, x1], [y0, y1], color="tab:purple", lw=0.7, alpha=0.8, zorder=5)
def clip(polygon, inside, cross):
    """Sutherland-Hodgman: `polygon` cut to where inside(p) holds."""
    out = []
    for i, a in enumerate(polygon):
        b = polygon[(i + 1) % len(polygon)]
        if inside(a):
            out.append(a)
        if inside(a) != inside(b):
            out.append(cross(a, b))
    return out


def along(p):
    return p[0] * n[0] + p[1] * n[1]


def cut_at(level):
    def cross(a, b):
        t = (level - along(a)) / (along(b) - along(a))
        return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
    return cross


# One slab: lattice planes 9..12 inside the box (16, 8)-(24, 16).
slab_box = [(16.3, 8.3), (23.7, 8.3), (23.7, 15.7), (16.3, 15.7)]
slab_polygon = clip(slab_box, lambda p: along(p) >= 9 * d, cut_at(9 * d))
slab_polygon = clip(slab_polygon, lambda p: along(p) <= 12 * d, cut_at(12 * d))
slab = Polygon(slab_polygon, closed=True, fc="tab:purple", alpha=0.35, ec="tab:purple", zorder=5)
ax.add_patch(slab)
# A part: the volume cut between two ranks.
ax.plot([16, 16], [-1.5, N + 1.5], color="tab:orange", lw=3, zorder=6)
ax.annotate("", xy=(4, 29), xytext=(4 - 3 * n[0], 29 - 3 * n[1]),
            arrowprops=dict(arrowstyle="->", color="tab:purple", lw=1.5), zorder=7)

labels = [
    ("box: the volume's box, and a leaf of the brick tree (red), drawn as one unit", "black"),
    ("brick: 8^3 voxels with a value range; grey = drawn, white = empty for the transfer function", "0.4"),
    ("cell: the cube between 2^3 neighbouring samples (dots, bottom left), one polynomial (brown)", "tab:brown"),
    ("trim cell: 4^3 voxels inside a brick, the finer step of the trim walk (green)", "tab:green"),
    ("block: one box of a regular partition a pass steps through (a brick or a trim cell)", "0.4"),
    ("page: 64^3 voxels of a paged volume (blue); slot: the pool texture's place of a resident page", "tab:blue"),
    ("lattice: the planes at k d along the view direction n, anchored at the volume's origin (purple)", "tab:purple"),
    ("slab: a run of lattice planes one fragment composites inside one box (shaded)", "tab:purple"),
    ("run: the planes of a slab inside a box; in paging, the boxes drawn between page uploads", "black"),
    ("part: one rank's share of the volume in distributed rendering (orange cut)", "tab:orange"),
]
for i, (text, colour) in enumerate(labels):
    ax.text(N + 3, N - 1 - i * 3.4, text, fontsize=9.5, color=colour, va="top", wrap=True)
ax.set_xlim(-2, N + 3 + 38)
ax.set_ylim(-2, N + 2)
fig.savefig(out, bbox_inches="tight", metadata={"Date": None})
print(out)
