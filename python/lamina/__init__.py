"""lamina: slice-based GPU volume rendering (and its CPU reference) on numpy.

    import lamina
    volume = lamina.read_volume("head.nrrd")            # or lamina.Volume(numpy_array_zyx)
    with lamina.Renderer() as renderer:                  # keeps the GL context and uploaded volumes
        image = renderer.render(volume, "ct-bone", azimuth=30, shading=True)
    lamina.write_png("head.png", image)
    error = lamina.compare(image, lamina.reference(volume, "ct-bone", azimuth=30, shading=True))

Images are float32 numpy arrays (height, width, 4): linear, premultiplied
RGBA before the background, row 0 at the top. Their RGB is exactly what
`lamina render --out-float` writes with the default black background (the
PFM holds rgb + (1 - alpha) * background). lamina.Image shows one in a
notebook.

Errors: lamina.Error (a ValueError) for bad input, with the one-line message
the lamina command prints; lamina.GLError (a RuntimeError) for GL failures.
"""

import atexit as _atexit

from ._lamina import (  # noqa: F401
    Error,
    GLError,
    TransferFunction,
    Volume,
    compare,
    convert,
    encode_png,
    load_transfer_function,
    parse_transfer_function,
    phantom_names,
    preset_names,
    read_image,
    read_volume,
    transfer_function,
    write_pfm,
    write_png,
)
from . import _lamina

__all__ = [
    "Error", "GLError", "Image", "Renderer", "TransferFunction", "Volume", "compare", "encode_png", "isosurface",
    "load_transfer_function", "parse_transfer_function", "phantom_names", "preset_names", "read_image",
    "read_volume", "reference", "render", "transfer_function", "write_pfm", "write_png",
]


def _frame_params(mode="slice3d", azimuth=0.0, elevation=0.0, zoom=1.0, perspective=False, width=512, height=512,
                  shading=False, mip=False, preintegrated=False, slices=None, sample_distance=None,
                  framebuffer="rgba32f", skip=True, count_samples=False, frames=1, iso=None,
                  iso_color=(0.93, 0.88, 0.78), surface_alone=False):
    if slices is not None and sample_distance is not None:
        raise Error("slices: give either slices or sample_distance, not both")
    levels = [] if iso is None else [float(v) for v in (iso if hasattr(iso, "__iter__") else [iso])]
    # mode "surface": slice3d drawing the isosurface alone.
    if mode == "surface":
        mode, surface_alone = "slice3d", True
    return _lamina._frame_params(mode, azimuth, elevation, zoom, perspective, width, height, shading, mip,
                                 preintegrated, slices, sample_distance, framebuffer, skip, count_samples, frames,
                                 levels, [float(c) for c in iso_color], surface_alone)


def isosurface(volume, level, face_normals=False, threads=0):
    """The isosurface of the trilinear interpolant at `level` (or at each of a
    list of levels, in one mesh) as (vertices, faces, normals): float32 (V, 3)
    world positions in (x, y, z) order, uint32 (F, 3) vertex indices, float32
    (V, 3) unit normals pointing from the inside (values >= level) out.
    Unlike skimage.measure.marching_cubes, vertices are (x, y, z) world
    coordinates (spacing, origin and direction applied), not array indices.
    The topology is that of the trilinear interpolant (the asymptotic decider
    on faces, Marching Cubes 33's interior tests).

    volume: a lamina.Volume or a (z, y, x) numpy array."""
    levels = [float(v) for v in level] if hasattr(level, "__iter__") else [float(level)]
    return _lamina._isosurface(_as_volume(volume), levels, face_normals, threads)


def _as_volume(volume):
    # A bare (z, y, x) array is a volume of spacing 1 (made anew, so uploaded anew, on every call).
    return volume if isinstance(volume, Volume) else Volume(volume)


