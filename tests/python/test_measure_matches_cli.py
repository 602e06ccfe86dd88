"""pinhole.measure() on an array gives `pinhole measure` on the same data as a
TIFF file its numbers to the last bit, over shapes, sizes, bit depths and
every setting the two share."""

import numpy as np
import pytest
import tifffile

import pinhole
from conftest import blurred_ellipsoids, run_measure

OBJECT_FIELDS = ("id", "volume_um3", "enclosed_volume_um3", "area_um2", "voxels", "sphericity",
                 "touches_border", "closed", "iso", "volume_correction_um3", "area_correction_um2",
                 "below_resolution")


def assert_same_as_report(measured, report):
    assert report["objects"], "the CLI listed no object: the case tests nothing"
    assert measured.iso == report["settings"]["iso"]
    assert len(measured.objects) == len(report["objects"])
    for o, r in zip(measured.objects, report["objects"]):
        for field in OBJECT_FIELDS:
            assert getattr(o, field) == r[field], field
        assert list(o.centroid_um) == r["centroid_um"]
        assert [list(o.bbox_um[0]), list(o.bbox_um[1])] == r["bbox_um"]
    blur = report["settings"]["blur_sigma_um"]
    assert measured.settings["blur_sigma_um"] == (None if blur is None else tuple(blur))
    for key in ("vertices", "ambiguity", "prefilter", "axial_scale", "min_object_um3", "auto_iso_stride"):
        assert measured.settings[key] == report["settings"][key], key


# (name, stack, voxel, pinhole.measure keywords, the same as pinhole measure options)
CASES = [
    ("ball-uint8-defaults",
     dict(shape=(36, 60, 60), centres_um=[(3.0, 3.0, 3.5)], radii_um=[(2.0, 2.0, 2.0)], dtype=np.uint8,
          contrast=160, background=12, noise=4.0),
     # min_object_um3 given: the CLI's default for it may differ from the library's.
     (0.1, 0.1, 0.2), dict(min_object_um3=0.0), ["--min-object-um3", "0"]),
    ("two-ellipsoids-uint16-level",
     dict(shape=(30, 48, 80), centres_um=[(2.0, 2.4, 3.0), (5.6, 2.4, 2.8)], radii_um=[(1.2, 1.5, 1.8), (1.6, 1.0, 1.4)],
          dtype=np.uint16, contrast=3000, background=200, noise=40.0),
     (0.1, 0.1, 0.2),
     dict(iso=1700.0, prefilter="none", blur_sigma_um=None),
     ["--iso", "1700", "--prefilter", "none", "--blur-sigma-um", "none"]),
    ("prolate-median-3d-midpoint",
     dict(shape=(40, 40, 40), centres_um=[(2.0, 2.0, 4.0)], radii_um=[(1.2, 1.2, 2.6)], dtype=np.uint16,
          contrast=900, background=50, noise=20.0),
     (0.1, 0.1, 0.2),
     dict(prefilter="median-3d", blur_sigma_um=(0.1, 0.1, 0.3), vertices="midpoint"),
     ["--prefilter", "median-3d", "--blur-sigma-um", "0.1,0.1,0.3", "--vertices", "midpoint"]),
    ("oblate-median-2d-larger-volume-scaled",
     dict(shape=(24, 64, 56), centres_um=[(2.8, 3.2, 2.4)], radii_um=[(2.2, 2.6, 1.1)], dtype=np.uint8,
          contrast=120, background=20, noise=6.0),
     (0.1, 0.1, 0.2),
     dict(prefilter="median-2d", ambiguity="larger-volume", axial_scale=1.3, min_object_um3=0.5, blur_sigma_um="none"),
     ["--prefilter", "median-2d", "--ambiguity", "larger-volume", "--axial-scale", "1.3",
      "--min-object-um3", "0.5", "--blur-sigma-um", "none"]),
    ("anisotropic-gaussian-sigmas-threads-stride",
     dict(shape=(28, 50, 50), centres_um=[(3.6, 3.6, 5.0)], radii_um=[(2.4, 2.4, 2.4)], dtype=np.uint16,
          contrast=2000, background=100, noise=60.0),
     (0.15, 0.15, 0.35),
     dict(gaussian_sigma_um=(0.3, 0.3, 0.5), threads=2, auto_iso_stride=2, blur_sigma_um=(0.12, 0.12, 0.3)),
     ["--gaussian-sigma-um", "0.3,0.3,0.5", "--threads", "2", "--auto-iso-stride", "2",
      "--blur-sigma-um", "0.12,0.12,0.3"]),
    ("cut-by-the-border-smaller-volume",
     dict(shape=(20, 40, 40), centres_um=[(0.5, 2.0, 2.0)], radii_um=[(1.5, 1.5, 1.5)], dtype=np.uint8,
          contrast=200, background=5, noise=3.0),
     (0.1, 0.1, 0.2),
     dict(iso=100.0, ambiguity="smaller-volume", prefilter="none", blur_sigma_um=None),
     ["--iso", "100", "--ambiguity", "smaller-volume", "--prefilter", "none", "--blur-sigma-um", "none"]),
]


@pytest.mark.parametrize("name,stack,voxel,keywords,options", CASES, ids=[c[0] for c in CASES])
def test_array_measures_as_the_cli_measures_the_file(cli, tmp_path, name, stack, voxel, keywords, options):
    array = blurred_ellipsoids(voxel_um=voxel, seed=len(name), **stack)
    path = tmp_path / f"{name}.tif"
    tifffile.imwrite(path, array, photometric="minisblack")
    report = run_measure(cli, path, "--voxel-um", ",".join(repr(v) for v in voxel), *options)
    assert_same_as_report(pinhole.measure(array, voxel_um=voxel, **keywords), report)


def test_the_simulated_bead_read_back_measures_as_the_cli(cli, bead):
    stack = pinhole.read_stack(bead)
    options = ["--no-stack-settings", "--blur-sigma-um", "0.09,0.09,0.25", "--min-object-um3", "10"]
    report = run_measure(cli, bead, *options)
    measured = pinhole.measure(stack.channel(0), voxel_um=stack.voxel_um, z_um=stack.z_um(0),
                               blur_sigma_um=(0.09, 0.09, 0.25), min_object_um3=10)
    assert_same_as_report(measured, report)
    # The bead's truth (config/specimens/bead.yaml): within the documented few per cent.
    (bead_object,) = measured.objects
    assert abs(bead_object.volume_um3 / 1767.15 - 1) < 0.03
    assert abs(bead_object.area_um2 / 706.86 - 1) < 0.03


def test_the_bead_with_the_settings_the_scan_recorded(cli, bead):
    """The CLI's default re-measurement uses what the scan recorded; the
    module given those same settings from Stack.recorded_settings agrees."""
    stack = pinhole.read_stack(bead)
    recorded = stack.recorded_settings[0]
    assert recorded, "the simulated stack records its measurement settings"
    report = run_measure(cli, bead)
    blur = tuple(float(v) for v in recorded["blur_sigma_um"].split(","))
    measured = pinhole.measure(
        stack.channel(0), voxel_um=stack.voxel_um, z_um=stack.z_um(0), prefilter=recorded["prefilter"],
        blur_sigma_um=blur, min_object_um3=float(recorded["min_object_um3"]),
        gaussian_sigma_um=tuple(float(v) for v in recorded["gaussian_sigma_um"].split(",")))
    assert_same_as_report(measured, report)
