#!/usr/bin/python3
"""Isosurface extraction: lamina against vtkFlyingEdges3D, vtkMarchingCubes and
scikit-image's marching_cubes on the same volumes and isovalues, all with
normals, in one run: median time of several alternated runs, triangles, peak
resident memory (each extraction in its own process), and the topology checks
(boundary and non-manifold edges, components) of every mesh.

usage: isosurface_peers.py LAMINA_EXE [--runs N] [--quick]
Prints one JSON line per (volume, isovalue, tool) and a table of ratios.
"""
import argparse
import json
import os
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

# One extraction in a child process: prints {"ms", "triangles", "vertices", topology..., "peak_kib"}.
PEER = r'''
import json, resource, sys, time
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy, numpy_to_vtk
tool, path, iso = sys.argv[1], sys.argv[2], float(sys.argv[3])
if path.endswith(".vti"):
    r = vtk.vtkXMLImageDataReader()
else:
    r = vtk.vtkNIFTIImageReader()
r.SetFileName(path); r.Update()
image = r.GetOutput()
def topology(tris, npts):
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    key = e[:, 0].astype(np.int64) * (npts + 1) + e[:, 1]
    _, counts = np.unique(key, return_counts=True)
    return {"boundary_edges": int((counts == 1).sum()), "nonmanifold_edges": int((counts > 2).sum()),
            "degenerate_triangles": int(((tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])).sum())}
if tool == "skimage":
    from skimage import measure
    dims = image.GetDimensions()
    a = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(dims[2], dims[1], dims[0])
    t0 = time.perf_counter()
    verts, faces, normals, _ = measure.marching_cubes(a, iso, spacing=image.GetSpacing()[::-1])
    ms = (time.perf_counter() - t0) * 1000
    out = {"ms": ms, "triangles": len(faces), "vertices": len(verts)}
    out.update(topology(faces, len(verts)))
else:
    f = vtk.vtkFlyingEdges3D() if tool == "vtkFlyingEdges3D" else vtk.vtkMarchingCubes()
    f.SetInputData(image); f.SetValue(0, iso); f.ComputeNormalsOn(); f.ComputeGradientsOff(); f.ComputeScalarsOff()
    t0 = time.perf_counter(); f.Update(); ms = (time.perf_counter() - t0) * 1000
    poly = f.GetOutput()
    tris = vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    out = {"ms": ms, "triangles": len(tris), "vertices": poly.GetNumberOfPoints()}
    out.update(topology(tris, poly.GetNumberOfPoints()))
out["peak_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps(out))
'''


def run_lamina(lamina, path, iso):
    args = [lamina, "mesh", path, "--iso", str(iso), "--json"]
    result = subprocess.run(["/usr/bin/time", "-f", "%M", *args], capture_output=True, text=True, check=True)
    line = json.loads(result.stdout)
    line["ms"] = line["extract_ms"]
    line["peak_kib"] = int(result.stderr.strip().splitlines()[-1])
    return line


def run_peer(tool, path, iso):
    result = subprocess.run(["/usr/bin/python3", "-c", PEER, tool, path, str(iso)], capture_output=True, text=True,
                            check=True)
    return json.loads(result.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("lamina")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="engine and heptane only")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        rows = []
        for volume, iso in CASES[:3] if args.quick else CASES:
            path = os.path.join(ROOT, volume)
            if volume.startswith("phantom:"):
                # The peers read files: the phantom is written as a .vti, which every tool reads.
                name, size = volume[8:].split("@")
                path = os.path.join(scratch, f"{name}_{size}.vti")
                subprocess.run(["/usr/bin/python3", "-c", MAKE_ML, path, size], check=True)
            tools = ["lamina", "vtkFlyingEdges3D", "vtkMarchingCubes", "skimage"]
            samples = {t: [] for t in tools}
            for _ in range(args.runs):  # alternated, so load drifts hit every tool alike
                for t in tools:
                    samples[t].append(run_lamina(args.lamina, path, iso) if t == "lamina" else run_peer(t, path, iso))
            for t in tools:
                last = samples[t][-1]
                row = {"volume": os.path.basename(volume), "iso": iso, "tool": t,
                       "ms": statistics.median(s["ms"] for s in samples[t]),
                       "peak_mib": max(s["peak_kib"] for s in samples[t]) / 1024}
                for k in ("triangles", "vertices", "boundary_edges", "nonmanifold_edges", "degenerate_triangles"):
                    row[k] = last.get(k)
                print(json.dumps(row))
                rows.append(row)
        print("\n| volume | iso | tool | median ms | triangles | peak MiB | boundary | non-manifold | degenerate | lamina speed-up |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for row in rows:
            base = next(r for r in rows if r["volume"] == row["volume"] and r["tool"] == "lamina")
            print(f"| {row['volume']} | {row['iso']} | {row['tool']} | {row['ms']:.1f} | {row['triangles']} | "
                  f"{row['peak_mib']:.0f} | {row['boundary_edges']} | {row['nonmanifold_edges']} | "
                  f"{row['degenerate_triangles']} | {row['ms'] / base['ms']:.2f}x |")


# A Marschner-Lobb volume as a .vti (the same formula as lamina's phantom, point samples on [-1, 1]^3).
MAKE_ML = r'''
import sys, numpy as np, vtk
from vtk.util.numpy_support import numpy_to_vtk
path, n = sys.argv[1], int(sys.argv[2])
c = (np.arange(n) + 0.5) / n * 2 - 1
z, y, x = np.meshgrid(c, c, c, indexing="ij")
r = np.sqrt(x * x + y * y)
rho = (1 - np.sin(np.pi * z / 2) + 0.25 * (1 + np.cos(2 * np.pi * 6 * np.cos(np.pi * r / 2)))) / (2 * 1.25)
img = vtk.vtkImageData(); img.SetDimensions(n, n, n); img.SetSpacing(2 / n, 2 / n, 2 / n)
arr = numpy_to_vtk(rho.astype(np.float32).ravel(), deep=True); arr.SetName("density")
img.GetPointData().SetScalars(arr)
w = vtk.vtkXMLImageDataWriter(); w.SetFileName(path); w.SetInputData(img); w.SetCompressorTypeToNone(); w.Write()
'''

if __name__ == "__main__":
    main()
