"""pinhole.StreamingMeasurer: any arrival order gives pinhole.measure()'s
bits; live results in between; the GIL is let go while the measurer works."""

import threading
import time

import numpy as np
import pytest

import pinhole
from conftest import blurred_ellipsoids

VOXEL = (0.1, 0.1, 0.2)


@pytest.fixture(scope="module")
def stack():
    return blurred_ellipsoids((30, 48, 64), [(2.0, 2.4, 3.0), (4.6, 2.4, 2.8)], [(1.2, 1.4, 1.8), (1.4, 1.0, 1.4)],
                              VOXEL, contrast=180, background=15, noise=5.0, seed=3, dtype=np.uint8)


def numbers(m):
    assert m.objects
    return [(o.volume_um3, o.area_um2, o.centroid_um, o.bbox_um, o.voxels, o.sphericity) for o in m.objects]


@pytest.mark.parametrize("order", ["ascending", "descending", "dual-pass", "shuffled"])
@pytest.mark.parametrize("settings", [
    dict(iso=90.0, prefilter="none", blur_sigma_um=None),
    dict(prefilter="gaussian-3d", blur_sigma_um=(0.1, 0.1, 0.25)),
    dict(prefilter="median-3d", threads=2, blur_sigma_um=None),
])
def test_any_arrival_order_gives_the_same_bits(stack, order, settings):
    depth = stack.shape[0]
    indices = {
        "ascending": list(range(depth)),
        "descending": list(range(depth))[::-1],
        "dual-pass": list(range(0, depth, 2)) + list(range(1, depth, 2)),
        "shuffled": list(np.random.default_rng(11).permutation(depth)),
    }[order]
    m = pinhole.StreamingMeasurer(stack.shape, VOXEL[:2], **settings)
    for k in indices:
        assert not m.complete()
        m.push(int(k), k * VOXEL[2], stack[k])
    assert m.complete()
    assert numbers(m.result()) == numbers(pinhole.measure(stack, VOXEL, **settings))


def test_live_results_grow_and_do_not_change_the_final_bits(stack):
    m = pinhole.StreamingMeasurer(stack.shape, VOXEL[:2], iso=90.0, prefilter="none")
    measured = []
    for k in range(stack.shape[0]):
        m.push(k, k * VOXEL[2], stack[k])
        measured.append(m.snapshot().slabs_measured)
        assert m.measured_so_far().slabs_measured == measured[-1]
    assert measured == sorted(measured) and 0 < measured[len(measured) // 2] < measured[-1]
    assert m.result().final
    assert numbers(m.result()) == numbers(pinhole.measure(stack, VOXEL, iso=90.0, prefilter="none", blur_sigma_um=None))


def test_refusals(stack):
    with pytest.raises(ValueError, match="'auto' and 'estimate' read the whole stack"):
        pinhole.StreamingMeasurer(stack.shape, VOXEL[:2], blur_sigma_um="auto")
    m = pinhole.StreamingMeasurer(stack.shape, VOXEL[:2], iso=90.0)
    with pytest.raises(ValueError, match="^slice 0: "):
        m.push(0, 0.0, stack[0][:, :10])
    m.push(0, 0.0, stack[0])
    with pytest.raises(ValueError, match="^slice 0: "):
        m.push(0, 0.0, stack[0])
    with pytest.raises(RuntimeError, match="slices are still missing"):
        m.result()
    with pytest.raises(ValueError, match="expected a 2-D array"):
        m.push(1, 0.2, stack[:2])


def test_measuring_lets_other_python_threads_run():
    """While measure() runs in one thread, another keeps running Python: with
    the GIL held it could not run at all inside a call."""
    big = blurred_ellipsoids((60, 256, 256), [(12.8, 12.8, 6.0)], [(8.0, 8.0, 4.0)], (0.1, 0.1, 0.2),
                             contrast=180, background=15, noise=5.0, seed=5, dtype=np.uint8)
    calls = []

    def work():
        began = time.perf_counter()
        while time.perf_counter() - began < 0.5 or len(calls) < 2:
            start = time.perf_counter()
            pinhole.measure(big, (0.1, 0.1, 0.2), prefilter="gaussian-3d", blur_sigma_um=None)
            calls.append((start, time.perf_counter()))

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    margin = 0.005
    inside = [t for t in ticks if any(a + margin < t < b - margin for a, b in calls)]
    assert sum(b - a - 2 * margin for a, b in calls) > 0.3, "the measurements are too short to tell"
    assert len(inside) > 10
