"""The mesh as NumPy arrays is the surface the numbers integrate; read_stack()
reads what pinhole wrote, metadata included, and refuses what the CLI refuses
with the CLI's message."""

import numpy as np
import pytest
import tifffile

import pinhole
from conftest import blurred_ellipsoids, measure_error

VOXEL = (0.1, 0.1, 0.2)


@pytest.mark.parametrize("radii", [(1.5, 1.5, 1.5), (1.0, 1.8, 2.4), (2.2, 1.2, 0.9)])
def test_mesh_is_closed_and_holds_the_measured_area_and_volume(radii):
    stack = blurred_ellipsoids((34, 50, 54), [(2.7, 2.5, 3.4)], [radii], VOXEL, contrast=1800, background=100,
                               noise=30.0, seed=2, dtype=np.uint16)
    m = pinhole.measure(stack, VOXEL, iso=1000.0, prefilter="none", blur_sigma_um=None, mesh=True)
    (o,) = m.objects
    v, f = m.mesh.vertices.astype(np.float64), m.mesh.faces.astype(np.int64)
    assert m.mesh.vertices.dtype == np.float32 and m.mesh.faces.dtype == np.uint32
    assert v.shape[1] == 3 and f.shape[1] == 3 and m.mesh.object_ids.shape == (f.shape[0],)
    assert set(m.mesh.object_ids.tolist()) == {o.id}
    # Closed and consistently oriented: every directed edge's reverse is there once.
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    forward = {tuple(e) for e in edges.tolist()}
    assert len(forward) == len(edges) and all((b, a) in forward for a, b in forward)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    assert area == pytest.approx(o.area_um2, rel=1e-5)
    assert volume == pytest.approx(o.enclosed_volume_um3, rel=1e-5)  # outward normals: positive
    assert pinhole.measure(stack, VOXEL, iso=1000.0, prefilter="none", blur_sigma_um=None).mesh is None


def test_read_stack_reads_the_simulated_bead_and_its_metadata(bead):
    stack = pinhole.read_stack(bead)
    with tifffile.TiffFile(bead) as tif:
        expected = tif.series[0].asarray()
    assert stack.kind == "OME-TIFF"
    assert stack.data.shape == (1, 38, 128, 128) and stack.data.dtype == np.uint8
    assert np.array_equal(stack.data.reshape(expected.shape), expected)
    assert stack.channel_names == ["red"] and stack.channel_index("red") == 0
    assert stack.voxel_um[2] == 0.5 and stack.voxel_um[0] > 0
    z = stack.z_um(0)
    assert z.shape == (38,) and np.all(np.diff(z) > 0)
    assert stack.recorded_settings[0]["prefilter"] == "gaussian-3d"
    assert stack.optics[0]["lens_na"] > 0
    with pytest.raises(ValueError, match=r"channel green: no such channel \(the stack has 0=red\)"):
        stack.channel("green")


@pytest.mark.parametrize("content", [b"", b"II*\x00" + b"\xff" * 60, b"not a tiff at all"])
def test_unreadable_files_raise_stack_error_with_the_cli_message(cli, tmp_path, content):
    path = tmp_path / "broken.tif"
    path.write_bytes(content)
    code, cli_message = measure_error(cli, path)
    assert code == 2
    with pytest.raises(pinhole.StackError) as raised:
        pinhole.read_stack(path)
    assert isinstance(raised.value, OSError)
    assert str(raised.value) == cli_message


def test_a_plain_tiff_without_calibration(tmp_path):
    path = tmp_path / "plain.tif"
    data = np.arange(3 * 5 * 7, dtype=np.uint16).reshape(3, 5, 7)
    tifffile.imwrite(path, data, photometric="minisblack")
    stack = pinhole.read_stack(path)
    assert stack.voxel_um == (None, None, None)
    assert np.array_equal(stack.channel(), data)
    with pytest.raises(ValueError, match="neither plane positions nor the voxel depth"):
        stack.z_um()
