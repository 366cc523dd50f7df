# What the readers and the transfer-function placement let a user choose, as
# the CLI's --array / --component / --series and --opacity / --tf-absolute do.
import numpy as np
import pytest

import lamina


def write_vti(path):
    """2 x 2 x 3 points: a scalar array, a 3-component vector (first tuple (3, 4, 0)) and cell data."""
    density = " ".join(str(i) for i in range(12))
    velocity = "3 4 0" + " 0 0 0" * 11
    path.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">\n'
        '<ImageData WholeExtent="0 1 0 1 0 2" Origin="1 2 3" Spacing="0.5 1 2">\n<Piece Extent="0 1 0 1 0 2">\n'
        '<PointData Scalars="density">\n'
        f'<DataArray type="Float32" Name="density" format="ascii">{density}</DataArray>\n'
        f'<DataArray type="Float32" Name="velocity" NumberOfComponents="3" format="ascii">{velocity}</DataArray>\n'
        '</PointData>\n<CellData>\n<DataArray type="Int16" Name="label" format="ascii">7 9</DataArray>\n'
        "</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n")


def test_array_and_component_of_a_vtk_file(tmp_path):
    path = tmp_path / "a.vti"
    write_vti(path)
    assert np.array_equal(lamina.read_volume(str(path)).array.ravel(), np.arange(12, dtype=np.float32))
    magnitude = lamina.read_volume(str(path), array="velocity").array.ravel()
    assert magnitude[0] == pytest.approx(5.0) and not magnitude[1:].any()
    assert lamina.read_volume(str(path), array="velocity", component=1).array.ravel()[0] == pytest.approx(4.0)
    assert lamina.read_volume(str(path), array="velocity", component="magnitude").array.ravel()[0] == 5.0
    cells = lamina.read_volume(str(path), array="label")
    assert cells.dims == (1, 1, 2) and list(cells.array.ravel()) == [7, 9]
    with pytest.raises(lamina.Error, match="no array named 'pressure'"):
        lamina.read_volume(str(path), array="pressure")
    with pytest.raises(lamina.Error, match="component"):
        lamina.read_volume(str(path), array="velocity", component=-1)


def test_opacity_and_absolute_placement(tmp_path):
    volume = lamina.Volume(np.linspace(0, 100, 4 * 4 * 4, dtype=np.float32).reshape(4, 4, 4))
    # A ParaView colour map (no "Points"), normalised to [0, 1] as ParaView's own are.
    colour_map = tmp_path / "map.json"
    colour_map.write_text('[{"Name": "ramp", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}]')
    # Rescaled to the data range, with ParaView's default ramp from 0 to 1 over it...
    placed = lamina.transfer_function(str(colour_map), volume)
    assert placed.opacity(0.0) == pytest.approx(0.0) and placed.opacity(100.0) == pytest.approx(1.0)
    assert placed.color(50.0)[0] == pytest.approx(0.5)
    # ...or kept on its own values with absolute=True.
    assert lamina.transfer_function(str(colour_map), volume, absolute=True).color(50.0)[0] == pytest.approx(1.0)
    # Opacity points replace the ramp, as a list or as the CLI's spec.
    for opacity in ([(0, 0.0), (50, 0.5), (100, 0.0)], "0:0,50:0.5,100:0"):
        tf = lamina.transfer_function(str(colour_map), volume, opacity=opacity)
        assert tf.opacity(50.0) == pytest.approx(0.5) and tf.opacity(100.0) == pytest.approx(0.0)
    with pytest.raises(lamina.Error):
        lamina.transfer_function(str(colour_map), volume, opacity="0:x")
