# Errors are exceptions with the CLI's one-line message, never a crash or an exit.
import numpy as np
import pytest

import lamina
from conftest import run_cli


def cli_message(*args):
    result = run_cli(*args, check=False)
    assert result.returncode in (1, 2), result.stderr
    line = result.stderr.strip()
    assert line.startswith("lamina: ") and "\n" not in line
    return line[len("lamina: "):]


def test_error_types():
    assert issubclass(lamina.Error, ValueError)
    assert issubclass(lamina.GLError, RuntimeError)


def test_bad_files_raise_the_cli_message(tmp_path):
    missing = str(tmp_path / "missing.nrrd")
    with pytest.raises(lamina.Error) as e:
        lamina.read_volume(missing)
    assert str(e.value) == cli_message("info", missing)
    truncated = tmp_path / "short.nrrd"
    truncated.write_bytes(b"NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" + bytes(10))
    with pytest.raises(lamina.Error) as e:
        lamina.read_volume(str(truncated))
    assert str(e.value) == cli_message("info", truncated)
    assert "short.nrrd" in str(e.value)
    bad_tf = tmp_path / "tf.json"
    bad_tf.write_text('[{"Name": "x", "RGBPoints": [0, 1, 1, 1, -1, 0, 0, 0], "Points": [0, 0, 0.5, 0]}]')
    with pytest.raises(lamina.Error) as e:
        lamina.transfer_function(str(bad_tf), lamina.read_volume("phantom:blob"))
    assert str(e.value) == cli_message("render", "phantom:blob", "--tf", bad_tf, "--out", tmp_path / "x.png")


def test_bad_arrays_and_points():
    with pytest.raises(lamina.Error, match="3D array"):
        lamina.Volume(np.zeros((4, 4)))
    with pytest.raises(lamina.Error, match="not supported"):
        lamina.Volume(np.zeros((2, 2, 2), dtype=np.int64))
    with pytest.raises(lamina.Error, match="NaN"):
        lamina.Volume(np.full((2, 2, 2), np.nan, dtype=np.float32))
    with pytest.raises(lamina.Error, match="spacing"):
        lamina.Volume(np.zeros((2, 2, 2), dtype=np.uint8), spacing=(1, 0, 1))
    with pytest.raises(lamina.Error, match="must all be positive"):
        lamina.Volume(np.zeros((0, 2, 2), dtype=np.uint8))
    with pytest.raises(lamina.Error):
        lamina.TransferFunction([(1, 0, 0, 0), (0, 1, 1, 1)], [(0, 0), (1, 1)])  # unsorted
    with pytest.raises(lamina.Error):
        lamina.TransferFunction([(0, 0, 0, 0)], [(0, 2.0)])  # alpha outside [0, 1]
    with pytest.raises(lamina.Error):
        lamina.transfer_function("no-such-preset", lamina.read_volume("phantom:blob"))


def test_bad_render_parameters(renderer):
    volume = lamina.read_volume("phantom:blob")
    cases = [dict(mode="nope"), dict(width=0), dict(zoom=-1), dict(shading=True, mip=True),
             dict(mode="splat", mip=True), dict(mode="slice2d", preintegrated=True), dict(slices=0),
             dict(slices=4, sample_distance=0.5), dict(framebuffer="rgb9"), dict(sample_distance=1e-12)]
    for options in cases:
        with pytest.raises(lamina.Error) as e:
            renderer.render(volume, width=options.pop("width", 16), height=16, **options)
        assert "--" not in str(e.value), "library messages name parameters, not CLI flags"
    with pytest.raises(lamina.Error):
        lamina.Renderer(backend="vulkan")
    with pytest.raises(lamina.Error):
        renderer.render(volume, "no-such-preset", width=8, height=8)
    with pytest.raises(TypeError):
        renderer.render(volume, 42, width=8, height=8)
    # The renderer still works after every error.
    assert renderer.render(volume, width=16, height=16)[..., 3].max() > 0


def test_closed_renderer_raises():
    r = lamina.Renderer()
    r.close()
    assert r.closed
    with pytest.raises(RuntimeError):
        r.render(lamina.read_volume("phantom:blob"), width=8, height=8)
