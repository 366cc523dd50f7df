#!/usr/bin/python3
"""Writes OME-Zarr / Zarr arrays with zarr-python and HDF5 files with h5py, for the chunked reader tests.

    write_chunked.py OUTDIR

Writes the files into OUTDIR and OUTDIR/cases.json: "reads", each a path
(with the level, channel and time point to choose) and what the reader must
give back (dims, spacing, the world position of sample 0, the voxel type and
every sample's value in OUTDIR/<values>.f64, little-endian doubles, x
fastest, and the chunk grid); and "bad", each a path and a piece of the one
line the reader must fail with. Exits with status 77 and a one-line reason
when zarr-python or h5py is absent.
"""
import json
import os
import sys

SKIP = 77
try:
    import numpy as np
    import zarr
    import numcodecs
    import h5py
except ImportError as e:
    print(f"{e.name} is not installed (Debian python3-zarr, python3-numcodecs, python3-h5py)")
    sys.exit(SKIP)

OUT = sys.argv[1]
TYPES = {"uint8": "u8", "int8": "i8", "uint16": "u16", "int16": "i16", "uint32": "u32", "int32": "i32",
         "float32": "f32", "float64": "f32", "bool": "u8"}
reads, bad = [], []


def pattern(dtype, shape, seed):
    """Values over the type's range (negative for signed types), distinct enough to catch a misplaced chunk."""
    rng = np.random.default_rng(seed)
    dt = np.dtype(dtype)
    if dt == np.bool_:
        return rng.integers(0, 2, size=shape).astype(bool)
    if dt.kind in "iu":
        info = np.iinfo(dt)
        lo, hi = max(info.min, -(2**31)), min(info.max, 2**31 - 1)
        return rng.integers(lo, hi, size=shape, endpoint=True).astype(dt)
    return (rng.standard_normal(shape) * 1000).astype(dt)


def expect(path, volume_zyx, spacing_xyz, first_xyz, ltype, chunks_xyz, name, **choice):
    """A read of `path` must give `volume_zyx` (numpy, z y x) with this geometry."""
    values = os.path.join(OUT, name + ".f64")
    v = np.asarray(volume_zyx)
    if v.dtype == np.float64:
        v = v.astype(np.float32)
    np.ascontiguousarray(v, dtype="<f8").tofile(values)
    z, y, x = v.shape
    reads.append({"path": path, "values": values, "dims": [x, y, z], "spacing": list(map(float, spacing_xyz)),
                  "first": list(map(float, first_xyz)), "type": ltype, "chunks": list(chunks_xyz),
                  "level": choice.get("level", 0), "channel": choice.get("channel", -1),
                  "time": choice.get("time", -1)})


COMPRESSORS = {
    "none": None,
    "blosc-lz4": numcodecs.Blosc(cname="lz4", clevel=5, shuffle=numcodecs.Blosc.SHUFFLE),
    "blosc-zstd-bitshuffle": numcodecs.Blosc(cname="zstd", clevel=3, shuffle=numcodecs.Blosc.BITSHUFFLE),
    "blosc-zlib-noshuffle": numcodecs.Blosc(cname="zlib", clevel=3, shuffle=numcodecs.Blosc.NOSHUFFLE),
    "zlib": numcodecs.Zlib(level=6),
    "gzip": numcodecs.GZip(level=6),
    "zstd": numcodecs.Zstd(level=3),
    "lz4": numcodecs.LZ4(),
    "bz2": numcodecs.BZ2(),
    "lzma": numcodecs.LZMA(),
}

# Bare arrays: every dtype (chunks that do not divide the dims), then every compressor.
shape, chunks = (13, 11, 17), (5, 4, 6)
for n, dtype in enumerate(TYPES):
    data = pattern(dtype, shape, n)
    path = os.path.join(OUT, f"dtype_{dtype}.zarr")
    zarr.save_array(path, data, chunks=chunks, compressor=list(COMPRESSORS.values())[1 + n % 9])
    expect(path, data, (1, 1, 1), (0, 0, 0), TYPES[dtype], chunks[::-1], f"dtype_{dtype}")
for n, (name, compressor) in enumerate(COMPRESSORS.items()):
    data = pattern("int16", shape, 100 + n)
    path = os.path.join(OUT, f"codec_{name}.zarr")
    zarr.save_array(path, data, chunks=chunks, compressor=compressor)
    expect(path, data, (1, 1, 1), (0, 0, 0), "i16", chunks[::-1], f"codec_{name}")

