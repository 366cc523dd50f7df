#!/usr/bin/python3
"""Isosurfaces of a volume larger than the budget allows to decode: a 1024^3
u8 volume (a rippled ball, generated in a temporary folder and removed) as a
raw NRRD (read mapped) and as OME-Zarr (`lamina convert`, read from its
chunks a stage at a time), each extracted by `lamina mesh --memory MB --json`
in its own process, runs alternated: median extract_ms, triangles, vertices
and the peak resident memory (/usr/bin/time's maximum resident set size), and
whether the two meshes are the same bytes (one PLY of each, compared). The
OME-Zarr decoded whole (no --memory) is the in-memory path's row.

usage: paged_isosurface.py LAMINA_EXE [--size N] [--iso V] [--memory MB] [--runs N]
       [--tmp DIR] [--out FILE.md]
"""
import argparse
import filecmp
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

import numpy as np


def write_rippled_ball(path, n):
    """A ball of radius 0.9 (in half the volume's side) with ripples, 128 on
    its surface, written plane by plane into a raw NRRD."""
    header = (f"NRRD0004\ntype: uint8\ndimension: 3\nsizes: {n} {n} {n}\n"
              "spacings: 1 1 1\nencoding: raw\n\n").encode()
    with open(path, "wb") as f:
        f.write(header)
    data = np.memmap(path, dtype=np.uint8, mode="r+", offset=len(header), shape=(n, n, n))
    c = n / 2.0
    y, x = np.meshgrid((np.arange(n) - c) / c, (np.arange(n) - c) / c, indexing="ij")
    for k in range(n):
        z = (k - c) / c
        r = np.sqrt(x * x + y * y + z * z)
        f = 0.9 - r + 0.04 * np.sin(9 * x) * np.cos(7 * y) * np.sin(5 * z + 1)
        data[k] = np.clip(128 + 600 * f, 0, 255).astype(np.uint8)
    data.flush()
    del data


def run_mesh(lamina, volume, iso, memory, out=None):
    command = ["/usr/bin/time", "-v", lamina, "mesh", volume, "--iso", str(iso), "--json", "--no-checks"]
    if memory:
        command += ["--memory", str(memory)]
    if out:
        command += ["--out", out]
    p = subprocess.run(command, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(command)} failed:\n{p.stdout}{p.stderr}")
    line = json.loads(p.stdout.strip().splitlines()[-1])
    line["peak_rss_mb"] = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) / 1024
    # The process's wall time, reading included: a volume decoded whole pays its decoding before extract_ms.
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", p.stderr).group(1)
    line["wall_s"] = sum(float(part) * 60 ** i for i, part in enumerate(reversed(wall.split(":"))))
    return line


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lamina")
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--iso", type=float, default=128)
    ap.add_argument("--memory", type=int, default=2048)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--tmp", default=tempfile.gettempdir())
    ap.add_argument("--out")
    a = ap.parse_args()
    lamina = os.path.abspath(a.lamina)
    folder = tempfile.mkdtemp(prefix="lamina-paged-", dir=a.tmp)
    try:
        nrrd = os.path.join(folder, "ball.nrrd")
        zarr = os.path.join(folder, "ball.zarr")
        write_rippled_ball(nrrd, a.size)
        subprocess.run([lamina, "convert", nrrd, zarr, "--memory", str(a.memory), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        cases = [("raw NRRD, mapped", nrrd, a.memory), ("OME-Zarr, from its chunks", zarr, a.memory),
                 ("OME-Zarr, decoded whole (no --memory)", zarr, 0)]
        results = {name: [] for name, _, _ in cases}
        for _ in range(a.runs):
            for name, volume, memory in cases:
                line = run_mesh(lamina, volume, a.iso, memory)
                results[name].append(line)
                print(json.dumps({"case": name, **line}), flush=True)
        # The meshes themselves, once: the mapped file's and the chunks' PLY files compared byte for byte.
        plys = [os.path.join(folder, f"{i}.ply") for i in range(2)]
        run_mesh(lamina, nrrd, a.iso, a.memory, plys[0])
        run_mesh(lamina, zarr, a.iso, a.memory, plys[1])
        same = filecmp.cmp(plys[0], plys[1], shallow=False)
        rows = [f"{a.size}^3 u8 rippled ball ({a.size ** 3 / 2 ** 20:.0f} MiB of samples) at {a.iso:g}, "
                f"`lamina mesh --iso {a.iso:g} --json --no-checks`, median of {a.runs} alternated runs; "
                f"the PLY files of the first two rows are {'the same bytes' if same else 'DIFFERENT'}.", "",
                "| volume | --memory | samples | extract_ms | wall (s) | triangles | vertices | peak RSS (MB) |",
                "|---|---|---|---|---|---|---|---|"]
        for name, _, memory in cases:
            r = results[name]
            rows.append(f"| {name} | {memory or '-'} | {r[0]['samples']} | {statistics.median(x['extract_ms'] for x in r):.0f} | "
                        f"{statistics.median(x['wall_s'] for x in r):.1f} | "
                        f"{r[0]['triangles']} | {r[0]['vertices']} | "
                        f"{statistics.median(x['peak_rss_mb'] for x in r):.0f} |")
        table = "\n".join(rows) + "\n"
        print(table)
        if a.out:
            with open(a.out, "w") as f:
                f.write(table)
        return 0 if same else 1
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
