#!/usr/bin/python3
"""Two builds of measure_timer on one stack, their runs alternating.

    compare_builds.py STACK --base BASE/measure_timer --after AFTER/measure_timer
        [--rounds 8] [--psf X,Y,Z] [--stride N ...]

A change's cost, where the VM's speed drifts between processes (docs/
performance.md): each round runs the base build, then the other, on each
pipeline - raw (the default: iso at half-maximum, no prefilter, 10 warm
runs) and recommended (auto iso, gaussian-3d, blur_sigma_um = --psf, 3 warm
runs) at each --stride - and the table gives, per pipeline, the min and the
median over rounds of each round's median thread CPU time, and the range and
median of the after / base ratio within a round. The measured volumes of the
two builds are printed too (the same bits, or not).
"""
import argparse
import json
import statistics as st
import subprocess


def run(binary, stack, extra):
    out = subprocess.run([binary, stack, "--intake", "shared"] + extra, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("stack")
    p.add_argument("--base", required=True)
    p.add_argument("--after", required=True)
    p.add_argument("--rounds", type=int, default=8)
    p.add_argument("--psf", default="0.08678552152871612,0.08678552152871612,0.24680447347658482",
                   help="the PSF's sigmas (um) for the recommended pipeline (default: the demo bead's)")
    p.add_argument("--stride", type=int, action="append", help="auto iso strides (default 1 and 2)")
    a = p.parse_args()
    pipelines = [("raw", ["--repeat", "10"])]
    for s in a.stride or [1, 2]:
        pipelines.append((f"recommended, stride {s}",
                          ["--repeat", "3", "--recommended", a.psf, "--auto-iso-stride", str(s)]))
    cpu = {}      # (pipeline, build) -> per-round medians, ms
    volume = {}   # (pipeline, build) -> set of volumes
    for _ in range(a.rounds):
        for name, extra in pipelines:
            for build, binary in (("base", a.base), ("after", a.after)):
                r = run(binary, a.stack, extra)
                cpu.setdefault((name, build), []).append(1e3 * st.median(r["warm_cpu_s"]))
                volume.setdefault((name, build), set()).add(r["volume_um3"])
    print("| pipeline | base, min / median (ms) | after, min / median (ms) | after / base per round, range (median) | same volume |")
    print("|---|---|---|---|---|")
    for name, _ in pipelines:
        b, f = cpu[(name, "base")], cpu[(name, "after")]
        ratios = [y / x for x, y in zip(b, f)]
        same = volume[(name, "base")] == volume[(name, "after")]
        print(f"| {name} | {min(b):.1f} / {st.median(b):.1f} | {min(f):.1f} / {st.median(f):.1f} | "
              f"{min(ratios):.3f}-{max(ratios):.3f} ({st.median(ratios):.3f}) | {'yes' if same else 'no'} |")


if __name__ == "__main__":
    main()
