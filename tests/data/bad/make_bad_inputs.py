#!/usr/bin/python3
"""Writes lamina's corpus of malformed volume files, next to this script.

Each file must be rejected by read_volume with a bad-input error whose
one-line message starts with the file's path and contains the text listed
for it in manifest.tsv (which this script also writes). Regenerate with
    /usr/bin/python3 tests/data/bad/make_bad_inputs.py
Files named tf_* belong to the transfer-function tests and are left alone.
"""
import base64
import bz2
import lzma
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
manifest = []


def write(name, data, expect):
    if isinstance(data, str):
        data = data.encode()
    assert len(data) < 4096, name
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)
    if expect is not None:
        manifest.append((name, expect))


def gzip_bytes(data):
    c = zlib.compressobj(6, zlib.DEFLATED, 31)
    return c.compress(data) + c.flush()


def nrrd(fields, data=b"", blank=True):
    head = "NRRD0004\n" + "".join(f"{k}: {v}\n" for k, v in fields) + ("\n" if blank else "")
    return head.encode() + data


BASE = [("type", "uint16"), ("dimension", "3"), ("sizes", "4 4 4"), ("spacings", "1 1 1"),
        ("endian", "little"), ("encoding", "raw")]


def with_field(key, value, base=BASE):
    out = [(k, value if k == key else v) for k, v in base]
    if key not in [k for k, _ in base]:
        out.append((key, value))
    return out


u16_ramp = struct.pack("<64H", *range(64))

# --- NRRD
write("nrrd_truncated.nrrd", nrrd(BASE, u16_ramp[:50]), "header promises 128 bytes of voxels, file holds 50")
write("nrrd_truncated_gzip.nrrd", nrrd(with_field("encoding", "gzip"), gzip_bytes(u16_ramp)[:30]), "gzip data holds")
write("nrrd_short_gzip.nrrd", nrrd(with_field("sizes", "8 8 8", with_field("encoding", "gzip")), gzip_bytes(u16_ramp)),
      "header promises 1024 bytes of voxels, gzip data holds 128")
corrupt = bytearray(gzip_bytes(u16_ramp))
corrupt[12:20] = b"\xff" * 8
write("nrrd_corrupt_gzip.nrrd", nrrd(with_field("encoding", "gzip"), bytes(corrupt)), "corrupt gzip data")
write("nrrd_overflow_dims.nrrd", nrrd(with_field("sizes", "2147483647 2147483647 2147483647"), u16_ramp),
      "overflow a 64-bit byte count")
write("nrrd_huge_dims.nrrd", nrrd(with_field("sizes", "100000 100000 100000"), u16_ramp), "header promises 2000000000000000 bytes of voxels, file holds 128")
write("nrrd_dim_too_large.nrrd", nrrd(with_field("sizes", "4294967296 1 1"), u16_ramp), "is too large")
write("nrrd_zero_dim.nrrd", nrrd(with_field("sizes", "0 4 4"), u16_ramp), "must all be positive")
write("nrrd_negative_dim.nrrd", nrrd(with_field("sizes", "4 -4 4"), u16_ramp), "must all be positive")
write("nrrd_zero_spacing.nrrd", nrrd(with_field("spacings", "1 0 1"), u16_ramp), "must be finite and positive")
write("nrrd_negative_spacing.nrrd", nrrd(with_field("spacings", "-1 1 1"), u16_ramp), "must be finite and positive")
write("nrrd_nan_spacing.nrrd", nrrd(with_field("spacings", "nan 1 1"), u16_ramp), "must be finite and positive")
write("nrrd_zero_direction.nrrd",
      nrrd([(k, v) for k, v in BASE if k != "spacings"] + [("space directions", "(1,0,0) (0,0,0) (0,0,1)")], u16_ramp),
      "must be finite and positive")
write("nrrd_bad_direction.nrrd",
      nrrd([(k, v) for k, v in BASE if k != "spacings"] + [("space directions", "(1,0) (0,1,0) (0,0,1)")], u16_ramp),
      "expected 3 components")
