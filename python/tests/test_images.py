# Transfer functions from every source, the PNG writer and the notebook wrapper.
import numpy as np

import lamina
from conftest import ROOT


def test_transfer_function_sources(tmp_path, renderer):
    volume = lamina.read_volume("phantom:marschner-lobb")
    points = lamina.TransferFunction([(0, 0.1, 0.2, 0.9), (1, 1, 0.8, 0.2)], [(0, 0), (0.4, 0.05, 0.5, 0), (1, 0.9)],
                                     opacity_unit_distance=2.0)
    assert points.opacities[1] == (0.4, 0.05, 0.5, 0.0) and points.opacity_unit_distance == 2.0
    assert points.opacity(1.0) == 0.9 and points.color(0) == (0.1, 0.2, 0.9)
    points.save(str(tmp_path / "points.json"))
    from_file = lamina.load_transfer_function(str(tmp_path / "points.json"))
    a = renderer.render(volume, points, width=32, height=32)
    assert np.array_equal(a, renderer.render(volume, from_file, width=32, height=32))
    assert np.array_equal(a, renderer.render(volume, str(tmp_path / "points.json"), width=32, height=32))
    assert a[..., 3].max() > 0.05
    engine = lamina.load_transfer_function(str(ROOT / "examples" / "engine.json"))
    assert engine.name and len(engine.colors) >= 2
    for preset in lamina.preset_names() + ["auto"]:
        tf = lamina.transfer_function(preset, volume)
        image = renderer.render(volume, tf, width=16, height=16)
        assert np.isfinite(image).all()
    default = renderer.render(volume, None, width=16, height=16)
    assert np.array_equal(default, renderer.render(volume, lamina.transfer_function("", volume), width=16, height=16))


def test_png_writer_and_notebook_image(tmp_path, renderer):
    image = renderer.render(lamina.read_volume("phantom:blob"), width=40, height=30)
    wrapped = lamina.Image(image, background=(0.2, 0.2, 0.2))
    png = wrapped._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    wrapped.save(tmp_path / "w.png")
    assert (tmp_path / "w.png").read_bytes() == png
    shown = lamina.read_image(str(tmp_path / "w.png"))
    assert shown.shape == (30, 40, 4)
    expected = np.clip(image[..., :3] + (1 - image[..., 3:]) * 0.2, 0, 1)
    assert np.abs(shown[..., :3] - expected).max() <= 0.5 / 255 + 1e-6
    lamina.write_png(str(tmp_path / "plain.png"), image)
    assert lamina.read_image(str(tmp_path / "plain.png"))[..., :3].max() > 0


def test_one_call_render_and_reference():
    volume = lamina.read_volume("phantom:blob")
    image = lamina.render(volume, width=24, height=24, sample_distance=0.25)
    truth = lamina.reference(volume, width=24, height=24)
    error = lamina.compare(image, truth)
    assert set(error) == {"rmse", "max_abs", "p99", "psnr"}
    assert 0 < error["rmse"] < 0.01, error
    assert np.array_equal(lamina.render(np.zeros((3, 3, 3), np.uint8), width=8, height=8), np.zeros((8, 8, 4), np.float32))
