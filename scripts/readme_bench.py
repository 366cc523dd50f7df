#!/usr/bin/env python3
"""Writes the README's speed headlines from lamina bench's own output.

Replaces the lines between two pairs of README markers:
- `<!-- bench:begin -->` / `<!-- bench:end -->`: from docs/bench/summary.md
  (`lamina bench --out docs/bench`), per volume, VTK's best accuracy and time
  and lamina's time at that accuracy;
- `<!-- iso:begin -->` / `<!-- iso:end -->`: from docs/bench/isosurface.md
  (`lamina bench --iso`), per volume, lamina's extraction time against
  vtkFlyingEdges3D's and the topology defects of the peers' meshes.
Run it after regenerating docs/bench; it writes nothing else.
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[1]


def vtk_table():
    summary = (root / "docs/bench/summary.md").read_text()
    renderer = re.search(r"GL_RENDERER (.*)$", summary, re.M)
    check = re.compile(r"^- target (\w+) (\S+): .* At VTK's best accuracy \(RMSE ([\d.]+) in ([\d.]+) ms\) "
                       r"lamina takes ([\d.]+) ms: ([\d.]+)x faster", re.M)
    rows = check.findall(summary)
    if not rows:
        sys.exit("readme_bench: docs/bench/summary.md has no VTK-peer checks (run lamina bench with the peers)")
    lines = ["| volume | view | VTK's best displayed RMSE | VTK ms | lamina ms at that RMSE | lamina faster |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {d} | {v} | {e} | {vtk} | {ours} | {x}x |" for d, v, e, vtk, ours, x in rows]
    lines.append("")
    lines.append(f"From [`docs/bench/summary.md`](docs/bench/summary.md) (`lamina bench`, "
                 f"{renderer.group(1) if renderer else 'llvmpipe'}, 512x512, medians), which names the machine.")
    return lines


def iso_table():
    """One row per volume: lamina against vtkFlyingEdges3D, and what is wrong
    with each peer's mesh where lamina's has no such defect."""
    text = (root / "docs/bench/isosurface.md").read_text()
    runs, header = {}, None
    for line in text.splitlines():
        if not line.startswith("|") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
            continue
        row = dict(zip(header, cells))
        runs.setdefault((row["volume"], row["iso"]), {})[row["tool"]] = dict(
            ms=float(row["median ms"]), cpu_ms=float(row["CPU ms"]), triangles=int(row["triangles"]),
            peak=row["peak MiB"], boundary=int(row["boundary"]), nonmanifold=int(row["non-manifold"]),
            degenerate=int(row["degenerate"]))
    if not runs:
        sys.exit("readme_bench: docs/bench/isosurface.md has no result rows (run lamina bench --iso)")
    lines = ["| volume | iso | triangles | lamina ms | vtkFlyingEdges3D ms | lamina faster (wall, CPU) | "
             "peak MiB, lamina / VTK | peers' meshes where lamina's has no such defect |",
             "|---|---|---:|---:|---:|---:|---:|---|"]
    for (volume, iso), tools in runs.items():
        ours, fe = tools["lamina"], tools["vtkFlyingEdges3D"]
        defects = []
        for tool, r in tools.items():
            if tool == "lamina":
                continue
            for key, name in (("boundary", "boundary edges"), ("nonmanifold", "non-manifold edges"),
                              ("degenerate", "degenerate triangles")):
                extra = r[key] - ours[key]
                if extra > 0:
                    defects.append(f"{tool}: {extra} more {name}")
        name = volume.split("_")[1] if "_" in volume else volume
        lines.append(f"| {name} | {iso} | {ours['triangles']} | {ours['ms']:.1f} | {fe['ms']:.1f} | "
                     f"{fe['ms'] / ours['ms']:.2f}x, {fe['cpu_ms'] / ours['cpu_ms']:.2f}x | "
                     f"{ours['peak']} / {fe['peak']} | {'; '.join(defects) or 'none'} |")
    lines.append("")
    lines.append("From [`docs/bench/isosurface.md`](docs/bench/isosurface.md) (`lamina bench --iso`, extraction "
                 "with normals, medians, both tools on every core), which names the machine.")
    return lines


def replace_block(text, tag, lines):
    begin, end = f"<!-- {tag}:begin -->", f"<!-- {tag}:end -->"
    if begin not in text or end not in text:
        sys.exit(f"readme_bench: README.md lacks the {tag} markers")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + "\n".join(lines) + "\n" + end + tail


readme = root / "README.md"
text = replace_block(readme.read_text(), "bench", vtk_table())
text = replace_block(text, "iso", iso_table())
readme.write_text(text)