write("nrrd_unknown_type.nrrd", nrrd(with_field("type", "quaternion"), u16_ramp), "unsupported NRRD type")
write("nrrd_int64_type.nrrd", nrrd(with_field("type", "int64"), u16_ramp), "unsupported NRRD type")
write("nrrd_dimension4.nrrd", nrrd(with_field("dimension", "4"), u16_ramp), "is not 3")
write("nrrd_sizes_2d.nrrd", nrrd(with_field("sizes", "4 4"), u16_ramp), "sizes must list 3 values")
write("nrrd_bad_magic.nrrd", b"NRRX0004\n" + nrrd(BASE, u16_ramp)[9:], "not a NRRD file")
write("nrrd_no_data.nrrd", nrrd(BASE, blank=False), "no blank line ends the header")
write("nrrd_malformed_line.nrrd", nrrd(BASE[:2] + [("sizes", "4 4 4")], u16_ramp).replace(b"sizes: ", b"sizes="),
      "malformed header line")
write("nrrd_unknown_encoding.nrrd", nrrd(with_field("encoding", "zstd"), u16_ramp), "unsupported encoding")
write("nrrd_bad_endian.nrrd", nrrd(with_field("endian", "middle"), u16_ramp), "is not little or big")
write("nrrd_line_skip_past_end.nrrd", nrrd(with_field("line skip", "200"), u16_ramp), "line skip 200 passes the end")
write("nrrd_line_skip_negative.nrrd", nrrd(with_field("line skip", "-2"), u16_ramp), "is not an integer >= 0")
bz_ramp = bz2.compress(u16_ramp)
write("nrrd_truncated_bzip2.nrrd", nrrd(with_field("encoding", "bzip2"), bz_ramp[:40]), "bzip2 data holds")
write("nrrd_short_bzip2.nrrd", nrrd(with_field("sizes", "8 8 8", with_field("encoding", "bzip2")), bz_ramp),
      "header promises 1024 bytes of voxels, bzip2 data holds 128")
bad_bz = bytearray(bz_ramp)
bad_bz[20:40] = b"\x55" * 20
write("nrrd_corrupt_bzip2.nrrd", nrrd(with_field("encoding", "bzip2"), bytes(bad_bz)), "corrupt bzip2 data")
write("nrrd_bzip2_garbage.nrrd", nrrd(with_field("encoding", "bz2"), u16_ramp), "corrupt bzip2 data")
ascii_ramp = " ".join(str(v) for v in range(64)).encode()
write("nrrd_ascii_too_few.nrrd", nrrd(with_field("encoding", "ascii"), ascii_ramp[:40]), "expected 64 values, got")
write("nrrd_ascii_bad_number.nrrd", nrrd(with_field("encoding", "ascii"), b"1 2 x3 " + ascii_ramp), "bad number 'x3'")
write("nrrd_ascii_out_of_range.nrrd", nrrd(with_field("encoding", "ascii"), b"70000 " * 64), "does not fit u16")
write("nrrd_ascii_nan.nrrd", nrrd(with_field("type", "float", with_field("encoding", "text")), b"nan " + b"1 " * 63),
      "voxel 0 is NaN")
hex_ramp = u16_ramp.hex().encode()
write("nrrd_hex_short.nrrd", nrrd(with_field("encoding", "hex"), hex_ramp[:100]),
      "header promises 128 bytes of voxels, file holds 50")
write("nrrd_hex_bad_digit.nrrd", nrrd(with_field("encoding", "hex"), b"00g1" + hex_ramp), "'g' at offset 2 is not a hex digit")
write("nrrd_byte_skip_minus_one_ascii.nrrd", nrrd(with_field("byte skip", "-1", with_field("encoding", "ascii")), ascii_ramp),
      "byte skip -1 is only allowed with raw encoding")
write("nrrd_byte_skip_past_end.nrrd", nrrd(with_field("byte skip", "100"), u16_ramp), "header promises 128 bytes")
nan_f32 = struct.pack("<64f", *([0.5] * 10 + [float("nan")] + [0.25] * 53))
write("nrrd_nan.nrrd", nrrd(with_field("type", "float"), nan_f32), "voxel 10 is NaN")
inf_f64 = struct.pack("<64d", *([0.5] * 3 + [float("inf")] + [0.25] * 60))
write("nrrd_inf_f64.nrrd", nrrd(with_field("type", "double"), inf_f64), "voxel 3 is infinite")
write("nrrd_f64_beyond_f32.nrrd", nrrd(with_field("type", "double"), struct.pack("<64d", *([1e300] * 64))),
      "does not fit f32")
