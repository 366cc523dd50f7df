#!/usr/bin/python3
"""Writes the fuzzers' seed corpora (corpus/<target>/): a few small valid
inputs per target, covering each reader's main branches. Regenerate with
    /usr/bin/python3 tests/fuzz/make_corpus.py
"""
import base64
import bz2
import json
import lzma
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def gzip_bytes(data):
    c = zlib.compressobj(6, zlib.DEFLATED, 31)
    return c.compress(data) + c.flush()


u8 = bytes(range(0, 240, 5)) * 2 + bytes(range(32))          # 4 x 4 x 8 = 128 samples
i16_le = struct.pack("<27h", *[v * 97 - 1300 for v in range(27)])  # 3 x 3 x 3
f32_be = struct.pack(">8f", *[0.5 * v for v in range(8)])       # 2 x 2 x 2

# --- NRRD
write("nrrd", "raw_u8.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 8\nspacings: 1 1 2\nencoding: raw\n\n" + u8)
write("nrrd", "gzip_i16.nrrd", b"NRRD0005\n# comment\ntype: short\ndimension: 3\nsizes: 3 3 3\nendian: little\n"
      b"space: left-posterior-superior\nspace directions: (0,1,0) (-2,0,0) (0,0,0.5)\nspace origin: (1,2,3)\n"
      b"encoding: gzip\nbyte skip: 0\n\n" + gzip_bytes(i16_le))
write("nrrd", "big_f32.nrrd", b"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: big\nencoding: raw\n"
      b"byte skip: -1\nkey:=value\n\n" + f32_be)

# --- NIfTI


