"""`pinhole scan` of a useq-schema MDASequence: the same stack and numbers as
the pinhole plan it describes, and what pinhole cannot honour refused at its
key (file:line:column) with exit code 2."""

import json
import subprocess

import numpy as np
import pytest
import tifffile

from conftest import SOURCE_DIR

EXAMPLE = SOURCE_DIR / "config/scans/bead-two-channel-useq.yaml"

# The plan bead-two-channel-useq.yaml describes, written as a pinhole plan.
EQUIVALENT_PLAN = f"""
name: bead-two-channel-useq
description: the same scan as a pinhole plan
hardware: {SOURCE_DIR}/config/hardware/sim.yaml
dyes: {SOURCE_DIR}/config/dyes.yaml
simulation: {{specimen: {SOURCE_DIR}/config/specimens/bead-layered.yaml}}
stack: {{start_um: 0.0, step_um: 0.5, slices: 38, settle: {{time_ms: 2}}}}
detector: {{format: mono8, roi: {{x: 192, y: 192, width: 128, height: 128}}}}
channel_order: stack-sequential
channels:
  - {{name: green, dye: CMFDA, laser_line_nm: 488, laser_power_pct: 100, emission_nm: [500, 550], gain: 500,
      offset: 8, pixel_dwell_us: 4.0,
      measure: {{iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}}}}
  - {{name: red, dye: Texas Red, laser_line_nm: 561, laser_power_pct: 100, emission_nm: [600, 660], gain: 500,
      offset: 8, pixel_dwell_us: 4.0,
      measure: {{iso: auto, min_object_um3: 10, prefilter: gaussian-3d, blur_correction: psf}}}}
"""


def scan(cli, plan, out):
    done = subprocess.run([cli, "scan", str(plan), "--out", str(out), "-q"], capture_output=True, text=True)
    return done


def test_the_sequence_scans_as_its_pinhole_plan(cli, tmp_path):
    plan = tmp_path / "plan.yaml"
    plan.write_text(EQUIVALENT_PLAN)
    a, b = tmp_path / "useq", tmp_path / "pinhole"
    for p, out in ((EXAMPLE, a), (plan, b)):
        done = scan(cli, p, out)
        assert done.returncode == 0, done.stderr
    name = "bead-two-channel-useq"
    stack_a = tifffile.imread(a / f"{name}.ome.tif")
    stack_b = tifffile.imread(b / f"{name}.ome.tif")
    assert stack_a.shape == stack_b.shape and stack_a.size == 2 * 38 * 128 * 128
    assert np.array_equal(stack_a, stack_b)
    report_a = json.loads((a / f"{name}.report.json").read_text())
    report_b = json.loads((b / f"{name}.report.json").read_text())
    assert report_a["objects"] and report_a["objects"] == report_b["objects"]
    assert {o["channel"] for o in report_a["objects"]} == {"green", "red"}
    assert report_a["settings"] == report_b["settings"]


def sequence(tmp_path, text):
    path = tmp_path / "seq.useq.yaml"
    path.write_text(text.replace("HARDWARE", str(SOURCE_DIR / "config/hardware/sim.yaml"))
                    .replace("DYES", str(SOURCE_DIR / "config/dyes.yaml")))
    return path


BASE = """z_plan: {range: 4, step: 0.5}
channels: [Texas Red]
metadata: {pinhole: {hardware: HARDWARE, dyes: DYES, channels: {Texas Red: {laser_power_pct: 50, gain: 400, pixel_dwell_us: 4}}}}
"""


@pytest.mark.parametrize("change,where,message", [
    ("stage_positions: [{x: 1, y: 2}]\n", "4:18: stage_positions", "must be empty: pinhole images one field of view"),
    ("time_plan: {interval: 1, loops: 3}\n", "4:12: time_plan", "must be null: pinhole has no time-lapse yet"),
    ("z_plan: {range: 4, step: 0.5, go_up: false}\n", "z_plan.go_up", "must be true: pinhole scans from below"),
    ("z_plan: {relative: [0, 1, 3]}\n", "z_plan.relative", "must be evenly spaced and rising"),
    ("channels: [{config: Texas Red, z_offset: 1.5}]\n", "channels[0].z_offset",
     "must be 0: pinhole images every channel at the same z positions"),
    ("channels: [{config: Texas Red, group: Filters}]\n", "channels[0].group", "must be Channel"),
    ("axis_order: tpgcqz\n", "axis_order", "'q' is not an axis"),
    ("channels: [FITC]\n", "channels[0]", "names config 'FITC', which metadata.pinhole.channels does not define"),
    ("channels: [{config: Texas Red, exposure: 20}]\n", "channels[0].exposure", "is given twice"),
])
def test_what_pinhole_cannot_honour_is_refused_at_its_key(cli, tmp_path, change, where, message):
    key = change.split(":")[0]
    text = "".join(line + "\n" for line in BASE.splitlines() if not line.startswith(key + ":")) + change
    done = scan(cli, sequence(tmp_path, text), tmp_path / "out")
    assert done.returncode == 2
    assert where in done.stderr and message in done.stderr, done.stderr


def test_a_relative_range_becomes_a_grid_around_the_focus(cli, tmp_path):
    dry = subprocess.run([cli, "scan", "--dry-run", str(sequence(tmp_path, BASE))], capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    # useq's range 4, step 0.5: -2 .. 2 um around the focus, 9 positions.
    first = dry.stdout.splitlines()[0]
    assert "9 slices" in first and "stack-sequential" in first, first  # useq's default axis order tpgcz


def json_sequence(tmp_path, channel, **pinhole_channel):
    """JSON, as useq's model_dump_json writes it."""
    seq = {
        "z_plan": {"above": 1.0, "below": 1.5, "step": 0.25},
        "axis_order": ["t", "p", "g", "z", "c"],
        "channels": [channel],
        "metadata": {"pinhole": {"hardware": str(SOURCE_DIR / "config/hardware/sim.yaml"),
                                 "dyes": str(SOURCE_DIR / "config/dyes.yaml"),
                                 "channels": {"Texas Red": {"laser_power_pct": 50, "gain": 400,
                                                           **pinhole_channel}}}},
    }
    path = tmp_path / "seq.json"
    path.write_text(json.dumps(seq))
    return path


def test_a_json_sequence(cli, tmp_path):
    # The simulated confocal dwells on each pixel: its time comes from the pinhole section.
    path = json_sequence(tmp_path, {"config": "Texas Red"}, pixel_dwell_us=2.0)
    dry = subprocess.run([cli, "scan", "--dry-run", str(path)], capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    # -1.5 .. +1.0 um around the focus in 0.25 um steps: 11 positions.
    first = dry.stdout.splitlines()[0]
    assert "11 slices" in first and "frame-sequential" in first, first  # 'z' before 'c'


def test_an_exposure_on_a_point_scanner_is_refused_at_its_channel(cli, tmp_path):
    """useq's exposure (ms) is the channel's exposure_us, a camera's: the simulated confocal dwells per pixel."""
    path = json_sequence(tmp_path, {"config": "Texas Red", "exposure": 20.0})
    dry = subprocess.run([cli, "scan", "--dry-run", str(path)], capture_output=True, text=True)
    assert dry.returncode == 2, dry.stdout
    assert f"{path}:1:" in dry.stderr and "channels[0].exposure_us is a camera's" in dry.stderr, dry.stderr
    assert "pixel_dwell_us" in dry.stderr, dry.stderr
