#!/usr/bin/env python3
"""Soak: N consecutive simulated scans through one pinholed, with concurrent clients.

Starts pinholed on a loopback ephemeral port, keeps a few scans queued, and
while they run, CLIENTS threads poll status, list, metrics, health and devices
and one follows every scan's event stream. After each scan it samples the
daemon's resident memory, open file descriptors and threads (from /proc), and
compares the scan's measured objects with the first scan's.

Prints one line per 10 scans and a JSON summary; exits 1 when a scan failed,
numbers differ, or memory (median of the last 20 samples against that of
scans 10 to 29), fds or threads grow past the bounds given.

  tests/soak/soak.py --pinholed build/bin/pinholed --scans 200 --clients 4
"""
import argparse, json, os, shutil, signal, subprocess, sys, tempfile, threading, time, urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))

PLAN = """name: soak
hardware: ../hardware/sim.yaml
stack: {start_um: 0.0, step_um: 0.8, slices: 20, passes: 2}
detector: {roi: {x: 192, y: 192, width: 128, height: 128}}
channels:
  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: 4.0,
     measure: {iso: auto, min_object_um3: 10}}
"""


def metric(api, name):
    for line in api.get("/api/v1/metrics").decode().splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return 0.0


def proc_sample(pid):
    rss_kib = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss_kib = int(line.split()[1])
    return {"rss_mib": rss_kib / 1024.0, "fds": len(os.listdir(f"/proc/{pid}/fd")),
            "threads": len(os.listdir(f"/proc/{pid}/task"))}


