#!/usr/bin/python3
"""The Python module side by side with the C++ measurer and the Python peers.

    PYTHONPATH=BUILD/python tests/bench/compare_python.py STACK \\
        --measure-timer BUILD/tests/bench/measure_timer --cli BUILD/bin/pinhole

On one stack (the 512 x 512 x 140 bead of `make bench`:
build-bench/tests/bench/data/bead-140.ome.tif), in one Python process,
single-threaded (OMP/TBB/VTK threads 1, VTK's SMP backend Sequential), at one
iso for every tool (the stack's half-maximum, from measure_timer), it times:

  pinhole.measure       the module on the array read by pinhole.read_stack:
                        prefilter none, no blur correction (the peers' raw
                        pipeline); first call and warm
  measure_timer         the C++ measurer on the same settings, slices shared
                        as the module shares them (--intake shared), in its own
                        process: what the binding adds is the ratio of the two,
                        from --pairs samples alternating module and C++ (the
                        faster of --per-sample runs each; the machine's speed
                        drifts), their median ratio
  skimage               marching_cubes (Lewiner) + mesh_surface_area, warm
  vtkFlyingEdges3D      lean (normals, gradients, scalars off): the first
                        Update() in this process, then warm

then the recommended pipeline (auto iso, gaussian-3d, blur correction) in the
module and in measure_timer --recommended, and the whole-process comparison:
`pinhole measure --prefilter none` of the file against tifffile's read plus
VTK's first Update() in this already running interpreter.

Every peer timing excludes importing and reading the file; wall time is the
figure (median of the warm runs), process CPU time is printed beside it.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "TBB_NUM_THREADS"):
    os.environ[var] = "1"
os.environ["VTK_SMP_BACKEND_IN_USE"] = "Sequential"
os.environ["VTK_SMP_MAX_THREADS"] = "1"

import numpy as np  # noqa: E402

import pinhole  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_peers import lean, make_filter, mass_properties, skimage_warm, timed, vtk_image, vtk_single_thread  # noqa: E402,E501


def median_wall(runs):
    return statistics.median(r[0] for r in runs)


def median_cpu(runs):
    return statistics.median(r[1] for r in runs)


def totals(measurement):
    return (sum(o.volume_um3 for o in measurement.objects), sum(o.area_um2 for o in measurement.objects))


def module_runs(volume, voxel, z_um, repeat, **settings):
    out = {}

    def run():
        out["m"] = pinhole.measure(volume, voxel_um=voxel, z_um=z_um, **settings)

    first = timed(run)
    warm = [timed(run) for _ in range(repeat)]
    return first, warm, out["m"]


def paired(volume, voxel, z_um, path, timer, pairs, per_sample, settings, iso=None, recommended=None):
    """Module and C++ samples in alternating order, each the fastest of its runs:
    the medians of wall and CPU time, and of the per-pair ratios module / C++."""
    samples = {"module": [], "cpp": []}
    for i in range(pairs):
        def one_module():
            runs = module_runs(volume, voxel, z_um, per_sample - 1, **settings)[1]
            return min(r[0] for r in runs), min(r[1] for r in runs)

        def one_cpp():
            t = measure_timer(path, timer, per_sample, iso=iso, recommended=recommended)
            return min(t["warm_s"]), min(t["warm_cpu_s"])

        if i % 2 == 0:
            samples["module"].append(one_module())
            samples["cpp"].append(one_cpp())
        else:
            samples["cpp"].append(one_cpp())
            samples["module"].append(one_module())
    out = {}
    for k, name in ((0, "wall"), (1, "cpu")):
        out[f"module_{name}_s"] = statistics.median(m[k] for m in samples["module"])
        out[f"cpp_{name}_s"] = statistics.median(c[k] for c in samples["cpp"])
        out[f"overhead_{name}_pct"] = 100 * (statistics.median(
            m[k] / c[k] for m, c in zip(samples["module"], samples["cpp"])) - 1)
    return out


def measure_timer(path, timer, repeat, iso=None, recommended=None):
    cmd = [timer, path, "--repeat", str(repeat), "--intake", "shared"]
    if iso is not None:
        cmd += ["--iso", repr(iso)]
    if recommended is not None:
        cmd += ["--recommended", ",".join(repr(v) for v in recommended)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def row(name, wall_s, cpu_s, volume, area, ref_wall=None):
    ratio = f"{wall_s / ref_wall:8.2f}x" if ref_wall else " " * 9
    print(f"{name:<40} {wall_s * 1e3:10.1f} {cpu_s * 1e3:10.1f} {ratio} {volume:12.2f} {area:10.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stack")
    ap.add_argument("--measure-timer", required=True, help="BUILD/tests/bench/measure_timer")
    ap.add_argument("--cli", help="BUILD/bin/pinhole: also time the whole-process comparison")
    ap.add_argument("--repeat", type=int, default=11, help="warm runs of pinhole (module and C++)")
    ap.add_argument("--peer-repeat", type=int, default=3, help="warm runs of each peer")
    ap.add_argument("--pairs", type=int, default=9, help="alternating module / C++ samples")
    ap.add_argument("--per-sample", type=int, default=3, help="runs per sample (the fastest counts)")
    ap.add_argument("--blur", default="0.09,0.09,0.25", help="blur_sigma_um of the recommended pipeline")
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()

    pinhole.keep_freed_heap_for_reuse()  # as measure_timer, pinhole and pinholed do
    stack = pinhole.read_stack(args.stack)
    volume = stack.channel(0)
    voxel = stack.voxel_um
    # The peers get a uniform z, as measure_timer gives its measurer.
    z_uniform = [k * voxel[2] for k in range(volume.shape[0])]
    cpp = measure_timer(args.stack, args.measure_timer, args.repeat)
    iso = cpp["iso"]
    raw = dict(iso=iso, prefilter="none", blur_sigma_um=None)

    print(f"stack {args.stack}: {volume.shape[2]}x{volume.shape[1]}x{volume.shape[0]} {volume.dtype}, "
          f"voxel {voxel}, iso {iso:g}; one thread")
    print(f"{'tool':<40} {'wall ms':>10} {'cpu ms':>10} {'vs module':>9} {'volume um3':>12} {'area um2':>10}")

    # VTK's first call before anything else of VTK runs in this process.
    vtk_single_thread()
    image = vtk_image(volume, voxel)
    flying = lean(make_filter("flying-edges"), image, iso)
    vtk_first = timed(flying.Update)
    vtk_first_va = mass_properties(flying.GetOutput())

    first, warm, m = module_runs(volume, voxel, z_uniform, args.repeat, **raw)
    module_wall = median_wall(warm)
    raw_pairs = paired(volume, voxel, z_uniform, args.stack, args.measure_timer, args.pairs, args.per_sample, raw,
                       iso=iso)
    v, a = totals(m)
    row("pinhole.measure (module), warm", module_wall, median_cpu(warm), v, a)
    row("pinhole.measure (module), first call", first[0], first[1], v, a, module_wall)
    row("measure_timer (C++ measurer), warm", statistics.median(cpp["warm_s"]),
        statistics.median(cpp["warm_cpu_s"]), cpp["volume_um3"], cpp["area_um2"], module_wall)
    row("  paired: module", raw_pairs["module_wall_s"], raw_pairs["module_cpu_s"], v, a)
    row("  paired: C++", raw_pairs["cpp_wall_s"], raw_pairs["cpp_cpu_s"], cpp["volume_um3"], cpp["area_um2"],
        raw_pairs["module_wall_s"])

    sk_first, sk_runs, sk_v, sk_a = skimage_warm(volume, voxel, iso, args.peer_repeat)
    row("skimage marching_cubes + area, warm", median_wall(sk_runs), median_cpu(sk_runs), sk_v, sk_a, module_wall)
    row("vtkFlyingEdges3D, first in this process", vtk_first[0], vtk_first[1], *vtk_first_va, module_wall)
    warm_vtk = []
    for _ in range(args.peer_repeat):
        flying.Modified()
        warm_vtk.append(timed(flying.Update))
    row("vtkFlyingEdges3D, warm", median_wall(warm_vtk), median_cpu(warm_vtk), *vtk_first_va, module_wall)

    blur = tuple(float(b) for b in args.blur.split(","))
    rec_first, rec_warm, rec = module_runs(volume, voxel, z_uniform, args.repeat, blur_sigma_um=blur)
    rec_pairs = paired(volume, voxel, z_uniform, args.stack, args.measure_timer, args.pairs, args.per_sample,
                       dict(blur_sigma_um=blur), recommended=blur)
    rec_wall = median_wall(rec_warm)
    print("\nrecommended pipeline (auto iso, gaussian-3d, blur correction):")
    row("pinhole.measure (module), warm", rec_wall, median_cpu(rec_warm), *totals(rec))
    row("  paired: module", rec_pairs["module_wall_s"], rec_pairs["module_cpu_s"], *totals(rec))
    row("  paired: C++ (measure_timer --recommended)", rec_pairs["cpp_wall_s"], rec_pairs["cpp_cpu_s"],
        *totals(rec), rec_pairs["module_wall_s"])

    figures = {
        "iso": iso,
        "module_warm_s": module_wall, "module_first_s": first[0],
        "raw_paired": raw_pairs,
        "skimage_warm_s": median_wall(sk_runs), "vtk_first_s": vtk_first[0], "vtk_warm_s": median_wall(warm_vtk),
        "skimage_over_module": median_wall(sk_runs) / module_wall,
        "vtk_first_over_module": vtk_first[0] / module_wall,
        "recommended_module_warm_s": rec_wall, "recommended_paired": rec_pairs,
    }
    print(f"\nbinding overhead (median of paired ratios): raw {raw_pairs['overhead_wall_pct']:+.1f} % wall, "
          f"{raw_pairs['overhead_cpu_pct']:+.1f} % CPU; recommended {rec_pairs['overhead_wall_pct']:+.1f} % wall, "
          f"{rec_pairs['overhead_cpu_pct']:+.1f} % CPU; module vs skimage {figures['skimage_over_module']:.1f}x, "
          f"vs VTK's first call {figures['vtk_first_over_module']:.1f}x")

    if args.cli:
        import tifffile
        from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

        cli_cmd = [args.cli, "measure", args.stack, "--no-stack-settings", "--prefilter", "none",
                   "--blur-sigma-um", "none", "--iso", repr(iso), "--json"]
        subprocess.run(cli_cmd, check=True, capture_output=True)  # the file in the page cache
        cli_runs = []
        for _ in range(args.peer_repeat):
            w0 = time.perf_counter()
            subprocess.run(cli_cmd, check=True, capture_output=True)
            cli_runs.append(time.perf_counter() - w0)

        def read_and_surface():
            data = tifffile.imread(args.stack)
            data = data.reshape((-1,) + data.shape[-2:])
            f = lean(vtkFlyingEdges3D(), vtk_image(np.ascontiguousarray(data), voxel), iso)
            f.Update()

        peer = timed(read_and_surface)
        cli_wall = statistics.median(cli_runs)
        figures.update(cli_process_s=cli_wall, tifffile_vtk_first_s=peer[0],
                       tifffile_vtk_over_cli=peer[0] / cli_wall)
        print("\nwhole process, from the file:")
        print(f"  pinhole measure --prefilter none (a process each): {cli_wall * 1e3:8.1f} ms")
        print(f"  tifffile.imread + a new vtkFlyingEdges3D Update(): {peer[0] * 1e3:8.1f} ms "
              f"({peer[0] / cli_wall:.2f}x pinhole's)")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(figures, out, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
