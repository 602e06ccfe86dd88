"""Fixtures of the Python module's tests: the pinhole CLI beside the module,
synthetic stacks with known shapes, and the simulated bead.

ctest runs them with PYTHONPATH at build/python and PINHOLE_CLI at build/bin/pinhole
(tests/python/CMakeLists.txt); by hand:
    PYTHONPATH=build/python PINHOLE_CLI=build/bin/pinhole /usr/bin/python3 -m pytest tests/python
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("PINHOLE_CLI")
    assert path, "set PINHOLE_CLI to the pinhole executable (ctest does)"
    assert os.access(path, os.X_OK), f"{path}: not an executable"
    return path


def run_measure(cli, stack, *options):
    """`pinhole measure STACK --json OPTIONS`: the report as a dict."""
    done = subprocess.run([cli, "measure", str(stack), "--json", *options], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def measure_error(cli, stack, *options):
    """`pinhole measure` refusing its input: (exit code, the message after 'pinhole measure: ')."""
    done = subprocess.run([cli, "measure", str(stack), *options], capture_output=True, text=True)
    prefix = "pinhole measure: "
    line = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
    return done.returncode, line[len(prefix):] if line.startswith(prefix) else line


def blurred_ellipsoids(shape, centres_um, radii_um, voxel_um, contrast, background, noise, seed, dtype):
    """Ellipsoids (one per centre) blurred by a linear ramp 1.5 voxels wide at their
    surface, plus Gaussian noise, in an array (z, y, x)."""
    rng = np.random.default_rng(seed)
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float64) for n in shape), indexing="ij")
    coords = (x * voxel_um[0], y * voxel_um[1], z * voxel_um[2])
    inside = np.zeros(shape)
    for centre, radii in zip(centres_um, radii_um):
        r = np.sqrt(sum(((c - o) / a) ** 2 for c, o, a in zip(coords, centre, radii)))
        depth_um = (1.0 - r) * min(radii)
        inside = np.maximum(inside, np.clip(depth_um / (1.5 * min(voxel_um)) + 0.5, 0.0, 1.0))
    values = background + contrast * inside + rng.normal(0.0, noise, shape)
    top = np.iinfo(dtype).max
    return np.clip(np.round(values), 0, top).astype(dtype)


@pytest.fixture(scope="session")
def bead(cli, tmp_path_factory):
    """The report's 15 um bead scanned by bead-quick on the simulator (128 x 128 x 38)."""
    out = tmp_path_factory.mktemp("bead") / "bead-quick.ome.tif"
    done = subprocess.run(
        [cli, "simulate", str(SOURCE_DIR / "config/specimens/bead.yaml"), "--plan",
         str(SOURCE_DIR / "config/scans/bead-quick.yaml"), "--out", str(out)],
        capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out