def nifti1(dims, datatype, bitpix, data, qform=False, sform=False, slope=0.0, endian="<"):
    h = bytearray(352)
    struct.pack_into(endian + "i", h, 0, 348)
    struct.pack_into(endian + "8h", h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into(endian + "hh", h, 70, datatype, bitpix)
    struct.pack_into(endian + "4f", h, 76, -1.0, 1.0, 0.5, 2.0)
    struct.pack_into(endian + "3f", h, 108, 352.0, slope, 3.0)
    struct.pack_into(endian + "hh", h, 252, 1 if qform else 0, 2 if sform else 0)
    struct.pack_into(endian + "6f", h, 256, 0.0, 0.0, 0.7071068, 10.0, 20.0, 30.0)
    struct.pack_into(endian + "12f", h, 280, 1, 0.2, 0, -5, 0, 0.5, 0, 6, 0, 0, 2, 7)
    h[344:348] = b"n+1\0"
    return bytes(h) + data


def nifti2(dims, datatype, bitpix, data):
    h = bytearray(544)
    struct.pack_into("<i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    struct.pack_into("<hh", h, 12, datatype, bitpix)
    struct.pack_into("<8q", h, 16, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<4d", h, 104, 1.0, 1.0, 1.0, 1.0)
    struct.pack_into("<q", h, 168, 544)
    return bytes(h) + data


write("nifti", "u8_sform.nii", nifti1((4, 4, 8), 2, 8, u8, sform=True, slope=2.0))
write("nifti", "i16_qform_be.nii", nifti1((3, 3, 3), 4, 16, struct.pack(">27h", *struct.unpack("<27h", i16_le)),
                                          qform=True, endian=">"))
write("nifti", "f32_gz.nii.gz", gzip_bytes(nifti1((2, 2, 2), 16, 32, struct.pack("<8f", *struct.unpack(">8f", f32_be)))))
write("nifti", "nifti2_i16.nii", nifti2((3, 3, 3), 4, 16, i16_le))


# --- VTI
def vti(fmt, body, appended=None, compressor=True, header="UInt32", order="LittleEndian", vtype="Int16", b64app=False,
        group="PointData", components=1, extent="0 2 0 2 1 3"):
    if compressor is True:
        compressor = "vtkZLibDataCompressor"
    comp = f' compressor="{compressor}"' if compressor else ""
    offset = ' offset="0"' if fmt == "appended" else ""
    ncomp = f' NumberOfComponents="{components}"' if components != 1 else ""
    s = (f'<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="{order}" header_type="{header}"'
         f'{comp}>\n<ImageData WholeExtent="{extent}" Origin="1 2 3" Spacing="0.5 1 2" '
         f'Direction="0 -1 0 1 0 0 0 0 1">\n<Piece Extent="{extent}">\n<{group} Scalars="s">\n'
         f'<DataArray type="{vtype}" Name="s"{ncomp} format="{fmt}"{offset}>\n').encode() + body
    s += f"\n</DataArray>\n</{group}>\n</Piece>\n</ImageData>\n".encode()
    if appended is not None:
        enc = "base64" if b64app else "raw"
        s += f'<AppendedData encoding="{enc}">\n   _'.encode() + appended + b"\n</AppendedData>\n"
    return s + b"</VTKFile>\n"


def zlib_payload(data, word="<I"):
    block = zlib.compress(data)
    return struct.pack(word[0] + word[1] * 4, 1, len(data), len(data), len(block)) + block


values = struct.unpack("<27h", i16_le)
write("vti", "ascii.vti", vti("ascii", " ".join(str(v) for v in values).encode(), compressor=False))
write("vti", "binary_zlib.vti", vti("binary", base64.b64encode(zlib_payload(i16_le)[:16]) +
                                    base64.b64encode(zlib_payload(i16_le)[16:])))
write("vti", "appended_raw_u64.vti", vti("appended", b"", appended=zlib_payload(i16_le, "<Q"), header="UInt64"))
write("vti", "appended_b64_plain.vti", vti("appended", b"", appended=base64.b64encode(struct.pack("<I", 54) + i16_le),
                                           compressor=False, b64app=True))
write("vti", "binary_big.vti", vti("binary", base64.b64encode(struct.pack(">I", 54) +
                                                              struct.pack(">27h", *values)),
                                   compressor=False, order="BigEndian"))



def lz4_literals(data):
    """An LZ4 block of one literal run, as LZ4 writes incompressible data."""
    n = len(data)
    extra = b"\xff" * ((n - 15) // 255) + bytes([(n - 15) % 255]) if n >= 15 else b""
    return bytes([min(n, 15) << 4]) + extra + data


def lz4_repeat(byte, n):
    """An LZ4 block of n copies of `byte`: one literal, a match at offset 1, and the 5 literals LZ4 ends with."""
    match = n - 6 - 4
    extra = b"\xff" * ((match - 15) // 255) + bytes([(match - 15) % 255]) if match >= 15 else b""
    return bytes([(1 << 4) | min(match, 15)]) + bytes([byte]) + b"\x01\x00" + extra + bytes([5 << 4]) + bytes([byte]) * 5


def blocks_payload(blocks, sizes, word="<I"):
    last = sizes[-1] if len(sizes) > 1 and sizes[-1] != sizes[0] else 0
    return struct.pack(word[0] + word[1] * (3 + len(blocks)), len(blocks), sizes[0], last,
                       *[len(b) for b in blocks]) + b"".join(blocks)


# Two blocks: a full one of 32 bytes and a partial last one of 22.
write("vti", "lz4_appended.vti", vti("appended", b"", appended=blocks_payload(
    [lz4_literals(i16_le[:32]), lz4_literals(i16_le[32:])], [32, 22]), compressor="vtkLZ4DataCompressor"))
write("vti", "lz4_repeat_binary.vti", vti("binary", base64.b64encode(blocks_payload([lz4_repeat(7, 54)], [54])),
                                          compressor="vtkLZ4DataCompressor"))
write("vti", "lzma_binary_u64.vti", vti("binary", base64.b64encode(blocks_payload(
    [lzma.compress(i16_le[:32]), lzma.compress(i16_le[32:])], [32, 22], "<Q")), compressor="vtkLZMADataCompressor",
    header="UInt64"))
write("vti", "cell_data.vti", vti("binary", base64.b64encode(struct.pack("<I", 16) + i16_le[:16]), compressor=False,
                                  group="CellData"))
vectors = struct.pack("<81f", *[0.25 * v for v in range(81)])
write("vti", "vectors_zlib.vti", vti("appended", b"", appended=zlib_payload(vectors), vtype="Float32", components=3))

# --- NRRD encodings and detached data (the fuzz target reads no data files, but parses their names).
nrrd_head = "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 3 3\nendian: little\nencoding: {}\n"
write("nrrd", "ascii_i16.nrrd", (nrrd_head.format("ascii") + "\n" + " ".join(str(v) for v in values) + "\n").encode())
write("nrrd", "hex_i16.nrrd", (nrrd_head.format("hex") + "line skip: 1\n\nskipped line\n" + i16_le.hex()).encode())
write("nrrd", "bzip2_i16.nrrd", (nrrd_head.format("bzip2") + "byte skip: 2\n\n").encode() + bz2.compress(b"xx" + i16_le))
write("nrrd", "list.nhdr", (nrrd_head.format("raw") + "data file: LIST\ns0.raw\ns1.raw\ns2.raw\n").encode())
write("nrrd", "pattern.nhdr", (nrrd_head.format("gzip") + "data file: slice%03d.raw 1 3 1 2\n").encode())

# --- .pvti: the .pvti, then each piece file after a "--piece--" line, in the order the Pieces name them.
pvti_text = ('<?xml version="1.0"?>\n<VTKFile type="PImageData" version="0.1" byte_order="LittleEndian" '
             'header_type="UInt32" compressor="vtkZLibDataCompressor">\n'
             '<PImageData WholeExtent="0 2 0 2 1 3" GhostLevel="0" Origin="1 2 3" Spacing="0.5 1 2">\n'
             '<PPointData Scalars="s"><PDataArray type="Int16" Name="s"/></PPointData>\n'
             '<Piece Extent="0 2 0 2 1 2" Source="a_0.vti"/>\n<Piece Extent="0 2 0 2 2 3" Source="a_1.vti"/>\n'
             '</PImageData>\n</VTKFile>\n').encode()
piece_0 = vti("appended", b"", appended=zlib_payload(i16_le[:36]), extent="0 2 0 2 1 2")
piece_1 = vti("binary", base64.b64encode(struct.pack("<I", 36) + i16_le[18:]), compressor=False, extent="0 2 0 2 2 3")
write("pvti", "two_pieces.pvti", pvti_text + b"\n--piece--\n" + piece_0 + b"\n--piece--\n" + piece_1)
write("pvti", "cell_pieces.pvti", pvti_text.replace(b"PPointData", b"PCellData") + b"\n--piece--\n" +
      vti("ascii", b"1 2 3 4", compressor=False, extent="0 2 0 2 1 2", group="CellData") + b"\n--piece--\n" +
      vti("ascii", b"5 6 7 8", compressor=False, extent="0 2 0 2 2 3", group="CellData"))

# --- legacy .vtk
legacy_head = "# vtk DataFile Version {}\nlamina seed\n{}\nDATASET STRUCTURED_POINTS\nDIMENSIONS 3 3 3\n" \
              "SPACING 0.5 1 2\nORIGIN 1 2 3\n"
write("vtk_legacy", "ascii_51.vtk", (legacy_head.format("5.1", "ASCII") + "CELL_DATA 8\nFIELD FieldData 1\n"
      "c 1 8 double\n0 1 2 3 4 5 6 7\nMETADATA\nINFORMATION 0\n\nPOINT_DATA 27\nSCALARS s short\n"
      "LOOKUP_TABLE default\n" + " ".join(str(v) for v in values) + "\nVECTORS v float\n" +
      " ".join(str(0.5 * v) for v in range(81)) + "\n").encode())
write("vtk_legacy", "binary_42.vtk", legacy_head.format("4.2", "BINARY").encode() + b"POINT_DATA 27\n"
      b"COLOR_SCALARS c 1\n" + bytes(range(27)) + b"\nSCALARS s short 1\nLOOKUP_TABLE default\n" +
      struct.pack(">27h", *values) + b"\nLOOKUP_TABLE t 2\n" + bytes(8) + b"\nFIELD f 2\nNULL_ARRAY\n"
      b"w 2 27 unsigned_char\n" + bytes(54) + b"\n")
write("vtk_legacy", "tensors_ascii.vtk", (legacy_head.format("3.0", "ASCII") + "POINT_DATA 27\nTENSORS t float\n" +
      " ".join("1" for _ in range(243)) + "\nTEXTURE_COORDINATES tc 2 float\n" + " ".join("0" for _ in range(54)) +
      "\nNORMALS n double\n" + " ".join("0.5" for _ in range(81)) + "\n").encode())

# --- raw: 5 parameter bytes (dims - 1 mod 16, type, flags), then the data.
write("raw", "u8_4x4x8", bytes([3, 3, 7, 0, 0]) + u8)
write("raw", "i16_3x3x3", bytes([2, 2, 2, 3, 0]) + i16_le)
write("raw", "f32_be_2x2x2", bytes([1, 1, 1, 6, 1]) + f32_be)

# --- transfer functions (ParaView colour-map presets)
write("transfer_function", "rgb.json", '[{"Name": "ramp", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0, 255, 1, 1, 1],'
      ' "Points": [0, 0, 0.5, 0, 255, 1, 0.5, 0]}]')
write("transfer_function", "lab.json", '{"Name": "bone", "ColorSpace": "Lab", "RGBPoints": [-1000, 0.1, 0.2, 0.3, 0, '
      '0.9, 0.5, 0.1, 3000, 1, 1, 1], "Points": [-1000, 0, 0.5, 0, 400, 0.2, 0.3, 0.8, 3000, 0.9, 0.5, 0],'
      ' "OpacityUnitDistance": 2.5}')
write("transfer_function", "diverging.json", '{"ColorSpace": "Diverging", "RGBPoints": [0, 0.23, 0.299, 0.754, 1, '
      '0.706, 0.016, 0.15], "Points": [0, 0.1, 0.5, 0, 1, 0.6, 0.5, 0]}')
write("transfer_function", "hsv.json", '{"ColorSpace": "HSV", "RGBPoints": [10, 1, 0, 0, 20, 0, 0, 1]}')
# A newline in a quoted name once split the error in two.
write("transfer_function", "colorspace_newline.json", '{"ColorSpace": "L\\nb", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}')

# --- lamina serve's client messages (src/serve/protocol.h)
write("serve_message", "view.json", '{"type": "view", "seq": 3, "interacting": true, "state": {"volume": 1, '
      '"azimuth": 30, "elevation": -20, "zoom": 1.5, "pan": [0.1, -0.2], "perspective": true, "width": 640, '
      '"height": 480, "mode": "slice2d", "rate": 1, "shading": true, "preset": "ct-bone", '
      '"opacity": [0, 0, 100, 0.5, 255, 1], "background": [0.5, 0.5, 0.5], "crosshair": [0.2, 0.4, 0.6]}}')
write("serve_message", "view_defaults.json", '{"type": "view", "state": {}}')
write("serve_message", "mip.json", '{"type": "view", "seq": 9, "state": {"mip": true, "mode": "splat", "preset": "Viridis (matplotlib)"}}')
write("serve_message", "slices.json", '{"type": "slices", "seq": 1, "state": {"volume": 2, "crosshair": [1, 0, 0.5]}}')
write("serve_message", "histogram.json", '{"type": "histogram", "volume": 0, "preset": "default"}')
write("serve_message", "ack.json", '{"type": "ack", "frame": 12}')
write("serve_message", "bad_path.json", '{"type": "view", "state": {"volume": "/etc/passwd"}}')
write("serve_message", "truncated.json", '{"type": "view", "state": {"azimuth": 3')

# --- Zarr metadata: a .zarray, then a .zattrs after a "--zattrs--" line.
zarray = {"zarr_format": 2, "shape": [5, 6, 7], "chunks": [2, 3, 4], "dtype": "<u2", "order": "C",
          "fill_value": 0, "filters": None, "compressor": {"id": "blosc", "cname": "lz4", "clevel": 5, "shuffle": 1},
          "dimension_separator": "."}
ome = {"multiscales": [{"version": "0.4", "axes": [{"name": "t", "type": "time"}, {"name": "c", "type": "channel"}] +
                        [{"name": a, "type": "space", "unit": "micrometer"} for a in "zyx"],
                        "datasets": [{"path": str(n), "coordinateTransformations": [
                            {"type": "scale", "scale": [1, 1, 0.5 * 2**n, 0.25 * 2**n, 0.25 * 2**n]},
                            {"type": "translation", "translation": [0, 0, 1, 2, 3]}]} for n in range(3)],
                        "coordinateTransformations": [{"type": "scale", "scale": [2, 1, 1, 1, 1]}]}]}
write("zarr_metadata", "ome_04", json.dumps(zarray) + "\n--zattrs--\n" + json.dumps(ome))
write("zarr_metadata", "f_order_f8", json.dumps({**zarray, "dtype": ">f8", "order": "F", "fill_value": "NaN",
                                                 "compressor": None}) +
      '\n--zattrs--\n{"multiscales": [{"version": "0.3", "axes": ["z", "y", "x"], "datasets": [{"path": "0"}]}]}')
write("zarr_metadata", "omero_windows", json.dumps(zarray) + "\n--zattrs--\n" + json.dumps({**ome, "omero": {"channels": [
    {"window": {"min": 0, "max": 4095, "start": 100, "end": 900}}, {"window": {"start": 5, "end": 2}},
    {"window": {"min": "low", "max": 1}}, {"label": "DAPI"}]}}))
write("zarr_metadata", "nested_i1", json.dumps({**zarray, "dtype": "|i1", "dimension_separator": "/", "fill_value": -3,
                                                "compressor": {"id": "zstd", "level": 1}}))

# --- Zarr chunks: a .zarray, then one chunk's stored bytes after a "--chunk--" line (numcodecs' own codecs).
import numcodecs  # noqa: E402
import numpy as np  # noqa: E402

chunk = (np.arange(2 * 3 * 4, dtype="<u2") * 257).tobytes()
codecs = {"blosc": numcodecs.Blosc(cname="zstd", shuffle=numcodecs.Blosc.BITSHUFFLE), "zlib": numcodecs.Zlib(),
          "gzip": numcodecs.GZip(), "zstd": numcodecs.Zstd(), "lz4": numcodecs.LZ4(), "bz2": numcodecs.BZ2(),
          "lzma": numcodecs.LZMA()}
for name, codec in codecs.items():
    write("zarr_chunk", name, json.dumps({**zarray, "compressor": codec.get_config()}).encode() + b"\n--chunk--\n" +
          bytes(codec.encode(chunk)))
write("zarr_chunk", "none", json.dumps({**zarray, "compressor": None}).encode() + b"\n--chunk--\n" + chunk)
