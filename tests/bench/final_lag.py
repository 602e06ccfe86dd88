#!/usr/bin/env python3
"""Final-result lag of `pinhole scan`, from the reports' scan.timings.

Runs each plan RUNS times on the simulator and prints, per plan (per entry of a
list of scans), the median and maximum of final_after_last_frame_ms (the scan's
last frame to the last final result), of each channel's
final_after_channel_last_frame_ms, and of wall_s. A benchmark, not a test: the
figures depend on the machine's load (the simulator renders as fast as it can,
so the measurer may still be working through its queue at the last frame).

  tests/bench/final_lag.py [--pinhole build/bin/pinhole] [--runs 5] [PLAN.yaml ...]
"""
import argparse, glob, json, os, statistics, subprocess, sys, tempfile

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pinhole", default=os.path.join(SOURCE, "build/bin/pinhole"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("plans", nargs="*")
    args = ap.parse_args()
    plans = args.plans or sorted(glob.glob(os.path.join(SOURCE, "config/scans/*.yaml")))
    rows = {}  # scan name -> {"lag": [...], "wall": [...], "channels": {name: [...]}}
    for plan in plans:
        for run in range(args.runs):
            with tempfile.TemporaryDirectory(prefix="pinhole-final-lag-") as out:
                r = subprocess.run([args.pinhole, "scan", plan, "-q", "--out", out], capture_output=True, text=True)
                if r.returncode != 0:
                    sys.exit(f"{plan}: pinhole scan exited {r.returncode}: {r.stderr.strip()}")
                for report in sorted(glob.glob(os.path.join(out, "*.report.json"))):
                    with open(report) as f:
                        scan = json.load(f)["scan"]
                    t = scan["timings"]
                    row = rows.setdefault(scan["name"], {"lag": [], "wall": [], "channels": {}})
                    if t["final_after_last_frame_ms"] is not None:
                        row["lag"].append(t["final_after_last_frame_ms"])
                    row["wall"].append(t["wall_s"])
                    for c, ms in t["final_after_channel_last_frame_ms"].items():
                        row["channels"].setdefault(c, []).append(ms)
    print(f"{'scan':<28} {'runs':>4} {'lag med ms':>10} {'lag max ms':>10} {'wall med s':>10}  per channel (median/max ms)")
    for name, row in rows.items():
        lag = row["lag"]
        chans = ", ".join(f"{c} {statistics.median(v):.1f}/{max(v):.1f}" for c, v in row["channels"].items())
        print(f"{name:<28} {len(row['wall']):>4} "
              f"{statistics.median(lag) if lag else float('nan'):>10.1f} {max(lag) if lag else float('nan'):>10.1f} "
              f"{statistics.median(row['wall']):>10.2f}  {chans}")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
