# Isosurfaces drawn from Python: render(iso=...) is `lamina render --iso`,
# and agrees with reference(iso=...) (tests/render/surface_render_test.cpp
# holds the bounds; here the same scene through the module's arguments).
import numpy as np
import pytest

import lamina


def sphere(n=32, radius=11.3):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    c = 0.5 * (n - 1)
    return (radius - np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)).astype(np.float32)


def test_the_surface_alone_matches_the_reference():
    volume = lamina.Volume(sphere())
    options = dict(azimuth=30, elevation=20, width=64, height=64, iso=0.0, iso_color=(0.2, 0.8, 0.3))
    gl = lamina.render(volume, mode="surface", **options)
    ref = lamina.reference(volume, surface_alone=True, **options)
    assert set(np.unique(ref[..., 3])) <= {0.0, 1.0}
    assert (gl[..., 3] > 0).mean() > 0.1
    assert np.sqrt(((gl - ref) ** 2).mean()) < 2e-3
    # Green where the surface is.
    lit = ref[..., 3] == 1
    assert (gl[lit][:, 1] > gl[lit][:, 0]).all()


def test_inside_a_volume_and_bad_isovalues():
    volume = lamina.Volume(sphere())
    image, stats = lamina.render(volume, "grayscale", iso=[0.0], width=48, height=48, return_stats=True)
    assert image[24, 24, 3] == pytest.approx(1.0)
    with pytest.raises(lamina.Error, match="outside the data range"):
        lamina.render(volume, iso=100.0, width=16, height=16)
    with pytest.raises(lamina.Error, match="iso"):
        lamina.render(volume, mode="splat", iso=0.0, width=16, height=16)