write("nrrd_missing_data_file.nhdr", nrrd(BASE + [("data file", "does_not_exist.raw")], blank=False), "not found")
write("nrrd_detached_short.data", u16_ramp[:64], None)
write("nrrd_detached_short.nhdr", nrrd(BASE + [("data file", "nrrd_detached_short.data")], blank=False),
      "data file 'nrrd_detached_short.data' holds 64")
write("nrrd_pattern_missing_file.nhdr", nrrd(BASE + [("data file", "slice%03d.raw 1 4 1")], blank=False),
      "data file 'slice001.raw' not found")
write("nrrd_pattern_bad_conversion.nhdr", nrrd(BASE + [("data file", "slice%s.raw 1 4 1")], blank=False),
      "must hold one integer conversion")
write("nrrd_pattern_two_conversions.nhdr", nrrd(BASE + [("data file", "s%d_%d.raw 1 4 1")], blank=False),
      "must hold one integer conversion")
write("nrrd_pattern_wrong_way.nhdr", nrrd(BASE + [("data file", "s%d.raw 4 1 1")], blank=False),
      "does not give min, max and a step towards max")
write("nrrd_pattern_huge.nhdr", nrrd(BASE + [("data file", "s%d.raw 0 4000000000 1")], blank=False),
      "does not give min, max and a step towards max")
write("nrrd_pattern_file_count.nhdr", nrrd(BASE + [("data file", "nrrd_slice_%d.data 0 2 1")], blank=False),
      "3 files named, the sizes need 4")
write("nrrd_list_subdim.nhdr", nrrd(BASE + [("data file", "LIST 4")], blank=False) + b"nrrd_slice_0.data\n",
      "sub-dimension must be 1, 2 or 3")
for n in range(4):
    write(f"nrrd_slice_{n}.data", u16_ramp[32 * n:32 * n + (32 if n < 3 else 20)], None)
write("nrrd_list_short_slice.nhdr",
      nrrd(BASE + [("data file", "LIST")], blank=False) + b"".join(f"nrrd_slice_{n}.data\n".encode() for n in range(4)),
      "header promises 32 bytes of voxels, data file 'nrrd_slice_3.data' holds 20")
write("nrrd_list_subdim3_short.nhdr",
      nrrd(BASE + [("data file", "LIST 3")], blank=False) + b"".join(f"nrrd_slice_{n}.data\n".encode() for n in range(4)),
      "header promises 32 bytes of voxels, data file 'nrrd_slice_3.data' holds 20")
write("nrrd_list_subdim3_uneven.nhdr",
      nrrd(BASE + [("data file", "LIST 3")], blank=False) + b"".join(f"nrrd_slice_{n}.data\n".encode() for n in range(3)),
      "3 files do not divide the 4 slices")
write("nrrd_pattern_short_slice.nhdr", nrrd(BASE + [("data file", "nrrd_slice_%d.data 0 3 1 2")], blank=False),
      "data file 'nrrd_slice_3.data' holds 20")


# --- NIfTI
def nifti1(dims=(4, 4, 4), datatype=512, bitpix=16, pixdim=(1, 1, 1, 1), vox_offset=352.0, magic=b"n+1\0",
           sform_code=0, srow=((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0)), dim0=3, extra_dims=(1, 1, 1, 1), endian="<"):
    h = bytearray(352)
    struct.pack_into(endian + "i", h, 0, 348)
    struct.pack_into(endian + "8h", h, 40, dim0, *dims, *extra_dims)
    struct.pack_into(endian + "hh", h, 70, datatype, bitpix)
    struct.pack_into(endian + "4f", h, 76, *pixdim)
    struct.pack_into(endian + "f", h, 108, vox_offset)
    struct.pack_into(endian + "h", h, 254, sform_code)
    for r in range(3):
        struct.pack_into(endian + "4f", h, 280 + 16 * r, *srow[r])
    h[344:348] = magic
    return bytes(h)


