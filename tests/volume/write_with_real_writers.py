#!/usr/bin/python3
"""Writes volume files with the formats' own tools, for the reader tests.

    write_with_real_writers.py vtk OUTDIR    VTK 9's XML, parallel XML and legacy writers (python3-vtk9)
    write_with_real_writers.py teem OUTDIR   teem's unu (teem-apps): NRRD encodings and detached data

Writes the files into OUTDIR and OUTDIR/cases.json: for each read, the file,
the array and component to choose, and what the reader must give back
(dims, spacing, axes, the world position of sample 0, the voxel type and
every sample's value, in OUTDIR/<values>.f64 as little-endian doubles, x
fastest). Exits with status 77 and a one-line reason when the writer is absent.
"""
import gzip
import itertools
import json
import os
import shutil
import subprocess
import sys

SKIP = 77
try:
    import numpy as np
except ImportError:
    print("numpy is not installed (Debian python3-numpy)")
    sys.exit(SKIP)
TYPES = {  # numpy type: (lamina type, VTK XML name, legacy name, NRRD name)
    "int8": ("i8", "Int8", "char", "signed char"),
    "uint8": ("u8", "UInt8", "unsigned_char", "uchar"),
    "int16": ("i16", "Int16", "short", "short"),
    "uint16": ("u16", "UInt16", "unsigned_short", "ushort"),
    "int32": ("i32", "Int32", "int", "int"),
    "uint32": ("u32", "UInt32", "unsigned_int", "uint"),
    "float32": ("f32", "Float32", "float", "float"),
    "float64": ("f32", "Float64", "double", "double"),
}


