"""`pinhole measure` over many stacks: one table in one process, each stack's
rows the numbers its own `pinhole measure` gives, a bad stack reported and
skipped with exit code 1."""

import csv
import io
import json
import subprocess

import numpy as np
import pytest
import tifffile

from conftest import blurred_ellipsoids, run_measure

VOXEL = "0.1,0.1,0.2"


@pytest.fixture(scope="module")
def hundred_stacks(tmp_path_factory):
    """100 small stacks of one or two ellipsoids of different sizes; number 37 corrupt."""
    folder = tmp_path_factory.mktemp("batch")
    rng = np.random.default_rng(100)
    for i in range(100):
        path = folder / f"stack-{i:03d}.tif"
        if i == 37:
            path.write_bytes(b"II*\x00" + bytes(200))  # a TIFF header and no image
            continue
        count = 1 + i % 2
        centres = [(0.8 + 1.4 * k, 1.2, 1.2) for k in range(count)]
        radii = [tuple(rng.uniform(0.4, 0.6, 3)) for _ in range(count)]
        stack = blurred_ellipsoids((12, 24, 36), centres, radii, (0.1, 0.1, 0.2), contrast=150,
                                   background=10, noise=3.0, seed=i, dtype=np.uint8)
        tifffile.imwrite(path, stack, photometric="minisblack")
    return folder


def run(cli, *args):
    return subprocess.run([cli, "measure", *args], capture_output=True, text=True)


def test_hundred_stacks_one_corrupt(cli, hundred_stacks):
    done = run(cli, str(hundred_stacks), "--voxel-um", VOXEL, "--iso", "80", "--jobs", "2")
    assert done.returncode == 1, done.stderr
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    files = sorted({r["file"] for r in rows})
    assert len(files) == 99 and not any("stack-037" in f for f in files)
    assert len(rows) == sum(1 + i % 2 for i in range(100) if i != 37)
    errors = [line for line in done.stderr.splitlines() if "stack-037.tif" in line]
    assert len(errors) == 1 and errors[0].startswith("pinhole measure: ") and errors[0].endswith("(skipped)")
    assert "99 of 100 stacks measured, 1 failed" in done.stderr
    # Rows in the inputs' order, whatever order the two jobs finished in.
    assert [r["file"] for r in rows] == sorted(r["file"] for r in rows)


def test_rows_are_the_single_stack_numbers_to_the_bit(cli, hundred_stacks):
    picked = [hundred_stacks / f"stack-{i:03d}.tif" for i in (0, 1, 58)]
    done = run(cli, *map(str, picked), "--voxel-um", VOXEL, "--table", "jsonl")
    assert done.returncode == 0, done.stderr
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    for path in picked:
        report = run_measure(cli, path, "--voxel-um", VOXEL)
        mine = [line for line in lines if line["file"] == str(path)]
        assert len(mine) == len(report["objects"]) > 0
        for line, obj in zip(mine, report["objects"]):
            expected = dict(obj)
            expected.pop("channel")
            assert line["object"] == expected
            assert line["settings"] == report["settings"]
    # The CSV's cells read back to the same doubles.
    done = run(cli, str(picked[0]), str(picked[1]), "--voxel-um", VOXEL)
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    report = run_measure(cli, picked[1], "--voxel-um", VOXEL)
    second = [r for r in rows if r["file"] == str(picked[1])]
    assert [float(r["volume_um3"]) for r in second] == [o["volume_um3"] for o in report["objects"]]
    assert [float(r["area_um2"]) for r in second] == [o["area_um2"] for o in report["objects"]]


def test_patterns_missing_files_and_refused_options(cli, hundred_stacks, tmp_path):
    done = run(cli, str(hundred_stacks / "stack-00[0-4].tif"), str(tmp_path / "absent.tif"),
               str(tmp_path / "none-*.tif"), "--voxel-um", VOXEL, "--iso", "80", "--output", str(tmp_path / "t.csv"))
    assert done.returncode == 1
    rows = list(csv.DictReader(open(tmp_path / "t.csv")))
    assert sorted({r["file"][-13:] for r in rows}) == [f"stack-00{i}.tif" for i in range(5)]
    assert "absent.tif: no such file" in done.stderr
    assert "none-*.tif: no file matches the pattern" in done.stderr
    assert done.stdout == ""
    refused = run(cli, str(hundred_stacks), "--json")
    assert refused.returncode == 2 and "--table jsonl" in refused.stderr


def test_a_single_stack_keeps_its_usual_output(cli, hundred_stacks):
    done = run(cli, str(hundred_stacks / "stack-000.tif"), "--voxel-um", VOXEL)
    assert done.returncode == 0 and done.stdout.startswith("stack ")
