# lamina.isosurface: the mesh `lamina mesh` writes, as numpy arrays.
import numpy as np
import pytest

import lamina


def sphere(n=40, radius=14.3):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float64)
    return (radius - np.sqrt((x - 19.6) ** 2 + (y - 20.2) ** 2 + (z - 19.9) ** 2)).astype(np.float32)


def test_sphere_is_closed_and_on_the_sphere():
    vertices, faces, normals = lamina.isosurface(sphere(), 0.0)
    assert vertices.dtype == np.float32 and faces.dtype == np.uint32 and normals.dtype == np.float32
    assert vertices.shape[1] == 3 and faces.shape[1] == 3 and normals.shape == vertices.shape
    # With the default origin, sample (i, j, k) sits at world (i, j, k).
    centre = np.array([19.6, 20.2, 19.9])
    r = np.linalg.norm(vertices - centre, axis=1)
    assert np.abs(r - 14.3).max() < 0.02
    # Closed: every edge in exactly two faces.
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all()
    # Normals point out of the inside (where values are above the level: inside the sphere).
    outward = ((vertices - centre) * normals).sum(axis=1)
    assert (outward > 0).all()


def test_levels_spacing_and_errors():
    volume = lamina.Volume(sphere(), spacing=[2.0, 1.0, 0.5])
    vertices, faces, _ = lamina.isosurface(volume, [0.0, 5.0])
    assert faces.max() < len(vertices)
    assert np.ptp(vertices[:, 0]) > 3.5 * np.ptp(vertices[:, 2])
    with pytest.raises(lamina.Error):
        lamina.isosurface(volume, float("nan"))
