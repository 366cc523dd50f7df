#!/usr/bin/env python3
"""Distributed rendering figures (a benchmark, not a test): per-rank samples
and balance, the voxel bytes each rank reads (its share of the brick-range
pass and its box with ghosts, separately) and its texture holds, and IceT's
composite time against image size, for lamina-mpi on 1, 2 and 4 ranks.

    /usr/bin/python3 bench/mpi_bench.py BUILD_DIR [--out FILE.md]

Each volume is first written as a .pvti of 64 uncompressed piece files with
VTK's own vtkXMLPImageDataWriter (python3-vtk9), as a simulation's parallel
writer leaves a large volume, so the bytes read are the piece files a rank's
regions overlap. On a 2-core machine the ranks share the cores, so
wall-clock time does not scale; the work per rank and the composite time are
what this measures.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
SCENES = [
    ("engine", "ct_engine_256x256x128_u8.vti", os.path.join(ROOT, "examples", "engine.json")),
    ("aneurism", "ct_aneurism_256x256x256_u8.vti", "default"),
]
PIECES = 64


def write_pvti(vti, folder):
    """The .vti as a .pvti of PIECES raw appended pieces (VTK's parallel writer)."""
    import vtk
    reader = vtk.vtkXMLImageDataReader()
    reader.SetFileName(vti)
    writer = vtk.vtkXMLPImageDataWriter()
    writer.SetInputConnection(reader.GetOutputPort())
    path = os.path.join(folder, os.path.splitext(os.path.basename(vti))[0] + ".pvti")
    writer.SetFileName(path)
    writer.SetNumberOfPieces(PIECES)
    writer.SetStartPiece(0)
    writer.SetEndPiece(PIECES - 1)
    writer.SetCompressorTypeToNone()
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.Write()
    return path


def lamina_mpi(build, ranks, volume, tf, size, extra=()):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    command = ["mpirun", "-q", "--oversubscribe", "--bind-to", "none", "-np", str(ranks),
               os.path.join(build, "lamina-mpi"), "render", volume, "--tf", tf, "--azimuth", "30",
               "--elevation", "20", "--width", str(size), "--height", str(size), "--json",
               "--out", os.path.join(build, "mpi-bench.png"), *extra]
    result = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return json.loads(result.stdout)


def mb(values):
    return "/".join(f"{v / 2**20:.1f}" for v in values)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build")
    parser.add_argument("--out")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    scratch = tempfile.mkdtemp(prefix="lamina-mpi-bench-")
    lines = ["| scene | ranks | samples per rank | max/mean | range-pass MB per rank | box + ghosts MB per rank "
             "| texture MB per rank | render ms (median rank) |", "|---|---|---|---|---|---|---|---|"]
    volumes = {}
    for name, file, tf in SCENES:
        vti = os.path.join(DATA, file)
        if not os.path.exists(vti):
            print(f"mpi_bench: {vti} is absent; skipping {name}", file=sys.stderr)
            continue
        folder = os.path.join(scratch, name)
        os.makedirs(folder)
        volumes[name] = (write_pvti(vti, folder), tf)
        pieces = sum(os.path.getsize(os.path.join(folder, f)) for f in os.listdir(folder) if f.endswith(".vti"))
        for ranks in (1, 2, 4):
            report = lamina_mpi(args.build, ranks, volumes[name][0], tf, 512, ["--count-samples"])
            per_rank = report["per_rank"]
            samples = [r["samples"] for r in per_rank]
            render = statistics.median(r["render_ms"] for r in per_rank)
            lines.append(f"| {name} ({report['volume_bytes'] / 2**20:.0f} MB, pieces {pieces / 2**20:.1f} MB) "
                         f"| {ranks} | {', '.join(f'{s / 1e6:.2f} M' for s in samples)} | "
                         f"{max(samples) / statistics.mean(samples):.3f} | {mb(r['range_bytes'] for r in per_rank)} | "
                         f"{mb(r['box_bytes'] for r in per_rank)} | {mb(r['texture_bytes'] for r in per_rank)} | "
                         f"{render:.0f} |")
    lines += ["", "| image | ranks | composite ms (median of ranks, median of runs) |", "|---|---|---|"]
    if "engine" in volumes:
        engine, tf = volumes["engine"]
        for size in (512, 1024, 2048):
            for ranks in (2, 4):
                runs = [statistics.median(r["composite_ms"] for r in
                                          lamina_mpi(args.build, ranks, engine, tf, size)["per_rank"])
                        for _ in range(args.repeats)]
                lines.append(f"| {size}^2 | {ranks} | {statistics.median(runs):.0f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