class Renderer(_lamina.Renderer):
    __doc__ = _lamina.Renderer.__doc__

    def render(self, volume, tf=None, *, mode="slice3d", azimuth=0.0, elevation=0.0, zoom=1.0, perspective=False,
               width=512, height=512, shading=False, mip=False, preintegrated=False, slices=None,
               sample_distance=None, framebuffer="rgba32f", skip=True, count_samples=False, frames=1,
               iso=None, iso_color=(0.93, 0.88, 0.78), return_stats=False):
        """Renders `volume` with `tf` and returns a float32 (height, width, 4) premultiplied array.

        tf: a TransferFunction, a preset name, a ParaView JSON path, "auto", or None (the default preset).
        mode: "slice3d", "slice2d", "splat", "shear-warp" (CPU, no GL) or "reference" (the CPU ground truth).
        The camera and options are those of `lamina render` (SPEC 4): azimuth, elevation (degrees),
        zoom, perspective, width, height; shading, mip, preintegrated; slices (planes across the box
        along the view) or sample_distance (world units), default 2 per voxel; framebuffer
        "rgba32f", "rgba16f" or "rgba8"; skip=False turns empty-space skipping and early ray
        termination off; frames > 1 times that many frames. iso (a level or a list) draws the opaque
        isosurface of `lamina render --iso` inside the volume (slice3d, slice2d, reference; mode
        "surface": the surface alone), coloured iso_color. The GIL is released while rendering.
        With return_stats, returns (image, stats); stats (also self.last_stats) is what
        `lamina render --json` reports: mode, backend, sample_distance, slices, frame_ms, work, ...
        """
        params = _frame_params(mode, azimuth, elevation, zoom, perspective, width, height, shading, mip,
                               preintegrated, slices, sample_distance, framebuffer, skip, count_samples, frames,
                               iso, iso_color)
        image = self._render(_as_volume(volume), tf, params)
        return (image, self.last_stats) if return_stats else image

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


_default_renderers = {}


def render(volume, tf=None, *, backend=None, **options):
    """One call: renders with a Renderer of `backend` that the module keeps (see Renderer.render)."""
    renderer = _default_renderers.get(backend)
    if renderer is None or renderer.closed:
        renderer = _default_renderers[backend] = Renderer(backend)
    return renderer.render(volume, tf, **options)


def reference(volume, tf=None, *, azimuth=0.0, elevation=0.0, zoom=1.0, perspective=False, width=512, height=512,
              shading=False, mip=False, sample_distance=None, iso=None, iso_color=(0.93, 0.88, 0.78),
              surface_alone=False):
    """The CPU reference renderer (SPEC 3, double precision; no GL): the image every mode is measured against.

    sample_distance is its step (default: converged, see reference.cpp). iso and iso_color: the opaque
    isosurface, each ray ending at its exact first crossing (surface_alone: without the volume).
    Returns a float32 (height, width, 4) array.
    """
    params = _frame_params("reference", azimuth, elevation, zoom, perspective, width, height, shading, mip,
                           False, None, sample_distance, iso=iso, iso_color=iso_color, surface_alone=surface_alone)
    return _lamina._reference(_as_volume(volume), tf, params)


class Image:
    """An image that displays itself in a notebook: Image(pixels, background=(0, 0, 0)).

    pixels: (height, width, 4) premultiplied (as render() returns) or (height, width, 3).
    """

    def __init__(self, pixels, background=(0.0, 0.0, 0.0)):
        import numpy
        self.pixels = numpy.asarray(pixels, dtype=numpy.float32)
        self.background = tuple(background)

    def _repr_png_(self):
        return encode_png(self.pixels, self.background)

    def __array__(self, dtype=None):
        return self.pixels if dtype is None else self.pixels.astype(dtype)

    def save(self, path):
        """Writes .png (8-bit) or .pfm (float RGB) over the background."""
        (write_pfm if str(path).lower().endswith(".pfm") else write_png)(str(path), self.pixels, self.background)


def _close_renderers():
    # GL contexts go before Python tears the module down and before Mesa's
    # own exit handlers run, so no context outlives the driver.
    _default_renderers.clear()
    _lamina._close_all_renderers()


_atexit.register(_close_renderers)
