"""Every layout and sample type pinhole.measure() accepts gives the numbers
of the C-ordered uint16 array; what it cannot read exactly it refuses."""

import numpy as np
import pytest

import pinhole
from conftest import blurred_ellipsoids

VOXEL = (0.1, 0.1, 0.2)
SETTINGS = dict(iso=1500.0, prefilter="none", blur_sigma_um=None)


@pytest.fixture(scope="module")
def stack():
    return blurred_ellipsoids((26, 44, 52), [(2.6, 2.2, 2.6)], [(1.6, 1.3, 1.9)], VOXEL, contrast=2500,
                              background=300, noise=50.0, seed=7, dtype=np.uint16)


def numbers(m):
    assert m.objects, "nothing measured: the comparison would test nothing"
    return [(o.volume_um3, o.area_um2, o.centroid_um, o.bbox_um, o.voxels) for o in m.objects]


@pytest.mark.parametrize("layout", [
    "fortran", "x-strided-view", "z-strided-view", "y-flipped", "big-endian", "float32", "float64", "int64",
])
def test_layout_gives_the_same_bits(stack, layout):
    reference = numbers(pinhole.measure(stack, VOXEL, **SETTINGS))
    if layout == "fortran":
        array, voxel = np.asfortranarray(stack), VOXEL
    elif layout == "x-strided-view":
        wide = np.zeros(stack.shape[:2] + (2 * stack.shape[2],), stack.dtype)
        wide[:, :, ::2] = stack
        array, voxel = wide[:, :, ::2], VOXEL
    elif layout == "z-strided-view":
        deep = np.repeat(stack, 2, axis=0)
        array, voxel = deep[::2], VOXEL
    elif layout == "y-flipped":
        flipped = np.ascontiguousarray(stack[:, ::-1, :])
        array, voxel = flipped[:, ::-1, :], VOXEL
    elif layout == "big-endian":
        array, voxel = stack.astype(">u2"), VOXEL
    else:
        array, voxel = stack.astype({"float32": np.float32, "float64": np.float64, "int64": np.int64}[layout]), VOXEL
    assert numbers(pinhole.measure(array, voxel, **SETTINGS)) == reference


def test_row_padded_planes_are_read_in_place(stack):
    padded = np.zeros(stack.shape[:2] + (stack.shape[2] + 5,), stack.dtype)
    padded[:, :, : stack.shape[2]] = stack
    view = padded[:, :, : stack.shape[2]]
    assert not view.flags.c_contiguous
    assert numbers(pinhole.measure(view, VOXEL, **SETTINGS)) == numbers(pinhole.measure(stack, VOXEL, **SETTINGS))


@pytest.mark.parametrize("array,message", [
    (np.full((4, 8, 8), 0.5, np.float32), "float32 samples must be whole numbers in 0..65535"),
    (np.full((4, 8, 8), -1, np.int32), "int32 samples must be whole numbers in 0..65535"),
    (np.full((4, 8, 8), 70000, np.int64), "int64 samples must be whole numbers in 0..65535"),
    (np.full((4, 8, 8), np.nan, np.float64), "float64 samples must be whole numbers"),
    (np.zeros((4, 8, 8), bool), "dtype bool is not a grey-value type"),
    (np.zeros((8, 8), np.uint8), "expected a 3-D array (z, y, x), got 2-D"),
    (np.zeros((1, 8, 8), np.uint8), "a stack needs at least 2 planes to measure (has 1)"),
])
def test_unreadable_arrays_are_refused(array, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        pinhole.measure(array, VOXEL)