def nifti2(dims=(4, 4, 4), datatype=512, bitpix=16, pixdim=(1, 1, 1, 1)):
    h = bytearray(544)
    struct.pack_into("<i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    struct.pack_into("<hh", h, 12, datatype, bitpix)
    struct.pack_into("<8q", h, 16, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<4d", h, 104, *pixdim)
    struct.pack_into("<q", h, 168, 544)
    return bytes(h)


write("nifti_truncated.nii", nifti1() + u16_ramp[:100], "header promises 128 bytes of voxels at offset 352, file holds 100")
write("nifti_truncated_header.nii", nifti1()[:200], "less than a NIfTI header")
write("nifti2_truncated_header.nii", nifti2()[:400], "less than the 540-byte NIfTI-2 header")
write("nifti_huge_dims.nii", nifti1(dims=(32767, 32767, 32767)) + u16_ramp, "header promises 70362301923326 bytes of voxels at offset 352, file holds 128")
write("nifti2_overflow_dims.nii", nifti2(dims=(2147483647, 2147483647, 2147483647)) + u16_ramp,
      "overflow a 64-bit byte count")
write("nifti2_dim_too_large.nii", nifti2(dims=(1 << 40, 1, 1)) + u16_ramp, "is too large")
write("nifti_zero_dim.nii", nifti1(dims=(4, 0, 4)) + u16_ramp, "must all be positive")
write("nifti_negative_dim.nii", nifti1(dims=(-4, 4, 4)) + u16_ramp, "must all be positive")
write("nifti_zero_pixdim.nii", nifti1(pixdim=(1, 1, 0, 1)) + u16_ramp, "pixdim[2] = 0.000000 must be positive")
write("nifti_negative_pixdim.nii", nifti1(pixdim=(1, 1, 1, -2)) + u16_ramp, "pixdim[3] = -2.000000 must be positive")
write("nifti_nan_pixdim.nii", nifti1(pixdim=(1, float("nan"), 1, 1)) + u16_ramp, "must be positive")
write("nifti_degenerate_sform.nii",
      nifti1(sform_code=1, srow=((1, 0, 0, 0), (0, 0, 0, 0), (0, 0, 1, 0))) + u16_ramp, "must be finite and positive")
write("nifti_unknown_type.nii", nifti1(datatype=1792, bitpix=128) + u16_ramp, "unsupported NIfTI datatype 1792")
write("nifti_rgb_type.nii", nifti1(datatype=128, bitpix=24) + u16_ramp, "unsupported NIfTI datatype 128")
write("nifti_bad_magic.nii", nifti1(magic=b"xyz\0") + u16_ramp, "bad NIfTI-1 magic")
write("nifti_two_file.nii", nifti1(magic=b"ni1\0") + u16_ramp, "two-file NIfTI")
write("nifti_not_nifti.nii", b"\x00\x01\x02\x03" * 100, "not a NIfTI file")
write("nifti_vox_offset_past_end.nii", nifti1(vox_offset=1e6) + u16_ramp, "at offset 1000000")
write("nifti_vox_offset_inside_header.nii", nifti1(vox_offset=100.0) + u16_ramp, "vox_offset")
write("nifti_vox_offset_nan.nii", nifti1(vox_offset=float("nan")) + u16_ramp, "vox_offset")
write("nifti_4d.nii", nifti1(dim0=4, extra_dims=(3, 1, 1, 1)) + u16_ramp * 3, "one time point")
write("nifti_2d.nii", nifti1(dim0=2) + u16_ramp, "lamina reads 3-D volumes")
write("nifti_nan.nii", nifti1(datatype=16, bitpix=32) + nan_f32, "voxel 10 is NaN")
write("nifti_big_endian_nan.nii",
      nifti1(datatype=16, bitpix=32, endian=">") + struct.pack(">64f", *([1.0] * 63 + [float("-inf")])),
      "voxel 63 is infinite")
good = nifti1() + u16_ramp
write("nifti_truncated_gzip.nii.gz", gzip_bytes(good)[:-60], "gzip data holds")
bad_gz = bytearray(gzip_bytes(good))
bad_gz[14:40] = b"\x55" * 26
write("nifti_corrupt_gzip.nii.gz", bytes(bad_gz), "corrupt gzip data")
write("nifti_gzip_garbage.nii.gz", b"\x1f\x8b\x08\x00" + b"\xff" * 60, "corrupt gzip data")


# --- VTI
def vti(data_array, extent="0 3 0 3 0 3", spacing="1 1 1", compressor=True, header="UInt32", appended=None,
        array_type="UInt16", fmt="binary", extra="", data="PointData"):
    if compressor is True:
        compressor = "vtkZLibDataCompressor"
    comp = f' compressor="{compressor}"' if compressor else ""
    s = (f'<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
         f'header_type="{header}"{comp}>\n<ImageData WholeExtent="{extent}" Origin="0 0 0" Spacing="{spacing}">\n'
         f'<Piece Extent="{extent}">\n<{data} Scalars="v">\n'
         f'<DataArray type="{array_type}" Name="v" format="{fmt}"{extra}>\n')
    s = s.encode() + data_array + f"\n</DataArray>\n</{data}>\n</Piece>\n</ImageData>\n".encode()
    if appended is not None:
        s += b'<AppendedData encoding="raw">\n_' + appended + b"\n</AppendedData>\n"
    return s + b"</VTKFile>\n"


def zblocks(data, word="<I", corrupt=False):
    block = zlib.compress(data)
    if corrupt:
        block = block[:2] + b"\xde\xad\xbe\xef" * 4 + block[18:]
    return struct.pack(word[0] + word[1] * 4, 1, len(data), len(data), len(block)) + block


def b64(data):
    return base64.b64encode(data)


write("vti_corrupt_zlib.vti", vti(b64(zblocks(u16_ramp, corrupt=True))), "corrupt zlib block 0")
write("vti_corrupt_zlib_appended.vti",
      vti(b"", fmt="appended", extra=' offset="0"', header="UInt64", appended=zblocks(u16_ramp, "<Q", corrupt=True)),
      "corrupt zlib block 0")
write("vti_short_zlib_block.vti", vti(b64(struct.pack("<4I", 1, 128, 128, 20) + zlib.compress(u16_ramp[:64])[:20])),
      "zlib block 0 holds")
write("vti_invalid_base64.vti", vti(b"AAAA!!!!BBBB"), "invalid base64 character '!'")
write("vti_base64_bad_padding.vti", vti(b"A===", compressor=False), "invalid base64")
write("vti_truncated_appended.vti",
      vti(b"", fmt="appended", extra=' offset="0"', compressor=False, appended=struct.pack("<I", 128) + u16_ramp[:40]),
      "its header needs 132")
write("vti_appended_offset_past_end.vti",
      vti(b"", fmt="appended", extra=' offset="5000"', compressor=False, appended=struct.pack("<I", 128) + u16_ramp),
      "outside the")
write("vti_no_appended_data.vti", vti(b"", fmt="appended", extra=' offset="0"'), "has no AppendedData")
write("vti_header_size_mismatch.vti", vti(b64(struct.pack("<I", 64) + u16_ramp[:64]), compressor=False),
      "header says 64 bytes, the array needs 128")
write("vti_block_count_lies.vti", vti(b64(struct.pack("<4I", 0xFFFFFFF0, 128, 0, 10) + b"x" * 10)),
      "blocks, more than")
write("vti_blocks_do_not_add_up.vti", vti(b64(struct.pack("<4I", 1, 32768, 100, 10) + b"x" * 10)),
      "does not give the 128 bytes")
write("vti_overflow_extent.vti", vti(b"", extent="0 2147483646 0 2147483646 0 2147483646"),
      "overflow a 64-bit byte count")
write("vti_huge_extent.vti", vti(b"", extent="0 99999 0 99999 0 99999"), "more than the limit")
write("vti_zero_extent.vti", vti(b"", extent="0 -1 0 3 0 3"), "must all be positive")
write("vti_negative_extent.vti", vti(b"", extent="0 3 0 -7 0 3"), "must all be positive")
write("vti_zero_spacing.vti", vti(b"", spacing="1 1 0"), "must be finite and positive")
write("vti_negative_spacing.vti", vti(b"", spacing="1 -0.5 1"), "must be finite and positive")
write("vti_unknown_type.vti", vti(b"", array_type="Int64"), "unsupported DataArray type 'Int64'")
write("vti_unknown_header_type.vti", vti(b"", header="UInt16"), "header_type 'UInt16'")
write("vti_unknown_compressor.vti", vti(b"").replace(b"vtkZLibDataCompressor", b"vtkZstdDataCompressor"),
      "is not supported")
write("vti_nan_ascii.vti", vti(b"1 2 nan " + b"0 " * 61, array_type="Float32", fmt="ascii"), "voxel 2 is NaN")
write("vti_ascii_too_few.vti", vti(b"1 2 3", fmt="ascii"), "expected 64 values, got 3")
write("vti_ascii_out_of_range.vti", vti(b"70000 " * 64, fmt="ascii"), "does not fit u16")
write("vti_malformed_xml.vti", b'<?xml version="1.0"?>\n<VTKFile type="ImageData"><ImageData WholeExtent="0 1 0 1 0 1">\n'
      b"<Piece><PointData><DataArray", "malformed XML")
write("vti_not_image_data.vti", vti(b"").replace(b'type="ImageData"', b'type="PolyData"', 1), "is not ImageData")
write("vti_no_data_array.vti", vti(b"").replace(b"<PointData", b"<FieldData").replace(b"</PointData", b"</FieldData"),
      "no data array in PointData or CellData")
# Cell data: 3 x 3 x 3 cells of the 4 x 4 x 4 points, so 54 bytes, not the 128 of point data.
write("vti_cell_data_as_points.vti", vti(b64(struct.pack("<I", 128) + u16_ramp), compressor=False, data="CellData"),
      "header says 128 bytes, the array needs 54")
write("vti_vector_array_short.vti", vti(b64(struct.pack("<I", 128) + u16_ramp), compressor=False,
                                        extra=' NumberOfComponents="3"'), "header says 128 bytes, the array needs 384")
write("vti_zero_components.vti", vti(b"", extra=' NumberOfComponents="0"'), "has no components")
write("vti_piece_outside_whole.vti", vti(b"").replace(b'<Piece Extent="0 3 0 3 0 3"', b'<Piece Extent="0 3 0 3 0 4"'),
      "Piece Extent is not inside WholeExtent")


def vtk_blocks(blocks, sizes, word="<I"):
    """A vtk*DataCompressor header (the last block full when sizes are equal) and the blocks."""
    last = sizes[-1] if len(sizes) > 1 and sizes[-1] != sizes[0] else 0
    head = struct.pack(word[0] + word[1] * (3 + len(blocks)), len(blocks), sizes[0], last, *[len(b) for b in blocks])
    return head + b"".join(blocks)


def lz4_literals(data):
    """An LZ4 block of one literal run (what LZ4 writes for incompressible data)."""
    n = len(data)
    token = min(n, 15) << 4
    extra = b""
    if n >= 15:
        rest = n - 15
        extra = b"\xff" * (rest // 255) + bytes([rest % 255])
    return bytes([token]) + extra + data


write("vti_lz4_truncated.vti", vti(b64(vtk_blocks([lz4_literals(u16_ramp)[:60]], [128])[:70]), compressor="vtkLZ4DataCompressor"),
      "its header needs")
write("vti_lz4_corrupt.vti", vti(b64(vtk_blocks([b"\x0f\x01\x00\x00" + b"\x00" * 4], [128])), compressor="vtkLZ4DataCompressor"),
      "corrupt LZ4 block 0")
write("vti_lz4_short_block.vti", vti(b64(vtk_blocks([lz4_literals(u16_ramp[:100])], [128])), compressor="vtkLZ4DataCompressor"),
      "LZ4 block 0 holds")
write("vti_lz4_ratio.vti", vti(b64(vtk_blocks([b"\x00"], [1 << 20])), compressor="vtkLZ4DataCompressor",
                               extent="0 1023 0 511 0 0"), "too few to decompress to")
xz_ramp = lzma.compress(u16_ramp, format=lzma.FORMAT_XZ)
write("vti_lzma_truncated.vti", vti(b64(vtk_blocks([xz_ramp[:40]], [128])), compressor="vtkLZMADataCompressor"),
      "xz block 0 holds")
bad_xz = bytearray(xz_ramp)
bad_xz[30:50] = b"\x33" * 20
write("vti_lzma_corrupt.vti", vti(b64(vtk_blocks([bytes(bad_xz)], [128])), compressor="vtkLZMADataCompressor"),
      "corrupt xz block 0")
write("vti_lzma_not_xz.vti", vti(b64(vtk_blocks([zlib.compress(u16_ramp)], [128])), compressor="vtkLZMADataCompressor"),
      "corrupt xz block 0 (xz: not an xz stream)")

# --- .pvti: piece files are named .data so that the corpus check does not read them alone.
def pvti(pieces, whole="0 3 0 3 0 3", root="PImageData", arrays='<PDataArray type="UInt16" Name="v"/>'):
    s = (f'<?xml version="1.0"?>\n<VTKFile type="{root}" version="0.1" byte_order="LittleEndian" header_type="UInt32">\n'
         f'<PImageData WholeExtent="{whole}" GhostLevel="0" Origin="0 0 0" Spacing="1 1 1">\n'
         f'<PPointData Scalars="v">{arrays}</PPointData>\n')
    s += "".join(f'<Piece Extent="{e}" Source="{src}"/>\n' for e, src in pieces)
    return s + "</PImageData>\n</VTKFile>\n"


def piece_vti(extent, values, whole=None):
    data = struct.pack("<I", 2 * len(values)) + struct.pack(f"<{len(values)}H", *values)
    return vti(b64(data), extent=extent, compressor=False).replace(
        f'WholeExtent="{extent}"'.encode(), f'WholeExtent="{whole or extent}"'.encode())


write("pvti_piece_low.data", piece_vti("0 3 0 3 0 1", range(32)), None)
write("pvti_piece_high.data", piece_vti("0 3 0 3 2 3", range(32, 64)), None)
write("pvti_piece_short.data", piece_vti("0 3 0 3 2 3", range(32, 64))[:300], None)
write("pvti_missing_piece.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data"), ("0 3 0 3 2 3", "no_such_piece.vti")]),
      "in piece")
