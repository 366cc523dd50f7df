# The module's image is exactly what `lamina render --out-float` writes for the same scene.
import numpy as np
import pytest

import lamina
from conftest import data_file, read_pfm, run_cli

SCENES = [
    # (volume, tf, CLI flags, render() keywords)
    ("phantom:marschner-lobb", "iso", ["--shading", "--azimuth", "30", "--elevation", "25"],
     dict(shading=True, azimuth=30, elevation=25)),
    ("phantom:blob", "default", ["--mip", "--azimuth", "-40", "--perspective", "--zoom", "1.3"],
     dict(mip=True, azimuth=-40, perspective=True, zoom=1.3)),
    ("phantom:shell", "default", ["--preintegrated", "--slices", "37", "--elevation", "60"],
     dict(preintegrated=True, slices=37, elevation=60)),
]


@pytest.mark.parametrize("mode", ["slice3d", "slice2d", "splat", "reference"])
@pytest.mark.parametrize("scene", range(len(SCENES)))
def test_image_equals_cli_pfm(tmp_path, renderer, mode, scene):
    path, tf, flags, options = SCENES[scene]
    unsupported = {"slice2d": {"preintegrated"}, "splat": {"mip", "shading", "preintegrated"},
                   "reference": {"preintegrated"}}.get(mode, set())
    if unsupported & set(options):
        pytest.skip(f"{mode} does not take {sorted(unsupported & set(options))}")
    if mode == "reference" and "slices" in options:
        pytest.skip("the reference takes a step, not slices")
    pfm = tmp_path / "cli.pfm"
    run_cli("render", path, "--tf", tf, "--mode", mode, "--width", 72, "--height", 56, *flags,
            "--backend", renderer.backend, "--out", tmp_path / "cli.png", "--out-float", pfm)
    volume = lamina.read_volume(path)
    image = renderer.render(volume, tf, mode=mode, width=72, height=56, **options)
    assert image.dtype == np.float32 and image.shape == (56, 72, 4)
    assert image[..., 3].max() > 0.05, "the scene must not be empty"
    # Black background: the PFM's RGB is the premultiplied RGB itself (SPEC 5).
    assert np.abs(image[..., :3] - read_pfm(pfm)).max() == 0
    assert np.abs(lamina.read_image(str(pfm))[..., :3] - image[..., :3]).max() == 0


def test_background_composite_matches_cli(tmp_path, renderer):
    pfm = tmp_path / "bg.pfm"
    run_cli("render", "phantom:blob", "--width", 40, "--height", 40, "--background", "0.25,0.5,1",
            "--backend", renderer.backend, "--out", tmp_path / "bg.png", "--out-float", pfm)
    image = renderer.render(lamina.read_volume("phantom:blob"), width=40, height=40)
    background = np.array([0.25, 0.5, 1], dtype=np.float32)
    shown = image[..., :3] + (np.float32(1) - image[..., 3:]) * background
    assert np.abs(shown - read_pfm(pfm)).max() <= 1e-6
    lamina.write_pfm(str(tmp_path / "module.pfm"), image, background=(0.25, 0.5, 1))
    assert np.abs(read_pfm(tmp_path / "module.pfm") - read_pfm(pfm)).max() == 0


def test_real_ct_equals_cli(tmp_path, renderer):
    path = data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd")
    pfm = tmp_path / "head.pfm"
    run_cli("render", path, "--tf", "ct-skin-bone", "--shading", "--azimuth", 20, "--width", 64, "--height", 64,
            "--backend", renderer.backend, "--out", tmp_path / "head.png", "--out-float", pfm)
    image = renderer.render(lamina.read_volume(str(path)), "ct-skin-bone", shading=True, azimuth=20, width=64, height=64)
    assert np.abs(image[..., :3] - read_pfm(pfm)).max() == 0


def test_stats_match_cli_json(tmp_path, renderer):
    import json
    out = run_cli("render", "phantom:marschner-lobb", "--tf", "iso", "--width", 48, "--height", 48, "--json",
                  "--backend", renderer.backend, "--out", tmp_path / "s.png").stdout
    cli = json.loads(out)
    image, stats = renderer.render(lamina.read_volume("phantom:marschner-lobb"), "iso", width=48, height=48,
                                   return_stats=True)
    for key in ("mode", "backend", "gl_renderer", "slices", "sample_distance", "tf", "volume", "covered_fraction"):
        assert stats[key] == cli[key], key
    assert stats["work"] == cli["work"]
    assert stats["frame_ms"]["median"] > 0
    assert renderer.last_stats == stats


def test_compare_matches_cli(tmp_path, renderer):
    import json
    volume = lamina.read_volume("phantom:blob")
    a = renderer.render(volume, width=32, height=32, slices=8)
    b = lamina.reference(volume, width=32, height=32)
    lamina.write_pfm(str(tmp_path / "a.pfm"), a)
    lamina.write_pfm(str(tmp_path / "b.pfm"), b)
    cli = json.loads(run_cli("compare", tmp_path / "a.pfm", tmp_path / "b.pfm").stdout)
    module = lamina.compare(a[..., :3], b[..., :3])
    for key in ("rmse", "max_abs", "p99", "psnr"):
        assert module[key] == pytest.approx(cli[key], rel=1e-12), key
    assert module["rmse"] > 1e-3, "8 slices against the reference must differ"
    same = lamina.compare(a, a)
    assert same["rmse"] == 0 and same["psnr"] == float("inf")