# F order, big-endian, "/"-separated chunk keys, a 2D array.
data = pattern("float32", shape, 200)
path = os.path.join(OUT, "order_f.zarr")
z = zarr.open(path, mode="w", shape=shape, chunks=chunks, dtype="f4", order="F")
z[:] = data
expect(path, data, (1, 1, 1), (0, 0, 0), "f32", chunks[::-1], "order_f")
data = pattern(">u2", shape, 201)
path = os.path.join(OUT, "big_endian.zarr")
z = zarr.open(path, mode="w", shape=shape, chunks=chunks, dtype=">u2", compressor=numcodecs.Zstd())
z[:] = data
expect(path, data, (1, 1, 1), (0, 0, 0), "u16", chunks[::-1], "big_endian")
data = pattern("uint8", shape, 202)
path = os.path.join(OUT, "nested.zarr")
z = zarr.open(zarr.NestedDirectoryStore(path), mode="w", shape=shape, chunks=chunks, dtype="u1")
z[:] = data
expect(path, data, (1, 1, 1), (0, 0, 0), "u8", chunks[::-1], "nested")
data = pattern("uint16", (19, 23), 203)
path = os.path.join(OUT, "image_2d.zarr")
zarr.save_array(path, data, chunks=(8, 8))
expect(path, data[None], (1, 1, 1), (0, 0, 0), "u16", (8, 8, 1), "image_2d")

# Missing chunks read as the fill value.
data = pattern("int32", shape, 204)
path = os.path.join(OUT, "missing.zarr")
z = zarr.open(path, mode="w", shape=shape, chunks=chunks, dtype="i4", fill_value=-7)
z[:] = data
for key in ("0.0.0", "2.1.2", "1.2.1"):
    os.remove(os.path.join(path, key))
data[0:5, 0:4, 0:6] = -7
data[10:13, 4:8, 12:17] = -7
data[5:10, 8:11, 6:12] = -7
expect(path, data, (1, 1, 1), (0, 0, 0), "i32", chunks[::-1], "missing")


def write_ome(path, levels_data, axes, chunks, scales, translations, dtype, compressor):
    """An OME-Zarr 0.4 multiscale group as the NGFF 0.4 spec lays it out."""
    group = zarr.open_group(path, mode="w")
    datasets = []
    for n, data in enumerate(levels_data):
        group.create_dataset(str(n), data=data, chunks=chunks, dtype=dtype, compressor=compressor)
        datasets.append({"path": str(n), "coordinateTransformations": [
            {"type": "scale", "scale": scales[n]}, {"type": "translation", "translation": translations[n]}]})
    group.attrs["multiscales"] = [{"version": "0.4", "name": "test", "datasets": datasets,
                                   "axes": [{"name": a, "type": {"t": "time", "c": "channel"}.get(a, "space"),
                                             **({"unit": "micrometer"} if a in "zyx" else {})} for a in axes]}]


# 5D t c z y x with a 3-level pyramid (each level half the one before in z, y, x).
full = pattern("uint16", (2, 3, 20, 18, 22), 300)
levels = [full, full[:, :, ::2, ::2, ::2].copy(), full[:, :, ::4, ::4, ::4].copy()]
path = os.path.join(OUT, "ome_5d.zarr")
scales = [[1, 1, 0.5 * 2**n, 0.25 * 2**n, 0.3 * 2**n] for n in range(3)]
translations = [[0, 0, 10 + 0.25 * (2**n - 1), -3 + 0.125 * (2**n - 1), 2 + 0.15 * (2**n - 1)] for n in range(3)]
write_ome(path, levels, "tczyx", (1, 1, 7, 5, 9), scales, translations, "u2", COMPRESSORS["blosc-zstd-bitshuffle"])
for level in range(3):
    for t, c in ((0, 0), (1, 2), (0, 1)):
        s, tr = scales[level], translations[level]
        expect(path, levels[level][t, c], (s[4], s[3], s[2]), (tr[4], tr[3], tr[2]), "u16",
               (9, 5, 7), f"ome_5d_l{level}_t{t}_c{c}", level=level, time=t, channel=c)
# 4D c z y x, channel chunks of 2 (a chunk holds two channels).
data = pattern("float32", (3, 9, 10, 11), 301)
path = os.path.join(OUT, "ome_4d.zarr")
write_ome(path, [data], "czyx", (2, 4, 4, 4), [[1, 2.0, 1.5, 1.25]], [[0, 0, 0, 0]], "f4", COMPRESSORS["zlib"])
for c in range(3):
    expect(path, data[c], (1.25, 1.5, 2.0), (0, 0, 0), "f32", (4, 4, 4), f"ome_4d_c{c}", channel=c)

# HDF5: every dtype chunked with gzip and shuffle, contiguous, the attributes h5py users write.
for n, dtype in enumerate(t for t in TYPES if t != "bool"):
    data = pattern(dtype, shape, 400 + n)
    path = os.path.join(OUT, f"h5_{dtype}.h5")
    with h5py.File(path, "w") as f:
        d = f.create_dataset("/group/volume", data=data, chunks=chunks, compression="gzip", shuffle=True)
        d.attrs["element_size_um"] = [0.5, 0.25, 0.125]
    expect(path + ":/group/volume", data, (0.125, 0.25, 0.5), (0, 0, 0), TYPES[dtype],
           chunks[::-1], f"h5_{dtype}")