write("pvti_uncovered.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data")]), "the pieces do not cover the whole extent")
write("pvti_gap.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data"), ("0 3 0 3 0 1", "pvti_piece_low.data")]),
      "the pieces do not cover the whole extent")
write("pvti_extent_lies.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data"), ("0 3 0 3 1 3", "pvti_piece_high.data")]),
      "holds another Extent than the .pvti gives")
write("pvti_truncated_piece.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data"), ("0 3 0 3 2 3", "pvti_piece_short.data")]),
      "in piece")
write("pvti_not_pimage.pvti", pvti([], root="ImageData"), "is not PImageData")
write("pvti_no_pieces.pvti", pvti([]), "no Piece element")
write("pvti_piece_outside.pvti", pvti([("0 3 0 3 0 9", "pvti_piece_low.data")]), "not inside WholeExtent")
write("pvti_no_source.pvti", pvti([("0 3 0 3 0 3", "")]), "a Piece has no Source file")
write("pvti_type_lies.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data"), ("0 3 0 3 2 3", "pvti_piece_high.data")],
                                  arrays='<PDataArray type="Float32" Name="v"/>'),
      "the .pvti says 'Float32'")
write("pvti_huge.pvti", pvti([("0 3 0 3 0 1", "pvti_piece_low.data")], whole="0 99999 0 99999 0 99999"),
      "more than the limit")

