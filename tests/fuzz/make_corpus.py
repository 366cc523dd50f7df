#!/usr/bin/python3
"""Writes the fuzzers' seed corpora (corpus/<target>/): a few small valid
inputs per target, covering each reader's main branches. Regenerate with
    /usr/bin/python3 tests/fuzz/make_corpus.py
"""
import base64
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
def vti(fmt, body, appended=None, compressor=True, header="UInt32", order="LittleEndian", vtype="Int16", b64app=False):
    comp = ' compressor="vtkZLibDataCompressor"' if compressor else ""
    offset = ' offset="0"' if fmt == "appended" else ""
    s = (f'<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="{order}" header_type="{header}"'
         f'{comp}>\n<ImageData WholeExtent="0 2 0 2 1 3" Origin="1 2 3" Spacing="0.5 1 2" '
         f'Direction="0 -1 0 1 0 0 0 0 1">\n<Piece Extent="0 2 0 2 1 3">\n<PointData Scalars="s">\n'
         f'<DataArray type="{vtype}" Name="s" format="{fmt}"{offset}>\n').encode() + body
    s += b"\n</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n"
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
# Issue 19's finding: a newline in a quoted name once split the error in two.
write("transfer_function", "colorspace_newline.json", '{"ColorSpace": "L\\nb", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}')
