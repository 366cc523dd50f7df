#!/usr/bin/python3
"""`lamina mesh` end to end: every output format read back by VTK's own readers
keeps the counts and the topology that --json reports; bad input is one line
naming the file and exit 1.

usage: mesh_files_test.py LAMINA_EXE   (exit 77: python3-vtk9 is absent)
"""
import json
import os
import subprocess
import sys
import tempfile

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:
    print("python3-vtk9 is absent; skipping")
    sys.exit(77)

LAMINA = sys.argv[1]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
VOLUME = os.path.join(ROOT, "data", "ct_tooth_103x94x161_u8.nrrd")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run(*args):
    return subprocess.run([LAMINA, "mesh", *args], capture_output=True, text=True, timeout=300)


def polydata_of(path):
    ext = os.path.splitext(path)[1]
    if ext == ".glb":
        reader = vtk.vtkGLTFReader()
        reader.SetFileName(path)
        reader.Update()
        blocks = reader.GetOutput()
        append = vtk.vtkAppendPolyData()
        it = blocks.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            append.AddInputData(it.GetCurrentDataObject())
            it.GoToNextItem()
        append.Update()
        return append.GetOutput()
    reader = {".ply": vtk.vtkPLYReader, ".stl": vtk.vtkSTLReader, ".obj": vtk.vtkOBJReader}[ext]()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def topology(poly):
    """Points, triangles, components, boundary and non-manifold edges, as VTK counts them."""
    # Points at the same position are one vertex (STL stores none shared).
    clean = vtk.vtkCleanPolyData()
    clean.SetInputData(poly)
    clean.SetTolerance(0.0)
    clean.Update()
    merged = clean.GetOutput()
    edges = {}
    cells = vtk_to_numpy(merged.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    for a, b, c in cells:
        for p, q in ((a, b), (b, c), (c, a)):
            key = (min(p, q), max(p, q))
            edges[key] = edges.get(key, 0) + 1
    connectivity = vtk.vtkPolyDataConnectivityFilter()
    connectivity.SetInputData(merged)
    connectivity.SetExtractionModeToAllRegions()
    connectivity.Update()
    return {
        "vertices": merged.GetNumberOfPoints(),
        "triangles": len(cells),
        "components": connectivity.GetNumberOfExtractedRegions(),
        "boundary_edges": sum(1 for n in edges.values() if n == 1),
        "nonmanifold_edges": sum(1 for n in edges.values() if n > 2),
        "euler_characteristic": merged.GetNumberOfPoints() - len(edges) + len(cells),
    }


with tempfile.TemporaryDirectory() as scratch:
    # Step 1: each format, against the JSON line of the same run.
    for ext in ("ply", "stl", "obj", "glb"):
        out = os.path.join(scratch, "tooth." + ext)
        result = run(VOLUME, "--iso", "100", "--out", out, "--json")
        check(result.returncode == 0, f"{ext}: exit {result.returncode}: {result.stderr}")
        if result.returncode != 0:
            continue
        reported = json.loads(result.stdout)
        poly = polydata_of(out)
        check(poly.GetNumberOfPolys() == reported["triangles"],
              f"{ext}: VTK reads {poly.GetNumberOfPolys()} triangles, lamina wrote {reported['triangles']}")
        if ext != "stl":
            check(poly.GetNumberOfPoints() == reported["vertices"],
                  f"{ext}: VTK reads {poly.GetNumberOfPoints()} points, lamina wrote {reported['vertices']}")
            check(poly.GetPointData().GetNormals() is not None, f"{ext}: VTK finds no normals")
        read = topology(poly)
        for key in ("components", "boundary_edges", "nonmanifold_edges", "euler_characteristic"):
            check(read[key] == reported[key], f"{ext}: {key} {read[key]} read back, {reported[key]} reported")
        print(ext, read)
        check(reported["nonmanifold_edges"] == 0, f"{ext}: the tooth's surface has non-manifold edges")

    # Step 2: bad input is one line naming the file, exit 1.
    def expect_one_line(args, names, what):
        result = run(*args)
        lines = result.stderr.strip().splitlines()
        check(result.returncode == 1, f"{what}: exit {result.returncode}, expected 1")
        check(len(lines) == 1 and names in result.stderr, f"{what}: stderr {result.stderr!r}")

    out = os.path.join(scratch, "x.ply")
    expect_one_line([VOLUME, "--iso", "300", "--out", out], VOLUME, "an isovalue outside the range")
    expect_one_line([VOLUME, "--iso", "-5", "--out", out], VOLUME, "an isovalue below the range")
    constant = os.path.join(scratch, "constant.raw")
    with open(constant, "wb") as f:
        f.write(bytes([7]) * 512)
    expect_one_line([constant, "--raw-dims", "8,8,8", "--raw-type", "u8", "--iso", "7", "--out", out], constant,
                    "no crossing")
    nan = os.path.join(scratch, "nan.raw")
    with open(nan, "wb") as f:
        f.write(b"\x00\x00\x80\x3f" * 511 + b"\x00\x00\xc0\x7f")
    expect_one_line([nan, "--raw-dims", "8,8,8", "--raw-type", "f32", "--iso", "0.5", "--out", out], nan,
                    "a NaN sample")
    unwritable = os.path.join(scratch, "no", "such", "folder", "x.ply")
    expect_one_line([VOLUME, "--iso", "100", "--out", unwritable], unwritable, "an unwritable output")
    # A budget the samples and the extraction fit and the mesh does not: refused once counted.
    over_out = os.path.join(scratch, "over.ply")
    result = run(VOLUME, "--iso", "100", "--memory", "100", "--out", over_out)
    check(result.returncode == 1 and len(result.stderr.strip().splitlines()) == 1 and
          "the mesh at --iso 100" in result.stderr and "more than --memory 100" in result.stderr,
          f"a mesh over --memory: exit {result.returncode}, stderr {result.stderr!r}")
    check(not os.path.exists(over_out), "a mesh over --memory wrote its file")
    result = run(VOLUME, "--iso", "100", "--memory", "128", "--json", "--no-checks")
    check(result.returncode == 0 and json.loads(result.stdout)["memory_mb"] == 128,
          f"the tooth within --memory 128: exit {result.returncode}, {result.stdout!r} {result.stderr!r}")
    # lamina render --iso counts the surface in --memory: the volume alone fits, with its surface not.
    base = ["render", VOLUME, "--tf", "grayscale", "--width", "64", "--height", "64",
            "--out", os.path.join(scratch, "x.png")]
    fits = subprocess.run([LAMINA, *base, "--memory", "210"], capture_output=True, text=True, timeout=300)
    check(fits.returncode == 0, f"render within --memory 210: {fits.stderr!r}")
    # 210 MB: the gradients do not fit (refused before extracting); 225 MB: they do, the mesh
    # does not (refused once counted); 260 MB: both do.
    for memory in ("210", "225"):
        over = subprocess.run([LAMINA, *base, "--iso", "100", "--memory", memory], capture_output=True, text=True,
                              timeout=300)
        check(over.returncode == 1 and len(over.stderr.strip().splitlines()) == 1 and "--memory" in over.stderr and
              "for the surface" in over.stderr,
              f"render --iso over --memory {memory}: exit {over.returncode}, {over.stderr!r}")
    fits = subprocess.run([LAMINA, *base, "--iso", "100", "--memory", "260"], capture_output=True, text=True,
                          timeout=300)
    check(fits.returncode == 0, f"render --iso within --memory 260: {fits.stderr!r}")

if failures:
    print(len(failures), "failures")
    sys.exit(1)
print("all mesh files read back")
