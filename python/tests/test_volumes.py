# numpy volumes of every voxel type equal the file readers' volumes, without a copy where the layout allows.
import numpy as np
import pytest

import lamina

NRRD_TYPES = {"uint8": "uchar", "int8": "signed char", "uint16": "ushort", "int16": "short",
              "uint32": "uint", "int32": "int", "float32": "float", "float64": "double"}


def pattern(dtype, shape=(5, 6, 7)):
    """Values spread over the type's range, all distinct along x, so an axis mix-up shows."""
    z, y, x = np.meshgrid(*map(np.arange, shape), indexing="ij")
    n = (x + 7 * y + 43 * z).astype(np.float64)
    dt = np.dtype(dtype)
    if dt.kind == "f":
        return (n * 0.37 - 20.5).astype(dt)
    info = np.iinfo(dt)
    return (info.min + (n / n.max()) * (float(info.max) - float(info.min))).astype(dt)


def write_nrrd(path, array, spacing, origin, direction, big_endian=False):
    dt = array.dtype.newbyteorder(">" if big_endian else "<")
    axes = [tuple(np.asarray(direction)[:, c] * spacing[c]) for c in range(3)]
    header = (f"NRRD0004\ntype: {NRRD_TYPES[array.dtype.name]}\ndimension: 3\nspace dimension: 3\n"
              f"sizes: {array.shape[2]} {array.shape[1]} {array.shape[0]}\n"
              f"space directions: {' '.join('(%r,%r,%r)' % a for a in axes)}\n"
              f"space origin: ({origin[0]!r},{origin[1]!r},{origin[2]!r})\n"
              f"endian: {'big' if big_endian else 'little'}\nencoding: raw\n\n")
    with open(path, "wb") as f:
        f.write(header.encode() + array.astype(dt).tobytes())


def rotation(angle_deg):
    a = np.radians(angle_deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


@pytest.mark.parametrize("dtype", ["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32"])
def test_numpy_volume_equals_file_reader(tmp_path, dtype):
    array = pattern(dtype)
    spacing, origin, direction = (0.5, 1.25, 2.0), (-3.0, 4.5, 10.0), rotation(30)
    write_nrrd(tmp_path / "v.nrrd", array, spacing, origin, direction)
    from_file = lamina.read_volume(str(tmp_path / "v.nrrd"))
    volume = lamina.Volume(array, spacing=spacing, origin=origin, direction=direction)
    assert volume.shares_memory and np.shares_memory(volume.array, array), "a C-contiguous array is not copied"
    assert volume.dtype == from_file.dtype == dtype
    assert volume.dims == from_file.dims == (7, 6, 5) and volume.shape == array.shape
    assert volume.voxel_sha256() == from_file.voxel_sha256()
    assert from_file.mapped and from_file.shares_memory and not volume.mapped, "a raw NRRD is a view of its file"
    assert volume.data_range == from_file.data_range
    np.testing.assert_allclose(volume.spacing, from_file.spacing, rtol=1e-14)
    np.testing.assert_allclose(volume.origin, from_file.origin, atol=1e-12)
    np.testing.assert_allclose(volume.direction, from_file.direction, atol=1e-14)
    np.testing.assert_array_equal(volume.array, array)
    a = lamina.reference(volume, width=24, height=24, azimuth=35, elevation=20)
    b = lamina.reference(from_file, width=24, height=24, azimuth=35, elevation=20)
    assert a[..., 3].max() > 0.01
    assert np.abs(a - b).max() <= 1e-12


@pytest.mark.parametrize("dtype", ["uint16", "int32", "float32"])
def test_big_endian_and_strided_arrays_are_copied_correctly(tmp_path, dtype):
    array = pattern(dtype, (4, 5, 12))
    write_nrrd(tmp_path / "be.nrrd", array, (1, 1, 1), (0, 0, 0), np.eye(3), big_endian=True)
    swapped = array.astype(array.dtype.newbyteorder(">"))
    volume = lamina.Volume(swapped)
    assert not volume.shares_memory and volume.notes
    assert volume.voxel_sha256() == lamina.read_volume(str(tmp_path / "be.nrrd")).voxel_sha256()
    strided = array[:, ::2, ::3]
    copied = lamina.Volume(strided)
    assert not copied.shares_memory
    np.testing.assert_array_equal(copied.array, strided)


def test_float64_and_bool_are_converted():
    f64 = pattern("float64")
    volume = lamina.Volume(f64)
    assert volume.dtype == "float32" and "float64 converted to float32" in volume.notes
    np.testing.assert_array_equal(volume.array, f64.astype(np.float32))
    assert lamina.Volume(np.ones((2, 2, 2), dtype=bool)).dtype == "uint8"


def test_volume_keeps_the_array_alive():
    volume = lamina.Volume(pattern("int16"))
    import gc
    gc.collect()
    np.testing.assert_array_equal(volume.array, pattern("int16"))


def test_read_volume_raw_and_phantom(tmp_path):
    array = pattern("uint16")
    (tmp_path / "v.raw").write_bytes(array.tobytes())
    volume = lamina.read_volume(str(tmp_path / "v.raw"), raw_dims=(7, 6, 5), raw_type="u16", raw_spacing=(1, 2, 3))
    np.testing.assert_array_equal(volume.array, array)
    assert volume.spacing == (1, 2, 3)
    assert lamina.read_volume("phantom:box").source == "box"
