#!/usr/bin/python3
"""pinhole's measurer side by side with the tools people would use instead.

    compare_peers.py STACK --measure-timer build-bench/tests/bench/measure_timer

On one stack file, in one run, single-threaded (OMP/TBB/VTK threads 1, VTK's
SMP backend Sequential), at one iso for every tool (the stack's half-maximum
from pinhole's estimator, unless --iso is given), it times:

  pinhole          measure_timer: StreamingMeasurer fed every slice + result()
                   (surface, volume, area and objects all included)
  vtkFlyingEdges3D lean: ComputeNormals/Gradients/Scalars off; Update() only.
                   "first" = the first Update() in a fresh process (a
                   subprocess per sample), "warm" = repeated Update() on the
                   same filter in one process (heap reused)
  vtkMarchingCubes the same flags, warm
  scikit-image     marching_cubes (Lewiner) + mesh_surface_area, warm

and pinhole again with --parallel N threads (default 2), against its own one
thread, each warm run paired with a one-thread run in alternating order (the
machine's speed drifts), after --settle-ms of untimed runs (a process's
first tens of milliseconds ran both threads on one vCPU): the only
multi-threaded row. --intake shared hands pinhole the slices
without a copy (as the engine hands over its frames, and as the peers read the
array in place); copy, the default, has push() copy each slice.

Every timing excludes starting the interpreter, importing, and reading the
file: all tools get the stack already in memory. Volume and area are computed
outside the timings for the peers (VTK: vtkMassProperties of the output;
scikit-image: the divergence theorem over its triangles), inside them for
pinhole. Wall time is the figure (median of the warm runs); process CPU time
is printed beside it because the development machine is shared.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

# Before numpy/VTK/scikit-image load their thread pools.
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "TBB_NUM_THREADS"):
    os.environ[var] = "1"
os.environ["VTK_SMP_BACKEND_IN_USE"] = "Sequential"
os.environ["VTK_SMP_MAX_THREADS"] = "1"

import numpy as np  # noqa: E402
import tifffile  # noqa: E402


def load(path):
    """(Z, Y, X) array and voxel size (x, y, z) in um from the OME metadata."""
    with tifffile.TiffFile(path) as tif:
        volume = tif.series[0].asarray()
        ome = tif.ome_metadata
    volume = np.ascontiguousarray(volume.reshape((-1,) + volume.shape[-2:]))
    import xml.etree.ElementTree as ET

    pixels = next(e for e in ET.fromstring(ome).iter() if e.tag.endswith("Pixels"))
    size_c = int(pixels.get("SizeC", "1"))
    if size_c > 1:
        # Channel 0, as pinhole measures by default (planes are ZC... interleaved per OME order).
        raise SystemExit(f"{path}: {size_c} channels; give a one-channel stack")
    spacing = tuple(float(pixels.get(k)) for k in ("PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ"))
    return volume, spacing


def vtk_single_thread():
    from vtkmodules.vtkCommonCore import vtkSMPTools

    vtkSMPTools.SetBackend("Sequential")
    vtkSMPTools.Initialize(1)
    return vtkSMPTools.GetBackend()


def vtk_image(volume, spacing):
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkImageData

    image = vtkImageData()
    image.SetDimensions(volume.shape[2], volume.shape[1], volume.shape[0])
    image.SetSpacing(*spacing)
    scalars = numpy_support.numpy_to_vtk(volume.ravel(), deep=False)
    scalars.SetName("values")
    image.GetPointData().SetScalars(scalars)
    image._keep = (volume, scalars)  # the VTK array borrows the numpy buffer
    return image


def lean(filter_, image, iso):
    filter_.SetInputData(image)
    filter_.SetValue(0, iso)
    filter_.ComputeNormalsOff()
    filter_.ComputeGradientsOff()
    filter_.ComputeScalarsOff()
    return filter_


def timed(fn):
    w0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w0, time.process_time() - c0


def mass_properties(polydata):
    from vtkmodules.vtkFiltersCore import vtkMassProperties

    mp = vtkMassProperties()
    mp.SetInputData(polydata)
    mp.Update()
    return mp.GetVolume(), mp.GetSurfaceArea()


def make_filter(kind):
    if kind == "flying-edges":
        from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

        return vtkFlyingEdges3D()
    from vtkmodules.vtkFiltersCore import vtkMarchingCubes

    return vtkMarchingCubes()


def vtk_first(path, iso):
    """Worker: the first Update() of a lean vtkFlyingEdges3D in this fresh process."""
    volume, spacing = load(path)
    backend = vtk_single_thread()
    f = lean(make_filter("flying-edges"), vtk_image(volume, spacing), iso)
    wall, cpu = timed(f.Update)
    v, a = mass_properties(f.GetOutput())
    return {"wall_s": wall, "cpu_s": cpu, "volume_um3": v, "area_um2": a, "backend": backend}


def vtk_warm(kind, image, iso, repeat):
    f = lean(make_filter(kind), image, iso)
    first = timed(f.Update)
    runs = []
    for _ in range(repeat):
        f.Modified()
        runs.append(timed(f.Update))
    v, a = mass_properties(f.GetOutput())
    return first, runs, v, a


def skimage_warm(volume, spacing, iso, repeat):
    from skimage import measure

    zyx = (spacing[2], spacing[1], spacing[0])
    out = {}

    def run():
        verts, faces, _, _ = measure.marching_cubes(volume, level=iso, spacing=zyx, method="lewiner")
        out["area"] = measure.mesh_surface_area(verts, faces)
        out["mesh"] = (verts, faces)

    first = timed(run)
    runs = [timed(run) for _ in range(repeat)]
    verts, faces = out["mesh"]
    tri = verts[faces]
    volume_um3 = abs(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)
    return first, runs, volume_um3, out["area"]


def median(runs, i):
    return statistics.median(r[i] for r in runs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stack")
    ap.add_argument("--measure-timer", help="path of build-bench/tests/bench/measure_timer")
    ap.add_argument("--iso", type=float, help="iso level for every tool (default: pinhole's half-maximum)")
    ap.add_argument("--repeat", type=int, default=5, help="warm runs per peer")
    ap.add_argument("--pinhole-repeat", type=int, default=41,
                    help="pinhole's warm runs (and interleaved pairs): a few ms each, and a handful "
                         "of pairs is too few for a steady two-thread ratio on a VM")
    ap.add_argument("--fresh", type=int, default=3, help="fresh processes for the VTK first call")
    ap.add_argument("--truth", nargs=2, type=float, metavar=("V", "A"), help="true volume (um3) and area (um2)")
    ap.add_argument("--parallel", type=int, default=2, metavar="N",
                    help="also time pinhole with MeasureSettings::threads N, against its one thread (0: skip)")
    ap.add_argument("--intake", choices=["copy", "shared"], default="copy",
                    help="pinhole's slices copied by push() (default) or shared with it")
    ap.add_argument("--settle-ms", type=float, default=200,
                    help="pinhole's untimed runs after its first call, before the warm ones (ms)")
    ap.add_argument("--json", help="also write the figures here")
    ap.add_argument("--worker-vtk-first", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.worker_vtk_first:
        print(json.dumps(vtk_first(args.stack, args.iso)))
        return 0
    if not args.measure_timer:
        ap.error("--measure-timer is required")

    cmd = [args.measure_timer, args.stack, "--repeat", str(args.pinhole_repeat), "--intake", args.intake,
           "--settle-ms", repr(args.settle_ms)]
    if args.iso is not None:
        cmd += ["--iso", repr(args.iso)]
    if args.parallel > 1:
        cmd += ["--paired-threads", str(args.parallel)]  # interleaved with the 1-thread runs
    ph = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    iso = ph["iso"]
    parallel = None
    if args.parallel > 1:
        parallel = {"warm_s": ph["paired_warm_s"], "warm_cpu_s": ph["paired_warm_cpu_s"],
                    "volume_um3": ph["paired_volume_um3"], "area_um2": ph["paired_area_um2"]}

    firsts = []
    for _ in range(args.fresh):
        out = subprocess.run([sys.executable, __file__, args.stack, "--iso", repr(iso), "--worker-vtk-first"],
                             check=True, capture_output=True, text=True, env=os.environ)
        firsts.append(json.loads(out.stdout))

    volume, spacing = load(args.stack)
    backend = vtk_single_thread()
    image = vtk_image(volume, spacing)
    fe_first, fe_runs, fe_v, fe_a = vtk_warm("flying-edges", image, iso, args.repeat)
    mc_first, mc_runs, mc_v, mc_a = vtk_warm("marching-cubes", image, iso, args.repeat)
    sk_first, sk_runs, sk_v, sk_a = skimage_warm(volume, spacing, iso, args.repeat)

    ph_warm = statistics.median(ph["warm_s"])
    ph_warm_cpu = statistics.median(ph["warm_cpu_s"])
    rows = [
        ("pinhole StreamingMeasurer, first call", ph["first_s"], ph["first_cpu_s"], ph["volume_um3"], ph["area_um2"]),
        ("pinhole StreamingMeasurer, warm", ph_warm, ph_warm_cpu, ph["volume_um3"], ph["area_um2"]),
        ("vtkFlyingEdges3D, first call in a fresh process", statistics.median(f["wall_s"] for f in firsts),
         statistics.median(f["cpu_s"] for f in firsts), firsts[0]["volume_um3"], firsts[0]["area_um2"]),
        ("vtkFlyingEdges3D, warm (heap reused)", median(fe_runs, 0), median(fe_runs, 1), fe_v, fe_a),
        ("vtkMarchingCubes, warm", median(mc_runs, 0), median(mc_runs, 1), mc_v, mc_a),
        ("vtkMarchingCubes, first call in this process", mc_first[0], mc_first[1], mc_v, mc_a),
        ("skimage marching_cubes + mesh_surface_area, warm", median(sk_runs, 0), median(sk_runs, 1), sk_v, sk_a),
    ]

    if parallel:
        rows.insert(2, (f"pinhole StreamingMeasurer, {args.parallel} threads, warm", statistics.median(parallel["warm_s"]),
                        statistics.median(parallel["warm_cpu_s"]), parallel["volume_um3"], parallel["area_um2"]))

    nz, ny, nx = volume.shape
    voxels = nx * ny * nz
    print(f"stack {args.stack}: {nx} x {ny} x {nz} ({voxels / 1e6:.1f} Mvoxel), {volume.dtype}, "
          f"voxel {spacing[0]:.4f} x {spacing[1]:.4f} x {spacing[2]:.4f} um, iso {iso:.6g}")
    print(f"single thread: VTK SMP backend {backend} (fresh processes: {firsts[0]['backend']}), "
          f"OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}; warm = median of {args.repeat} "
          f"(pinhole: of {args.pinhole_repeat}), "
          f"fresh = median of {args.fresh} processes; load average {os.getloadavg()[0]:.2f}")
    header = f"| {'tool':50} | {'wall s':>8} | {'CPU s':>8} | {'Mvoxel/s':>8} | {'volume um3':>11} | {'area um2':>9} |"
    if args.truth:
        header += f" {'dV %':>6} | {'dA %':>6} |"
    header += f" {'peer time / pinhole warm':>24} |"
    print(header)
    print("|" + "|".join("-" * (len(c)) for c in header.split("|")[1:-1]) + "|")
    for name, wall, cpu, v, a in rows:
        line = f"| {name:50} | {wall:8.4f} | {cpu:8.4f} | {voxels / wall / 1e6:8.1f} | {v:11.3f} | {a:9.3f} |"
        if args.truth:
            line += f" {100 * (v / args.truth[0] - 1):+6.2f} | {100 * (a / args.truth[1] - 1):+6.2f} |"
        line += f" {wall / ph_warm:24.2f} |"
        print(line)

    fe_warm = median(fe_runs, 0)
    fe_fresh = next(r[1] for r in rows if r[0].startswith("vtkFlyingEdges3D, first call"))
    print(f"pinhole warm vs vtkFlyingEdges3D warm: {fe_warm / ph_warm:.2f}x (target >= 2); "
          f"vs its fresh-process first call: {fe_fresh / ph_warm:.2f}x warm, "
          f"{fe_fresh / ph['first_s']:.2f}x pinhole's own first call (target >= 10)")
    if parallel:
        same = parallel["volume_um3"] == ph["volume_um3"] and parallel["area_um2"] == ph["area_um2"]
        pairs = [one / many for one, many in zip(ph["warm_s"], parallel["warm_s"])]
        print(f"pinhole {args.parallel} threads vs 1, warm wall time: "
              f"{ph_warm / statistics.median(parallel['warm_s']):.2f}x (target >= 1.8 with 2 threads); "
              f"median of the {len(pairs)} interleaved pairs' ratios {statistics.median(pairs):.2f}x; "
              f"numbers {'identical' if same else 'DIFFER'}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"stack": args.stack, "iso": iso, "voxels": voxels, "load_average": os.getloadavg(),
                       "rows": [dict(zip(("tool", "wall_s", "cpu_s", "volume_um3", "area_um2"), r)) for r in rows],
                       "pinhole": ph, "pinhole_parallel": parallel, "vtk_first": firsts}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