class Api:
    def __init__(self, port):
        self.base = f"http://127.0.0.1:{port}"

    def get(self, path, timeout=30):
        with urllib.request.urlopen(self.base + path, timeout=timeout) as r:
            return r.read()

    def json(self, path):
        return json.loads(self.get(path))

    def submit(self, text):
        req = urllib.request.Request(self.base + "/api/v1/scans", data=text.encode(),
                                     headers={"Content-Type": "application/yaml"}, method="POST")
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read())["id"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pinholed", default=os.path.join(SOURCE, "build/bin/pinholed"))
    ap.add_argument("--scans", type=int, default=200)
    ap.add_argument("--clients", type=int, default=4)
    ap.add_argument("--queue", type=int, default=3, help="scans kept waiting in the queue")
    ap.add_argument("--rss-growth-mib", type=float, default=8.0,
                    help="allowed growth of resident memory: the median of the last 20 samples against "
                         "the median of samples 10 to 29 (each sample is taken while the next scan runs, "
                         "so single samples carry that scan's working set)")
    ap.add_argument("--history", type=int, default=None,
                    help="pinholed --history (ended scans kept in memory and listed); default: pinholed's")
    ap.add_argument("--keep", action="store_true", help="keep the state dir")
    args = ap.parse_args()

    state = tempfile.mkdtemp(prefix="pinhole-soak-")
    port_file = os.path.join(state, "port")
    log = open(os.path.join(state, "pinholed.out"), "w")
    command = [args.pinholed, "--hardware", os.path.join(SOURCE, "config/hardware/sim.yaml"),
               "--listen", "127.0.0.1:0", "--state-dir", os.path.join(state, "state"),
               "--port-file", port_file, "--log-level", "warn"]
    if args.history is not None:
        command += ["--history", str(args.history)]
    daemon = subprocess.Popen(command, stdout=log, stderr=log)
    deadline = time.time() + 30
    while not os.path.exists(port_file):
        if daemon.poll() is not None or time.time() > deadline:
            sys.exit("pinholed did not start; see " + log.name)
        time.sleep(0.05)
    api = Api(int(open(port_file).read()))

    stop = threading.Event()
    errors = []
    requests = [0]
    ids = []
    ids_lock = threading.Lock()

    def poller(k):
        paths = ["/api/v1/scans", "/api/v1/metrics", "/api/v1/health", "/api/v1/devices",
                 "/api/v1/scans?order=desc&limit=10"]
        i = 0
        while not stop.is_set():
            try:
                with ids_lock:
                    last = ids[-1] if ids else None
                api.get(paths[(i + k) % len(paths)])
                if last:
                    api.get(f"/api/v1/scans/{last}")
                requests[0] += 2
            except Exception as e:  # noqa: BLE001 - every failure is a finding
                errors.append(f"poller {k}: {e}")
            i += 1
            time.sleep(0.005)

    def follower():
        seen = 0
        while not stop.is_set():
            with ids_lock:
                todo = ids[seen:seen + 1]
            if not todo:
                time.sleep(0.01)
                continue
            try:
                api.get(f"/api/v1/scans/{todo[0]}/events", timeout=120)  # ends when the scan does
            except Exception as e:  # noqa: BLE001
                errors.append(f"follower: {e}")
            seen += 1

    threads = [threading.Thread(target=poller, args=(k,), daemon=True) for k in range(args.clients)]
    threads.append(threading.Thread(target=follower, daemon=True))
    for t in threads:
        t.start()

    samples, first_objects, mismatches, failed = [], None, [], []
    submitted = 0
    started = time.time()
    for n in range(args.scans):
        while submitted < min(args.scans, n + 1 + args.queue):
            sid = api.submit(PLAN)
            with ids_lock:
                ids.append(sid)
            submitted += 1
        sid = ids[n]
        while True:
            s = api.json(f"/api/v1/scans/{sid}")
            if s["state"] in ("done", "failed", "cancelled"):
                break
            time.sleep(0.02)
        if s["state"] != "done":
            failed.append((sid, s["state"], s.get("reason", "")))
            continue
        objects = api.json(f"/api/v1/scans/{sid}/report")["objects"]
        if first_objects is None:
            first_objects = objects
        elif objects != first_objects:
            mismatches.append(sid)
        sample = proc_sample(daemon.pid)
        sample["scan"] = n + 1
        sample["heap_mib"] = metric(api, "pinhole_heap_in_use_bytes") / 2**20
        samples.append(sample)
        if (n + 1) % 10 == 0:
            print(f"scan {n + 1:4d}: rss {sample['rss_mib']:.1f} MiB, heap in use {sample['heap_mib']:.1f} MiB, fds {sample['fds']}, "
                  f"threads {sample['threads']}, {requests[0]} client requests, {len(errors)} client errors",
                  flush=True)
    elapsed = time.time() - started
    in_memory, evicted = metric(api, "pinhole_scans_in_memory"), metric(api, "pinhole_scans_evicted")
    stop.set()
    for t in threads:
        t.join(timeout=5)
    daemon.send_signal(signal.SIGTERM)
    code = daemon.wait(timeout=60)

    def median(values):
        values = sorted(values)
        return values[len(values) // 2] if values else 0.0

    early = [x["rss_mib"] for x in samples[9:29]] or [x["rss_mib"] for x in samples]
    late = [x["rss_mib"] for x in samples[-20:]]
    rss_growth = median(late) - median(early)
    base = samples[min(9, len(samples) - 1)] if samples else {"rss_mib": 0, "fds": 0, "threads": 0}
    last = samples[-1] if samples else base
    summary = {
        "scans": args.scans, "clients": args.clients + 1, "seconds": round(elapsed, 1),
        "client_requests": requests[0], "client_errors": len(errors), "failed_scans": len(failed),
        "scans_with_other_numbers": len(mismatches),
        "rss_mib": {"after_1": round(samples[0]["rss_mib"], 1) if samples else None,
                    "after_10": round(base["rss_mib"], 1), "last": round(last["rss_mib"], 1),
                    "max": round(max(s["rss_mib"] for s in samples), 1) if samples else None,
                    "median_scans_10_to_29": round(median(early), 1), "median_last_20": round(median(late), 1),
                    "growth": round(rss_growth, 1)},
        "fds": {"after_10": base["fds"], "last": last["fds"], "max": max(s["fds"] for s in samples) if samples else None},
        "threads": {"after_10": base["threads"], "last": last["threads"],
                    "max": max(s["threads"] for s in samples) if samples else None},
        "heap_in_use_mib": {"after_10": round(base.get("heap_mib", 0), 1), "last": round(last.get("heap_mib", 0), 1),
                            "max": round(max(s["heap_mib"] for s in samples), 1) if samples else None},
        "scans_in_memory": int(in_memory), "scans_evicted": int(evicted),
        "pinholed_exit": code, "state_dir": state,
    }
    print(json.dumps(summary, indent=2))
    for e in errors[:5]:
        print("client error:", e, file=sys.stderr)
    for f in failed[:5]:
        print("failed scan:", f, file=sys.stderr)
    ok = (not failed and not mismatches and not errors and code == 0
          and rss_growth <= args.rss_growth_mib
          # connections of the clients in flight come and go: a few of slack, not growth
          and last["fds"] <= base["fds"] + args.clients + 2 and last["threads"] <= base["threads"] + args.clients + 2)
    if ok and not args.keep:
        shutil.rmtree(state, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
