"""ctfit: the material of a sphere from its pictures (Cook-Torrance or glTF PBR).

The same fit as the ``ctfit fit`` command, from files or numpy arrays:

    import ctfit
    material = ctfit.fit("sphere.png", lights=[0.3, 0.4, 1])     # a dict: the material JSON
    material = ctfit.fit([img_a, img_b], lights=[[0, 0, 1], [1, 0, 1]], circle=(128, 128, 100))

Images are paths or H x W x C arrays (float32 taken as linear, uint8 as sRGB,
uint16 as linear, as files of those formats are; colorspace= overrides). A
C-contiguous H x W x 3 float32 array is read in place, not copied. Keyword
options are the ``ctfit fit`` options with '_' for '-' (model="gltf-pbr",
fit_light=True, colored_specular=True, eta_prior=1.5, threads=1, ...).

Errors: ValueError for bad usage, OSError for files, ctfit.FitError for no
usable fit; the message is the line the CLI prints.
"""

import json
import os

import numpy as np

from . import _ctfit
from ._ctfit import FitError
from ._batch import batch

__all__ = ["fit", "detect", "render", "read_material", "write_material", "batch", "FitError"]
__version__ = _ctfit.__version__


def _is_path(x):
    return isinstance(x, (str, os.PathLike))


def _numbers(value, name):
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {value!r}") from None


def fit(images, lights=None, circle=None, mask=None, intensities=None, fix=None, **options):
    """Fits the material to one or more pictures of a sphere; returns the material dict.

    images: a path or an array, or a list of them (one picture per light, one camera).
    lights: direction(s) toward the light, camera frame: [x, y, z] for all or one per
        image; with paths also a lights file. None only with fit_light=True.
    circle: (cx, cy, r) in pixels; None: from the mask, else detected.
    mask: an array (H x W, > 0.5 inside) or, with paths, a mask image file.
    intensities: light RGB per image ([r, g, b] or N x 3); with paths also a file.
    fix: parameters held, {"eta": 1.5, "kd": [0.5, 0.3, 0.2]} or ["eta=1.5"].
    """
    if images is None:
        items = []
    elif _is_path(images) or isinstance(images, np.ndarray):
        items = [images]
    else:
        items = list(images)
    job = dict(options)
    if circle is not None:
        job["circle"] = circle if isinstance(circle, str) else [float(c) for c in circle]
    if fix:
        job["fix"] = fix
    arrays = [isinstance(x, np.ndarray) for x in items]
    if items and all(arrays):
        if mask is not None and not isinstance(mask, np.ndarray):
            raise ValueError("mask: give an array when the images are arrays")
        if _is_path(lights) or _is_path(intensities):
            raise ValueError("lights, intensities: give numbers when the images are arrays")
        text = _ctfit.fit_arrays(
            json.dumps(job),
            items,
            None if lights is None else _numbers(lights, "lights"),
            None if intensities is None else _numbers(intensities, "intensities"),
            mask,
        )
    elif not any(arrays):
        if items:
            job["images"] = [os.fspath(x) for x in items]
        if lights is not None:
            job["lights"] = os.fspath(lights) if _is_path(lights) else _numbers(lights, "lights").tolist()
        if intensities is not None:
            if not _is_path(intensities):
                raise ValueError("intensities: with image files, give a file of 'r g b' lines")
            job["intensities"] = os.fspath(intensities)
        if mask is not None:
            if not _is_path(mask):
                raise ValueError("mask: with image files, give a mask image file")
            job["mask"] = os.fspath(mask)
        text = _ctfit.fit_files(json.dumps(job))
    else:
        raise ValueError("images: give all paths or all arrays")
    return json.loads(text)


def detect(image, min_confidence=None):
    """Spheres in a picture (an array, or a path), best first: dicts with circle
    (cx, cy, r) px, confidence, score, residual_px, edge_points, circle_sigma_px."""
    if _is_path(image):
        image = _ctfit.read_image(os.fspath(image))
    if not isinstance(image, np.ndarray):
        raise ValueError("image: expected an array or a path")
    return _ctfit.detect(
        image, _ctfit.default_min_confidence if min_confidence is None else float(min_confidence)
    )


def render(material, light=(0.3, 0.4, 1.0), size=256, circle=None, supersamples=4):
    """The sphere of `material` (a dict as fit returns, or a material JSON path) under
    `light`, as an H x W x 3 float32 array of linear values. size: N or (width, height);
    circle: (cx, cy, r) px, default centred with r = 0.4 of the smaller side."""
    if _is_path(material):
        label = os.fspath(material)
        with open(label) as f:
            text = f.read()
    else:
        label, text = "material", json.dumps(material)
    width, height = (size, size) if np.isscalar(size) else size
    if circle is None:
        circle = (width / 2, height / 2, 0.4 * min(width, height))
    return _ctfit.render(
        text,
        label,
        [float(x) for x in light],
        int(width),
        int(height),
        [float(c) for c in circle],
        int(supersamples),
    )


def read_material(path):
    """The material JSON at `path` as a dict, checked as ctfit render reads it."""
    path = os.fspath(path)
    with open(path) as f:
        text = f.read()
    _ctfit.check_material(text, path)
    return json.loads(text)


def write_material(material, path):
    """Writes `material` (a dict) to `path` atomically, after checking it reads back."""
    path = os.fspath(path)
    text = json.dumps(material, indent=2)
    _ctfit.check_material(text, path)
    _ctfit.write_text(path, text + "\n")
