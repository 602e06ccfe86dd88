"""Bad keyword values are refused with `pinhole measure`'s messages, the
keyword named where the CLI names its flag; the measurer's own refusals
come through as ValueError with its words."""

import numpy as np
import pytest
import tifffile

import pinhole
from conftest import measure_error

ARRAY = np.zeros((4, 16, 16), np.uint8)


@pytest.mark.parametrize("keywords,python_message,cli_options,cli_message", [
    (dict(voxel_um=(0.1, 0, 0.2)), "voxel_um=(0.1, 0, 0.2): expected three positive numbers X,Y,Z in um",
     ["--voxel-um", "0.1,0,0.2"], "--voxel-um 0.1,0,0.2: expected three positive numbers X,Y,Z in um"),
    (dict(blur_sigma_um=(0.1, -1, 0.2)), "blur_sigma_um=(0.1, -1, 0.2): expected three non-negative numbers X,Y,Z in um",
     ["--blur-sigma-um", "0.1,-1,0.2"], "--blur-sigma-um 0.1,-1,0.2: expected three non-negative numbers X,Y,Z in um"),
    (dict(gaussian_sigma_um=(0.1, 0.1)), "gaussian_sigma_um=(0.1, 0.1): expected three positive numbers X,Y,Z in um",
     ["--gaussian-sigma-um", "0.1,0.1"], "--gaussian-sigma-um 0.1,0.1: expected three positive numbers X,Y,Z in um"),
])
def test_messages_match_the_cli(cli, tmp_path, keywords, python_message, cli_options, cli_message):
    path = tmp_path / "zeros.tif"
    tifffile.imwrite(path, ARRAY, photometric="minisblack")
    voxel = keywords.pop("voxel_um", (0.1, 0.1, 0.2))
    with pytest.raises(ValueError) as raised:
        pinhole.measure(ARRAY, voxel, **keywords)
    assert str(raised.value) == python_message
    options = cli_options if "--voxel-um" in cli_options else ["--voxel-um", "0.1,0.1,0.2", *cli_options]
    assert measure_error(cli, path, *options) == (2, cli_message)


@pytest.mark.parametrize("keywords,message", [
    (dict(iso="half"), "iso='half': expected 'auto' or a number"),
    (dict(iso=float("nan")), "iso=nan: expected 'auto' or a number"),
    (dict(prefilter="gauss"), "prefilter='gauss': not a known name (none, median-2d, median-3d, gaussian-3d)"),
    (dict(vertices="centre"), "vertices='centre': not a known name (exact, midpoint)"),
    (dict(ambiguity="any"), "ambiguity='any': not a known name (asymptotic, larger-volume, smaller-volume)"),
    (dict(blur_sigma_um="psf"), "blur_sigma_um='psf': expected (x, y, z) in um, 'none', 'auto' or 'estimate'"),
    (dict(threads=0), "threads=0: expected a whole number in 1..64"),
    (dict(auto_iso_stride=0), "auto_iso_stride=0: expected a whole number >= 1"),
    (dict(z_um=[0, 1, 2]), "z_um: 3 positions for 4 planes"),
    (dict(z_um=[0, 1, 1, 2], blur_sigma_um=None), "array: "),  # the measurer's own check of z order
])
def test_bad_keywords_are_refused(keywords, message):
    with pytest.raises(ValueError) as raised:
        pinhole.measure(ARRAY, (0.1, 0.1, 0.2), **keywords)
    assert str(raised.value).startswith(message)


def test_the_psf_that_cannot_be_estimated_is_refused_as_the_cli_refuses_it(cli, tmp_path):
    flat = np.full((6, 20, 20), 30, np.uint8)
    path = tmp_path / "flat.tif"
    tifffile.imwrite(path, flat, photometric="minisblack")
    code, cli_message = measure_error(cli, path, "--voxel-um", "0.1,0.1,0.2", "--blur-sigma-um", "estimate")
    assert code == 2
    with pytest.raises(ValueError) as raised:
        pinhole.measure(flat, (0.1, 0.1, 0.2), blur_sigma_um="estimate")
    # The same reason; the CLI names the file and its flag, the module the array and its keyword.
    reason = cli_message.split(": the PSF cannot be estimated from the data: ")[1].split("; pass")[0]
    assert str(raised.value) == f"array: the PSF cannot be estimated from the data: {reason}; pass blur_sigma_um=(x, y, z)"
    # 'auto' measures without a correction and says why.
    m = pinhole.measure(flat, (0.1, 0.1, 0.2))
    assert m.settings["blur_sigma_um"] is None and reason in m.psf["reason"]