# --- legacy .vtk
def legacy(body, mode="BINARY", dims="4 4 4", head="# vtk DataFile Version 3.0"):
    return (f"{head}\nlamina bad input\n{mode}\nDATASET STRUCTURED_POINTS\nDIMENSIONS {dims}\n"
            f"SPACING 1 1 1\nORIGIN 0 0 0\n").encode() + body


u16_be = struct.pack(">64H", *range(64))
write("vtk_truncated_binary.vtk", legacy(b"POINT_DATA 64\nSCALARS v unsigned_short\nLOOKUP_TABLE default\n" + u16_be[:90]),
      "array 'v' needs 128 bytes, the file holds 90")
write("vtk_ascii_too_few.vtk", legacy(b"POINT_DATA 64\nSCALARS v unsigned_short 1\nLOOKUP_TABLE default\n1 2 3\n",
                                      mode="ASCII"), "holds fewer than its 64 values")
write("vtk_ascii_out_of_range.vtk", legacy(b"POINT_DATA 64\nSCALARS v unsigned_char\n" + b"300 " * 64, mode="ASCII"),
      "does not fit u8")
write("vtk_bad_magic.vtk", b"# not vtk\n" + legacy(b"")[27:], "not a legacy VTK file")
write("vtk_bad_mode.vtk", legacy(b"", mode="TEXT"), "is not ASCII or BINARY")
write("vtk_unstructured.vtk", legacy(b"").replace(b"STRUCTURED_POINTS", b"UNSTRUCTURED_GRID"), "is not STRUCTURED_POINTS")
write("vtk_point_count.vtk", legacy(b"POINT_DATA 60\nSCALARS v unsigned_short\n" + u16_be), "60 is not the 64 points")
write("vtk_cell_count.vtk", legacy(b"CELL_DATA 64\nSCALARS v unsigned_short\n" + u16_be), "64 is not the 27 cells")
write("vtk_zero_dims.vtk", legacy(b"POINT_DATA 0\n", dims="0 4 4"), "must all be positive")
write("vtk_huge_dims.vtk", legacy(b"POINT_DATA 1\n", dims="100000 100000 100000"), "more than the limit")
write("vtk_unknown_keyword.vtk", legacy(b"POINT_DATA 64\nSPLINES v\n"), "unknown keyword 'SPLINES'")
write("vtk_bit_type.vtk", legacy(b"POINT_DATA 64\nSCALARS v bit\n" + b"\0" * 8), "unsupported type 'bit'")
write("vtk_long_type.vtk", legacy(b"POINT_DATA 64\nSCALARS v long\n" + b"\0" * 512), "unsupported type 'long'")
write("vtk_no_arrays.vtk", legacy(b"POINT_DATA 64\n"), "no data array")
write("vtk_scalars_outside_section.vtk", legacy(b"SCALARS v unsigned_short\n" + u16_be), "SCALARS before POINT_DATA")
write("vtk_nan.vtk", legacy(b"POINT_DATA 64\nSCALARS v float\n" + b"1 " * 5 + b"nan " + b"1 " * 58, mode="ASCII"),
      "voxel 5 is NaN")
write("vtk_field_short.vtk", legacy(b"POINT_DATA 64\nFIELD FieldData 1\nv 1 64 unsigned_short\n" + u16_be[:100]),
      "the file holds 100")
write("vtk_vector_magnitude_inf.vtk", legacy(b"POINT_DATA 64\nVECTORS v double\n" + struct.pack(">192d", *([1e300] * 192))),
      "is not a finite f32")

# --- raw: the test reads these with the dims and type in the name (after "__").
write("raw_too_short__4x4x4_u16.raw", u16_ramp[:-2], "needs 128 bytes, file holds 126 (too short)")
write("raw_too_long__4x4x4_u16.raw", u16_ramp + b"\0", "needs 128 bytes, file holds 129 (too long)")
write("raw_nan__4x4x4_f32.raw", nan_f32[:256], "voxel 10 is NaN")
write("raw_zero_dim__0x4x4_u8.raw", b"", "must all be positive")

# --- dispatch
write("unknown_format.xyz", b"not a volume", "unknown volume format")

with open(os.path.join(HERE, "manifest.tsv"), "w") as f:
    f.write("# file\texpected text in the error message (written by make_bad_inputs.py)\n")
    for name, expect in manifest:
        f.write(f"{name}\t{expect}\n")
