#!/usr/bin/python3
"""Isosurface extraction: lamina against vtkFlyingEdges3D, vtkMarchingCubes and
scikit-image's marching_cubes on the same volumes and isovalues, all with
normals, in one run: median time of several alternated runs, triangles, peak
resident memory (each extraction in its own process), and the topology checks
(boundary and non-manifold edges, degenerate triangles, components, Euler
characteristic) of every tool's mesh.

usage: isosurface_peers.py LAMINA_EXE [--runs N] [--quick] [--out FILE.md]
(what `lamina bench --iso` runs). Prints one JSON line per (volume, tool),
then the table, which --out also writes.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = [  # (volume, isovalue)
    ("data/ct_engine_256x256x128_u8.vti", 100),
    ("data/ct_aneurism_256x256x256_u8.vti", 60),
    ("data/sim_heptane_302x302x302_u8.nii.gz", 60),
    ("phantom:marschner-lobb@512", 0.5),
]
TOOLS = ["lamina", "vtkFlyingEdges3D", "vtkMarchingCubes", "skimage"]

# The topology checks of a mesh (numpy arrays), the same for every tool:
# edges used by one triangle (boundary), by more than two (non-manifold),
# triangles with a repeated vertex, connected components of the used
# vertices, and V - E + F over the used vertices.
TOPOLOGY = r'''
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
def topology(tris, npts):
    tris = np.asarray(tris, dtype=np.int64)
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    key = e[:, 0] * (npts + 1) + e[:, 1]
    unique, counts = np.unique(key, return_counts=True)
    used = np.unique(tris)
    graph = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(npts, npts))
    _, labels = connected_components(graph, directed=False)
    degenerate = (tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])
    return {"boundary_edges": int((counts == 1).sum()), "nonmanifold_edges": int((counts > 2).sum()),
            "degenerate_triangles": int(degenerate.sum()), "components": int(len(np.unique(labels[used]))),
            "euler_characteristic": int(len(used) - len(unique) + len(tris))}
'''

# One peer extraction in a child process: prints {"ms", "triangles", "vertices", topology..., "peak_kib"}.
PEER = TOPOLOGY + r'''
import json, resource, sys, time
import vtk
from vtk.util.numpy_support import vtk_to_numpy
tool, path, iso, check = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4] == "1"
if path.endswith(".vti"):
    r = vtk.vtkXMLImageDataReader()
else:
    r = vtk.vtkNIFTIImageReader()
r.SetFileName(path); r.Update()
image = r.GetOutput()
if tool == "skimage":
    from skimage import measure
    dims = image.GetDimensions()
    a = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(dims[2], dims[1], dims[0])
    t0, c0 = time.perf_counter(), time.process_time()
    verts, faces, normals, _ = measure.marching_cubes(a, iso, spacing=image.GetSpacing()[::-1])
    ms, cpu_ms = (time.perf_counter() - t0) * 1000, (time.process_time() - c0) * 1000
    out = {"ms": ms, "cpu_ms": cpu_ms, "triangles": len(faces), "vertices": len(verts)}
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if check: out.update(topology(faces, len(verts)))
else:
    f = vtk.vtkFlyingEdges3D() if tool == "vtkFlyingEdges3D" else vtk.vtkMarchingCubes()
    f.SetInputData(image); f.SetValue(0, iso); f.ComputeNormalsOn(); f.ComputeGradientsOff(); f.ComputeScalarsOff()
    t0, c0 = time.perf_counter(), time.process_time(); f.Update()
    ms, cpu_ms = (time.perf_counter() - t0) * 1000, (time.process_time() - c0) * 1000
    poly = f.GetOutput()
    out = {"ms": ms, "cpu_ms": cpu_ms, "triangles": poly.GetNumberOfPolys(), "vertices": poly.GetNumberOfPoints()}
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if check:
        tris = vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        out.update(topology(tris, poly.GetNumberOfPoints()))
out["peak_kib"] = peak
print(json.dumps(out))
'''

# A Marschner-Lobb volume as an uncompressed .vti: the formula of lamina's
# phantom (point samples at cell centres of [-1, 1]^3, alpha 0.25, f_M 6).
MAKE_ML = r'''
import sys, numpy as np, vtk
from vtk.util.numpy_support import numpy_to_vtk
path, n = sys.argv[1], int(sys.argv[2])
c = ((np.arange(n) + 0.5) / n * 2 - 1).astype(np.float32)
img = vtk.vtkImageData(); img.SetDimensions(n, n, n); img.SetSpacing(2 / n, 2 / n, 2 / n)
rho = np.empty((n, n, n), np.float32)
y, x = np.meshgrid(c, c, indexing="ij")
ring = 0.25 * (1 + np.cos(2 * np.pi * 6 * np.cos(np.pi * np.sqrt(x * x + y * y) / 2)))
for k in range(n):
    rho[k] = (1 - np.sin(np.pi * c[k] / 2) + ring) / (2 * 1.25)
arr = numpy_to_vtk(rho.ravel(), deep=True); arr.SetName("density")
img.GetPointData().SetScalars(arr)
w = vtk.vtkXMLImageDataWriter(); w.SetFileName(path); w.SetInputData(img); w.SetCompressorTypeToNone(); w.Write()
'''


def run_lamina(lamina, path, iso, check):
    args = [lamina, "mesh", path, "--iso", str(iso), "--json"] + ([] if check else ["--no-checks"])
    result = subprocess.run(["/usr/bin/time", "-f", "%M", *args], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"isosurface_peers: lamina mesh {path} failed: {result.stderr.strip()}")
    line = json.loads(result.stdout)
    line["ms"] = line["extract_ms"]
    line["cpu_ms"] = line["extract_cpu_ms"]
    line["peak_kib"] = int(result.stderr.strip().splitlines()[-1])
    return line


def run_peer(tool, path, iso, check):
    result = subprocess.run(["/usr/bin/python3", "-c", PEER, tool, path, str(iso), "1" if check else "0"],
                            capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"isosurface_peers: {tool} on {path} failed: {result.stderr.strip().splitlines()[-1:]}")
    return json.loads(result.stdout)


def table(rows, runs, machine):
    lines = [
        "# Isosurface extraction: lamina and its peers",
        "",
        "Generated by `lamina bench --iso` (benchmarks/isosurface_peers.py); do not edit.",
        f"Each time is the median of {runs} runs, alternated between the tools, of the extraction alone",
        "(with normals; reading and writing excluded), each run in its own process: the wall time, and",
        "the CPU time of all the process's threads, which a machine loaded by other work does not",
        "inflate (on an idle machine the wall time of a tool that keeps every core busy is its CPU",
        "time over the cores). Peak memory is the",
        "process's peak resident set (reading included; the largest over the runs without the",
        "topology checks). lamina and vtkFlyingEdges3D use every core;",
        "vtkMarchingCubes and scikit-image one. Topology: edges of one triangle (boundary), of more",
        "than two (non-manifold), triangles with a repeated vertex (degenerate), connected components",
        "and Euler characteristic of each mesh. The isosurfaces are closed except where they leave",
        "the volume, so boundary edges there are expected; lamina's topology is that of the trilinear",
        "interpolant (docs/isosurfaces.md).",
        "",
        f"Machine: {machine}.",
        "",
        "| volume | iso | tool | median ms | speed vs vtkFlyingEdges3D | CPU ms | CPU vs vtkFlyingEdges3D | "
        "triangles | peak MiB | boundary | non-manifold | degenerate | components | Euler |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in rows:
        fe = next(r for r in rows if r["volume"] == row["volume"] and r["tool"] == "vtkFlyingEdges3D")
        lines.append(f"| {row['volume']} | {row['iso']} | {row['tool']} | {row['ms']:.1f} | "
                     f"{fe['ms'] / row['ms']:.2f}x | {row['cpu_ms']:.1f} | {fe['cpu_ms'] / row['cpu_ms']:.2f}x | "
                     f"{row['triangles']} | {row['peak_mib']:.0f} | "
                     f"{row['boundary_edges']} | {row['nonmanifold_edges']} | {row['degenerate_triangles']} | "
                     f"{row['components']} | {row['euler_characteristic']} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("lamina")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="engine, aneurism and heptane only (no 512^3 phantom)")
    parser.add_argument("--out", help="also write the table (Markdown) to this file")
    args = parser.parse_args()
    if args.runs < 1:
        sys.exit("isosurface_peers: --runs must be >= 1")
    machine = f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, Python {platform.python_version()}"
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for volume, iso in CASES[:3] if args.quick else CASES:
            path = os.path.join(ROOT, volume)
            if volume.startswith("phantom:"):
                # The peers read files: the phantom is written as a .vti, which every tool reads.
                name, size = volume[8:].split("@")
                path = os.path.join(scratch, f"{name}_{size}.vti")
                subprocess.run(["/usr/bin/python3", "-c", MAKE_ML, path, size], check=True)
            samples = {t: [] for t in TOOLS}
            for run in range(args.runs):  # alternated, so load drifts hit every tool alike
                for t in TOOLS:
                    check = run == 0  # the topology checks once; the other runs measure time and memory alone
                    samples[t].append(run_lamina(args.lamina, path, iso, check) if t == "lamina" else
                                      run_peer(t, path, iso, check))
            for t in TOOLS:
                checked = samples[t][0]
                timed = samples[t][1:] or samples[t]
                row = {"volume": os.path.basename(volume), "iso": iso, "tool": t,
                       "ms": statistics.median(s["ms"] for s in samples[t]),
                       "cpu_ms": statistics.median(s["cpu_ms"] for s in samples[t]),
                       "peak_mib": max(s["peak_kib"] for s in timed) / 1024}
                for k in ("triangles", "vertices", "boundary_edges", "nonmanifold_edges", "degenerate_triangles",
                          "components", "euler_characteristic"):
                    row[k] = checked.get(k)
                print(json.dumps(row), flush=True)
                rows.append(row)
            if volume.startswith("phantom:"):
                os.remove(path)
    text = table(rows, args.runs, machine)
    print()
    print(text, end="")
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
