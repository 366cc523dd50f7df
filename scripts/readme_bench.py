#!/usr/bin/env python3
"""Writes the README's speed headline from lamina bench's own output.

Reads docs/bench/summary.md (written by `lamina bench --out docs/bench`) and
replaces the lines between the README's `<!-- bench:begin -->` and
`<!-- bench:end -->` markers with a table of its VTK-peer checks: per volume,
VTK's best accuracy and time, and lamina's time at that accuracy. Run it after
regenerating docs/bench; it writes nothing else.
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[1]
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
readme = root / "README.md"
text = readme.read_text()
begin, end = "<!-- bench:begin -->", "<!-- bench:end -->"
if begin not in text or end not in text:
    sys.exit("readme_bench: README.md lacks the bench markers")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
readme.write_text(head + begin + "\n" + "\n".join(lines) + "\n" + end + tail)