def pattern(dtype, count, seed):
    """Values spread over the type's range (negative for signed types, beyond
    16 bits for 32-bit ones, fractions for floats; floats exact in float32)."""
    n = np.arange(count, dtype=np.int64) + seed * 31
    if np.issubdtype(np.dtype(dtype), np.integer):
        info = np.iinfo(dtype)
        span = int(info.max) - int(info.min) + 1
        return (int(info.min) + (n * 2654435761) % span).astype(dtype)
    return ((n % 97) * 0.25 - 11.5 + (n // 97) * 1024.0).astype(dtype)


class Cases:
    def __init__(self, out):
        self.out = out
        self.cases = []

    def add(self, file, values, dims, spacing, first, direction=np.eye(3), array="", component=-1, ltype=None,
            tolerance=0.0):
        name = f"expected_{len(self.cases)}.f64"
        np.asarray(values, dtype=np.float64).ravel(order="F").tofile(os.path.join(self.out, name))
        self.cases.append({"file": file, "array": array, "component": component, "dims": [int(d) for d in dims],
                           "spacing": [float(s) for s in spacing], "first": [float(f) for f in first],
                           "direction": np.asarray(direction, dtype=float).T.tolist(), "type": ltype,
                           "values": name, "tolerance": tolerance})

    def save(self):
        with open(os.path.join(self.out, "cases.json"), "w") as f:
            json.dump(self.cases, f)


def magnitude(tuples):
    """What lamina stores for a vector array's magnitude: the norm in double, as f32."""
    return np.sqrt(np.sum(tuples.astype(np.float64) ** 2, axis=-1)).astype(np.float32)


def as_stored(values, dtype):
    return values.astype(np.float32) if dtype == "float64" else values


# --- VTK


def vtk_cases(out):
    try:
        import vtk
        from vtk.util import numpy_support
        from vtk.util.vtkAlgorithm import VTKPythonAlgorithmBase
    except ImportError:
        print("python3-vtk9 is not installed (the vtk module is missing)")
        sys.exit(SKIP)
    cases = Cases(out)

    def image(dtype, dims, extent_start=(0, 0, 0), spacing=(0.5, 1.0, 2.0), origin=(1.0, -2.0, 3.0),
              direction=None, seed=0):
        """An image with point scalars, a 3-component point array and cell scalars, and the arrays (x fastest, as F-order)."""
        img = vtk.vtkImageData()
        e = extent_start
        img.SetExtent(e[0], e[0] + dims[0] - 1, e[1], e[1] + dims[1] - 1, e[2], e[2] + dims[2] - 1)
        img.SetSpacing(*spacing)
        img.SetOrigin(*origin)
        if direction is not None:
            img.SetDirectionMatrix(*np.asarray(direction).ravel())
        count = int(np.prod(dims))
        cell_dims = [max(d - 1, 1) for d in dims]
        scalars = pattern(dtype, count, seed)
        vectors = pattern(dtype, 3 * count, seed + 1).reshape(count, 3)
        cells = pattern(dtype, int(np.prod(cell_dims)), seed + 2)
        for data, values, name, active in ((img.GetPointData(), scalars, "scalars", True),
                                           (img.GetPointData(), vectors, "vectors", False),
                                           (img.GetCellData(), cells, "cells", False)):
            a = numpy_support.numpy_to_vtk(values, deep=True)
            a.SetName(name)
            if active:
                data.SetScalars(a)
            else:
                data.AddArray(a)
        return img, {"scalars": scalars, "vectors": vectors, "cells": cells}, cell_dims

    def expect_all(file, dtype, arrays, dims, cell_dims, spacing, origin, extent_start, direction=np.eye(3),
                   all_choices=True):
        """The reads each file gets: the default (the active scalars), and the other arrays by name."""
        ltype = TYPES[dtype][0]
        d = np.asarray(direction, dtype=float)
        point_first = np.asarray(origin) + d @ (np.asarray(extent_start, dtype=float) * spacing)
        cell_offset = np.array([0.5 if n > 1 else 0.0 for n in dims])
        cell_first = np.asarray(origin) + d @ ((np.asarray(extent_start) + cell_offset) * spacing)
        grid = lambda v, shape: np.asarray(v).reshape(shape[::-1]).transpose(2, 1, 0)
        cases.add(file, grid(as_stored(arrays["scalars"], dtype), dims), dims, spacing, point_first, d, ltype=ltype)
        if not all_choices:
            return
        cases.add(file, grid(magnitude(arrays["vectors"]), dims), dims, spacing, point_first, d, array="vectors",
                  ltype="f32", tolerance=1e-6)
        cases.add(file, grid(as_stored(arrays["vectors"][:, 1], dtype), dims), dims, spacing, point_first, d,
                  array="vectors", component=1, ltype=ltype)
        cases.add(file, grid(as_stored(arrays["cells"], dtype), cell_dims), cell_dims, spacing, cell_first, d,
                  array="cells", ltype=ltype)

    # .vti: every type, compressor, mode and header type; big-endian and small blocks on some.
    dims = (5, 4, 3)
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    compressors = {"none": None, "zlib": "SetCompressorTypeToZLib", "lz4": "SetCompressorTypeToLZ4",
                   "lzma": "SetCompressorTypeToLZMA"}
    modes = ["appended", "appended_base64", "binary", "ascii"]
    for n, (dtype, comp, mode, header) in enumerate(itertools.product(TYPES, compressors, modes, ["UInt32", "UInt64"])):
        if mode == "ascii" and (comp != "none" or header == "UInt64"):
            continue  # ascii data has neither blocks nor headers
        start = (2, -1, 0) if n % 3 == 0 else (0, 0, 0)
        direction = rotation if n % 4 == 1 else np.eye(3)
        img, arrays, cell_dims = image(dtype, dims, start, direction=direction, seed=n)
        w = vtk.vtkXMLImageDataWriter()
        w.SetInputData(img)
        file = f"{dtype}_{comp}_{mode}_{header}.vti"
        w.SetFileName(os.path.join(out, file))
        if compressors[comp]:
            getattr(w, compressors[comp])()
            w.SetBlockSize(64 if n % 2 else 32768)  # several blocks and a partial last one, or one block
        else:
            w.SetCompressorTypeToNone()
        if mode == "ascii":
            w.SetDataModeToAscii()
        elif mode == "binary":
            w.SetDataModeToBinary()
        else:
            w.SetDataModeToAppended()
            w.SetEncodeAppendedData(mode == "appended_base64")
        w.SetHeaderTypeToUInt64() if header == "UInt64" else w.SetHeaderTypeToUInt32()
        if n % 5 == 2:
            w.SetByteOrderToBigEndian()
        if not w.Write():
            raise SystemExit(f"vtkXMLImageDataWriter failed on {file}")
        expect_all(file, dtype, arrays, dims, cell_dims, (0.5, 1.0, 2.0), (1.0, -2.0, 3.0), start, direction)

    # .pvti: pieces cut by the writer's extent translator, with and without ghost layers.
    class Source(VTKPythonAlgorithmBase):
        """Gives the writer each piece's extent of `img` (a trivial producer would give the whole image)."""

        def __init__(self, img):
            super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkImageData")
            self.img = img

        def RequestInformation(self, request, in_info, out_info):
            info = out_info.GetInformationObject(0)
            info.Set(vtk.vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), self.img.GetExtent(), 6)
            info.Set(vtk.vtkDataObject.SPACING(), self.img.GetSpacing(), 3)
            info.Set(vtk.vtkDataObject.ORIGIN(), self.img.GetOrigin(), 3)
            m = self.img.GetDirectionMatrix()
            info.Set(vtk.vtkDataObject.DIRECTION(), [m.GetElement(r, c) for r in range(3) for c in range(3)], 9)
            info.Set(vtk.vtkAlgorithm.CAN_PRODUCE_SUB_EXTENT(), 1)
            return 1

        def RequestData(self, request, in_info, out_info):
            extent = out_info.GetInformationObject(0).Get(vtk.vtkStreamingDemandDrivenPipeline.UPDATE_EXTENT())
            voi = vtk.vtkExtractVOI()
            voi.SetInputData(self.img)
            voi.SetVOI(*extent)
            voi.Update()
            vtk.vtkImageData.GetData(out_info).ShallowCopy(voi.GetOutput())
            return 1

    pdims = (6, 5, 7)
    for n, (dtype, comp, mode, ghost) in enumerate(itertools.product(
            ["uint8", "int16", "float32", "float64"], ["none", "zlib", "lz4", "lzma"], ["appended", "binary", "ascii"],
            [0, 1])):
        if mode == "ascii" and comp != "none":
            continue
        start = (0, 3, -2) if n % 2 else (0, 0, 0)
        direction = rotation if n % 4 == 3 else np.eye(3)
        img, arrays, cell_dims = image(dtype, pdims, start, direction=direction, seed=100 + n)
        w = vtk.vtkXMLPImageDataWriter()
        src = Source(img)
        w.SetInputConnection(src.GetOutputPort())
        file = f"p_{dtype}_{comp}_{mode}_g{ghost}.pvti"
        w.SetFileName(os.path.join(out, file))
        w.SetNumberOfPieces(3 + n % 3)
        w.SetStartPiece(0)
        w.SetEndPiece(2 + n % 3)
        w.SetGhostLevel(ghost)
        if compressors[comp]:
            getattr(w, compressors[comp])()
        else:
            w.SetCompressorTypeToNone()
        {"appended": w.SetDataModeToAppended, "binary": w.SetDataModeToBinary, "ascii": w.SetDataModeToAscii}[mode]()
        if not w.Write():
            raise SystemExit(f"vtkXMLPImageDataWriter failed on {file}")
        expect_all(file, dtype, arrays, pdims, cell_dims, (0.5, 1.0, 2.0), (1.0, -2.0, 3.0), start, direction)

    # Legacy .vtk: ASCII and BINARY, file versions 4.2 and 5.1.
    for n, (dtype, mode, version) in enumerate(itertools.product(TYPES, ["ascii", "binary"], [42, 51])):
        img, arrays, cell_dims = image(dtype, dims, spacing=(0.25, 0.5, 3.0), origin=(-4.0, 0.5, 2.0), seed=200 + n)
        if version == 42:
            img.GetPointData().SetActiveVectors("vectors")  # written as VECTORS, not as a FIELD array
        w = vtk.vtkStructuredPointsWriter()
        w.SetInputData(img)
        file = f"legacy_{dtype}_{mode}_{version}.vtk"
        w.SetFileName(os.path.join(out, file))
        w.SetFileVersion(version)
        w.SetFileTypeToASCII() if mode == "ascii" else w.SetFileTypeToBinary()
        if not w.Write():
            raise SystemExit(f"vtkStructuredPointsWriter failed on {file}")
        # ASCII float output keeps 6 significant digits (VTK's "%g").
        tolerance = 1e-5 if mode == "ascii" and dtype.startswith("float") else 0.0
        if tolerance:
            cases.add(file, np.asarray(as_stored(arrays["scalars"], dtype)).reshape(dims[::-1]).transpose(2, 1, 0),
                      dims, (0.25, 0.5, 3.0), (-4.0, 0.5, 2.0), ltype=TYPES[dtype][0], tolerance=tolerance)
            continue
        expect_all(file, dtype, arrays, dims, cell_dims, (0.25, 0.5, 3.0), (-4.0, 0.5, 2.0), (0, 0, 0))
    cases.save()


# --- teem


def check_teem_reads(run, out, file, values):
    """teem itself must read `file` as `values`: the header is what teem means, not what lamina guesses."""
    run("save", "-i", file, "-f", "nrrd", "-e", "raw", "-en", "little", "-o", "teem_check.nhdr")
    back = np.fromfile(os.path.join(out, "teem_check.raw"), dtype=np.dtype(values.dtype).newbyteorder("<"))
    if not np.array_equal(back, values):
        raise SystemExit(f"teem reads {file} differently from the values written")


def teem_cases(out):
    unu = shutil.which("teem-unu") or shutil.which("unu")
    if not unu:
        print("teem's unu is not installed (Debian teem-apps)")
        sys.exit(SKIP)
    cases = Cases(out)
    def run(*args):
        done = subprocess.run([unu, *args], cwd=out, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"unu {' '.join(args)} failed: {done.stderr.strip()}")
    dims = (5, 4, 3)
    count = int(np.prod(dims))
    axes = np.array([[0.0, 1.5, 0.0], [-0.5, 0.0, 0.0], [0.0, 0.0, 2.0]]).T  # columns: the i, j, k steps
    origin = (10.0, -20.0, 30.5)
    dirs = " ".join("(" + ",".join(f"{v:g}" for v in axes[:, a]) + ")" for a in range(3))
    spacing = np.linalg.norm(axes, axis=0)
    direction = axes / spacing
    # Every type and encoding little-endian, big-endian on three types; attached and detached headers alternate.
    combos = [(t, e, "little") for t in TYPES for e in ["raw", "ascii", "hex", "gzip", "bzip2"]]
    combos += [(t, e, "big") for t in ["int16", "uint32", "float64"] for e in ["raw", "hex", "gzip", "bzip2"]]
    for n, (dtype, encoding, endian) in enumerate(combos):
        values = pattern(dtype, count, n)
        raw = f"src_{n}.raw"
        values.astype(np.dtype(dtype).newbyteorder("<")).tofile(os.path.join(out, raw))
        base = f"base_{n}.nrrd"
        run("make", "-i", raw, "-t", TYPES[dtype][3], "-s", *map(str, dims), "-e", "raw", "-en", "little",
            "-spc", "LPS", "-orig", f"({origin[0]:g},{origin[1]:g},{origin[2]:g})", "-dirs", dirs, "-o", base)
        file = f"{dtype}_{encoding}_{endian}{'_detached.nhdr' if n % 2 else '.nrrd'}"
        run("save", "-i", base, "-f", "nrrd", "-e", encoding, "-en", endian, "-o", file)
        cases.add(file, as_stored(values, dtype).reshape(dims[::-1]).transpose(2, 1, 0), dims, spacing, origin,
                  direction, ltype=TYPES[dtype][0])

    # Per-slice data files named by a LIST or a printf pattern, with line and byte skips; raw and gzip slices.
    # These headers are unu's, the data files ours: teem must read them as written.
    for n, (dtype, form, encoding, subdim) in enumerate(itertools.product(
            ["uint8", "float32"], ["list", "pattern"], ["raw", "gzip"], [2, 1, 3])):
        values = pattern(dtype, count, 50 + n)
        grid = values.reshape(dims[::-1])  # [z][y][x]
        # subdim 2: one file per slice; 1: one per row; 3: 3-D files of whole slices.
        if subdim == 2:
            chunks = [grid[k].tobytes() for k in range(dims[2])]
        elif subdim == 1:
            chunks = [grid[k, j].tobytes() for k in range(dims[2]) for j in range(dims[1])]
        else:
            chunks = [grid[:1].tobytes(), grid[1:2].tobytes(), grid[2:].tobytes()]
        names = []
        for c, chunk in enumerate(chunks):
            name = f"slice_{n}_{c + 3:03d}.dat"
            preamble = b"a line to skip\nanother\n" + b"\0" * 6
            body = gzip.compress(chunk) if encoding == "gzip" else chunk
            with open(os.path.join(out, name), "wb") as f:
                f.write(preamble + body if encoding == "raw" else b"a line to skip\nanother\n" + body)
            names.append(name)
        file = f"multi_{dtype}_{form}_{encoding}_{subdim}.nhdr"
        # A pattern's fourth number is its sub-dimension; a list takes -fd.
        inputs = names + ["-fd", str(subdim)] if form == "list" else [
            f"slice_{n}_%03d.dat", "3", str(len(names) + 2), "1", str(subdim)]
        skips = ["-ls", "2"] + (["-bs", "6"] if encoding == "raw" else [])
        run("make", "-h", "-i", *inputs, "-t", TYPES[dtype][3], "-s", *map(str, dims), "-e", encoding, "-en", "little",
            "-sp", "0.5", "1", "2", *skips, "-o", file)
        check_teem_reads(run, out, file, values)
        cases.add(file, as_stored(values, dtype).reshape(dims[::-1]).transpose(2, 1, 0), dims, (0.5, 1, 2), (0, 0, 0),
                  ltype=TYPES[dtype][0])

    # teem's legacy VTK writer.
    values = pattern("int16", count, 99)
    values.astype("<i2").tofile(os.path.join(out, "src_vtk.raw"))
    run("make", "-i", "src_vtk.raw", "-t", "short", "-s", *map(str, dims), "-sp", "0.5", "1", "2", "-e", "raw",
        "-en", "little", "-o", "for_vtk.nrrd")
    run("save", "-i", "for_vtk.nrrd", "-f", "vtk", "-o", "unu.vtk")
    cases.add("unu.vtk", values.reshape(dims[::-1]).transpose(2, 1, 0), dims, (0.5, 1, 2), (0, 0, 0), ltype="i16")
    cases.save()


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("vtk", "teem"):
        raise SystemExit(__doc__)
    os.makedirs(sys.argv[2], exist_ok=True)
    (vtk_cases if sys.argv[1] == "vtk" else teem_cases)(sys.argv[2])
