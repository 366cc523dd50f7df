# OME-Zarr and HDF5 through the module: read_volume with level, channel and
# time on files zarr-python and h5py write, and lamina.convert read back by zarr-python.
import json

import numpy as np
import pytest

import lamina

zarr = pytest.importorskip("zarr")
h5py = pytest.importorskip("h5py")


def test_read_volume_reads_ome_zarr_levels_channels_and_times(tmp_path):
    data = np.arange(2 * 3 * 6 * 5 * 4, dtype=np.uint16).reshape(2, 3, 6, 5, 4)
    path = str(tmp_path / "image.zarr")
    group = zarr.open_group(path, mode="w")
    group.create_dataset("0", data=data, chunks=(1, 2, 4, 4, 4))
    group.create_dataset("1", data=data[:, :, ::2, ::2, ::2], chunks=(1, 1, 2, 2, 2))
    group.attrs["multiscales"] = [{"version": "0.4", "axes": [{"name": "t", "type": "time"}, {
        "name": "c", "type": "channel"}] + [{"name": a, "type": "space"} for a in "zyx"], "datasets": [
        {"path": str(n), "coordinateTransformations": [{"type": "scale", "scale": [1, 1, 3.0 * 2**n, 2.0 * 2**n, 2**n]},
                                                        {"type": "translation", "translation": [0, 0, 5, 6, 7]}]}
        for n in range(2)]}]
    v = lamina.read_volume(path, time=1, channel=2)
    assert np.array_equal(v.array, data[1, 2])
    assert tuple(v.spacing) == (1.0, 2.0, 3.0)
    coarse = lamina.read_volume(path, level=1, channel=1)
    assert np.array_equal(coarse.array, data[0, 1, ::2, ::2, ::2])
    with pytest.raises(lamina.Error, match="--channel 3"):
        lamina.read_volume(path, channel=3)


def test_read_volume_reads_hdf5_datasets(tmp_path):
    data = (np.arange(7 * 9 * 11, dtype=np.float64).reshape(7, 9, 11) * 0.5).astype(np.float32)
    path = str(tmp_path / "sim.h5")
    with h5py.File(path, "w") as f:
        d = f.create_dataset("fields/density", data=data, chunks=(4, 4, 4), compression="gzip", shuffle=True)
        d.attrs["spacing"] = [3.0, 2.0, 1.0]
    v = lamina.read_volume(path + ":/fields/density")
    assert np.array_equal(v.array, data)
    assert tuple(v.spacing) == (1.0, 2.0, 3.0)
    with pytest.raises(lamina.Error, match="no dataset"):
        lamina.read_volume(path + ":/nothing")


def test_convert_writes_ome_zarr_zarr_python_reads(tmp_path):
    data = np.random.default_rng(3).integers(-30000, 30000, size=(21, 34, 17)).astype(np.int16)
    source = str(tmp_path / "in.h5")
    with h5py.File(source, "w") as f:
        f.create_dataset("v", data=data, chunks=(8, 8, 8), compression="gzip")
    out = str(tmp_path / "out.zarr")
    stats = lamina.convert(source, out, chunk=8, compressor="zstd", levels=2)
    assert stats["levels"] == 2
    assert np.array_equal(zarr.open_array(out + "/0", mode="r")[:], data)
    attrs = json.load(open(out + "/.zattrs"))
    assert [d["path"] for d in attrs["multiscales"][0]["datasets"]] == ["0", "1"]
    assert np.array_equal(lamina.read_volume(out).array, data)
    with pytest.raises(lamina.Error, match="exists"):
        lamina.convert(source, out)
