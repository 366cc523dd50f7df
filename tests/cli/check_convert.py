#!/usr/bin/python3
"""`lamina convert` checked with zarr-python: the output equals the input and follows OME-Zarr 0.4.

    check_convert.py LAMINA OUTDIR

Writes volumes (a NRRD with odd dims for each type, an HDF5 file written by
h5py), converts each with several compressors, chunk sizes and level counts,
and checks what zarr-python reads back: level 0 equals the input exactly,
each coarser level is the 2 x 2 x 2 mean of the one above (rounded for
integers), the .zattrs follow the NGFF 0.4 multiscale rules and the
transforms place every level's box where the input's is. Prints one line per
failure and exits 1; 77 when zarr-python is absent.
"""
import json
import os
import subprocess
import sys

try:
    import numpy as np
    import zarr
    import h5py
except ImportError as e:
    print(f"{e.name} is not installed (Debian python3-zarr, python3-h5py)")
    sys.exit(77)

LAMINA, OUT = sys.argv[1], sys.argv[2]
failures = []


def fail(what):
    failures.append(what)
    print("FAIL", what)


def write_nrrd(path, data, spacing, origin):
    names = {"uint8": "uchar", "int8": "signed char", "uint16": "ushort", "int16": "short", "uint32": "uint",
             "int32": "int", "float32": "float"}
    z, y, x = data.shape
    header = (f"NRRD0004\ntype: {names[data.dtype.name]}\ndimension: 3\nsizes: {x} {y} {z}\nendian: little\n"
              f"encoding: raw\nspace dimension: 3\nspace directions: ({spacing[0]},0,0) (0,{spacing[1]},0) "
              f"(0,0,{spacing[2]})\nspace origin: ({origin[0]},{origin[1]},{origin[2]})\n\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(data, dtype=data.dtype.newbyteorder("<")).tobytes())


def halve(a):
    """The 2 x 2 x 2 mean lamina's pyramid takes: over the samples a coarse one covers (fewer at odd edges)."""
    pad = [(0, s % 2) for s in a.shape]
    v = np.pad(a.astype(np.float64), pad)
    n = np.pad(np.ones(a.shape), pad)
    shape = tuple(s // 2 for s in v.shape)
    sums = v.reshape(shape[0], 2, shape[1], 2, shape[2], 2).sum(axis=(1, 3, 5))
    counts = n.reshape(shape[0], 2, shape[1], 2, shape[2], 2).sum(axis=(1, 3, 5))
    mean = sums / counts
    return mean.astype(np.float32) if a.dtype == np.float32 else np.floor(mean + 0.5).astype(a.dtype)


def check_ome(path, name):
    """The NGFF 0.4 rules for a multiscale image lamina writes: z y x space axes, one scale then one translation."""
    group = json.load(open(os.path.join(path, ".zgroup")))
    if group.get("zarr_format") != 2:
        fail(f"{name}: .zgroup zarr_format is not 2")
    attrs = json.load(open(os.path.join(path, ".zattrs")))
    ms = attrs.get("multiscales")
    if not isinstance(ms, list) or not ms:
        return fail(f"{name}: no multiscales list")
    m = ms[0]
    if m.get("version") != "0.4":
        fail(f"{name}: version {m.get('version')}")
    axes = m.get("axes", [])
    if not 2 <= len(axes) <= 5 or [a.get("name") for a in axes] != ["z", "y", "x"] or \
            any(a.get("type") != "space" for a in axes):
        fail(f"{name}: axes {axes}")
    datasets = m.get("datasets", [])
    if not datasets:
        return fail(f"{name}: no datasets")
    previous = None
    for d in datasets:
        t = d.get("coordinateTransformations", [])
        if not t or t[0].get("type") != "scale" or len(t[0]["scale"]) != len(axes):
            fail(f"{name}: dataset {d.get('path')}: the first transformation is not a scale per axis")
        if len(t) > 2 or (len(t) == 2 and (t[1].get("type") != "translation" or len(t[1]["translation"]) != len(axes))):
            fail(f"{name}: dataset {d.get('path')}: more than a scale and a translation")
        arr = zarr.open_array(os.path.join(path, d["path"]), mode="r")
        if arr.ndim != len(axes):
            fail(f"{name}: dataset {d['path']} has {arr.ndim} dimensions")
        if previous is not None and any(a > b for a, b in zip(arr.shape, previous)):
            fail(f"{name}: dataset {d['path']} is larger than the one before")
        previous = arr.shape
    return m


def convert(source, name, data, spacing, origin, flags):
    out = os.path.join(OUT, name + ".zarr")
    run = subprocess.run([LAMINA, "convert", source, out, "--json", *flags], capture_output=True, text=True)
    if run.returncode != 0:
        return fail(f"{name}: lamina convert failed: {run.stderr.strip()}")
    stats = json.loads(run.stdout)
    m = check_ome(out, name)
    if m is None:
        return
    level = data
    first = np.array(origin, dtype=float)  # the first sample's centre, x y z
    for n, d in enumerate(m["datasets"]):
        got = zarr.open_array(os.path.join(out, d["path"]), mode="r")[:]
        if got.dtype != level.dtype or got.shape != level.shape or not np.array_equal(got, level):
            fail(f"{name}: level {n} differs from the {'input' if n == 0 else 'mean of the level above'} "
                 f"({got.dtype} {got.shape} against {level.dtype} {level.shape})")
        scale = np.array(d["coordinateTransformations"][0]["scale"][::-1])
        translation = np.array(d["coordinateTransformations"][1]["translation"][::-1])
        if not np.allclose(scale, np.array(spacing) * 2**n) or \
                not np.allclose(translation, first + 0.5 * (2**n - 1) * np.array(spacing)):
            fail(f"{name}: level {n} scale {scale} translation {translation}")
        level = halve(level)
    if stats["levels"] != len(m["datasets"]):
        fail(f"{name}: --json says {stats['levels']} levels, the file has {len(m['datasets'])}")


rng = np.random.default_rng(7)
for n, dtype in enumerate(["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32"]):
    shape = (37, 29, 45)  # z y x: odd, and not multiples of the chunks
    dt = np.dtype(dtype)
    if dt.kind == "f":
        data = (rng.standard_normal(shape) * 100).astype(dt)
    else:
        info = np.iinfo(dt)
        data = rng.integers(max(info.min, -(2**31)), min(info.max, 2**31 - 1), size=shape, endpoint=True).astype(dt)
    source = os.path.join(OUT, f"{dtype}.nrrd")
    spacing, origin = (0.5, 0.75, 1.25), (10.0, -4.0, 2.5)
    write_nrrd(source, data, spacing, origin)
    compressor = ["blosc-zstd", "blosc-lz4", "zstd", "zlib", "gzip", "lz4", "none"][n]
    convert(source, f"{dtype}_{compressor}", data, spacing, origin,
            ["--compressor", compressor, "--chunk", ["16", "10", "32"][n % 3], "--levels", "3"])
# The default pyramid (down to 64 samples), and an HDF5 input read chunk by chunk.
data = rng.integers(0, 4000, size=(70, 130, 90)).astype("uint16")
source = os.path.join(OUT, "volume.h5")
with h5py.File(source, "w") as f:
    d = f.create_dataset("v", data=data, chunks=(16, 16, 16), compression="gzip")
    d.attrs["element_size_um"] = [2.0, 1.0, 1.0]
convert(source + ":/v", "h5_default", data, (1.0, 1.0, 2.0), (0.0, 0.0, 0.0), [])
m = json.load(open(os.path.join(OUT, "h5_default.zarr", ".zattrs")))["multiscales"][0]
if len(m["datasets"]) != 3:  # 130, 65, 33 samples along y
    fail(f"h5_default: {len(m['datasets'])} levels, the default for 130 samples is 3")
# An existing folder is not overwritten.
run = subprocess.run([LAMINA, "convert", source + ":/v", os.path.join(OUT, "h5_default.zarr")], capture_output=True,
                     text=True)
if run.returncode != 1 or len(run.stderr.strip().splitlines()) != 1:
    fail(f"converting onto an existing folder: exit {run.returncode}, {run.stderr!r}")
sys.exit(1 if failures else 0)