data = pattern("int16", shape, 420)
path = os.path.join(OUT, "h5_contiguous.h5")
with h5py.File(path, "w") as f:
    d = f.create_dataset("density", data=data)
    d.attrs["spacing"] = [3.0, 2.0, 1.0]
    d.attrs["origin"] = [30.0, 20.0, 10.0]
expect(path, data, (1, 2, 3), (10, 20, 30), "i16", (17, 11, 13), "h5_contiguous")
data = pattern("uint16", shape, 421)
path = os.path.join(OUT, "h5_plain.h5")
with h5py.File(path, "w") as f:
    f.create_dataset("a", data=data, chunks=(4, 4, 4), compression="gzip", compression_opts=9, fletcher32=True)
    f.create_dataset("b", data=data[:2])
expect(path + ":/a", data, (1, 1, 1), (0, 0, 0), "u16", (4, 4, 4), "h5_plain")

# Bad input: one line naming the file, exit 1.
def bad_zarr(name, zarray=None, chunk=None, chunk_key="0.0.0", expect_text=""):
    path = os.path.join(OUT, f"bad_{name}.zarr")
    zarr.save_array(path, pattern("uint8", (8, 8, 8), 500), chunks=(4, 4, 4), compressor=numcodecs.Blosc())
    if zarray is not None:
        with open(os.path.join(path, ".zarray")) as f:
            text = zarray(json.load(f))
        with open(os.path.join(path, ".zarray"), "w") as f:
            f.write(text)
    if chunk is not None:
        key = os.path.join(path, chunk_key)
        with open(key, "rb") as f:
            stored = f.read()
        with open(key, "wb") as f:
            f.write(chunk(stored))
    bad.append({"path": path, "expect": expect_text})


bad_zarr("json", zarray=lambda z: '{"zarr_format": 2, "shape": [8, 8', expect_text="malformed JSON")
bad_zarr("shape", zarray=lambda z: json.dumps({**z, "shape": [8, -1, 8]}), expect_text="shape")
bad_zarr("dtype", zarray=lambda z: json.dumps({**z, "dtype": "<c8"}), expect_text="unsupported dtype")
bad_zarr("codec", zarray=lambda z: json.dumps({**z, "compressor": {"id": "snappy"}}), expect_text="unknown compressor")
bad_zarr("filter", zarray=lambda z: json.dumps({**z, "filters": [{"id": "delta", "dtype": "u1"}]}),
         expect_text="filter")
bad_zarr("truncated", chunk=lambda b: b[: len(b) // 2], expect_text="blosc")
bad_zarr("wrong_size", zarray=lambda z: json.dumps({**z, "compressor": None}), chunk=lambda b: bytes(10),
         expect_text="decodes to 10 bytes")
bad_zarr("zlib_corrupt", zarray=lambda z: json.dumps({**z, "compressor": {"id": "zlib", "level": 1}}),
         chunk=lambda b: b"\x78\x9c" + b[:20], expect_text="chunk")
path = os.path.join(OUT, "bad_axes.zarr")
write_ome(path, [pattern("uint8", (4, 4, 4), 501)], "zyq", (4, 4, 4), [[1, 1, 1]], [[0, 0, 0]], "u1", None)
bad.append({"path": path, "expect": "axis"})
path = os.path.join(OUT, "bad_level.zarr")
write_ome(path, [pattern("uint8", (4, 4, 4), 502)], "zyx", (4, 4, 4), [[1, 1, 1]], [[0, 0, 0]], "u1", None)
bad.append({"path": path, "expect": "--level 3", "level": 3})
path = os.path.join(OUT, "bad_truncated.h5")
with h5py.File(path, "w") as f:
    f.create_dataset("v", data=pattern("uint16", (32, 32, 32), 503), chunks=(8, 8, 8), compression="gzip")
size = os.path.getsize(path)
with open(path, "r+b") as f:
    f.truncate(size // 2)
bad.append({"path": path + ":/v", "expect": "bad_truncated.h5"})
path = os.path.join(OUT, "bad_missing_dataset.h5")
with h5py.File(path, "w") as f:
    f.create_dataset("v", data=np.zeros((2, 2, 2), "u1"))
bad.append({"path": path + ":/nothing", "expect": "no dataset"})
path = os.path.join(OUT, "bad_not.h5")
with open(path, "w") as f:
    f.write("not HDF5")
bad.append({"path": path, "expect": "not an HDF5 file"})

with open(os.path.join(OUT, "cases.json"), "w") as f:
    json.dump({"reads": reads, "bad": bad}, f, indent=1)
