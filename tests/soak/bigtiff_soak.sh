#!/usr/bin/env bash
# One real stack over 4 GiB, end to end: `pinhole scan` of
# tests/soak/plans/bigtiff-2048-16bit.yaml (520 planes of 2048 x 2048 x 16 bit,
# 4.36 GB) on the simulator, then the checks the small BigTIFF tests make with a
# lowered limit, on the real thing: the dry run and the report say BigTIFF, the
# file is over 4 GiB and is BigTIFF, tifffile opens it with the OME calibration
# and the z order, and `pinhole measure` of the file gives the live numbers to the bit.
#
# Not part of `make test` (minutes, and about 9 GB of disk while the z-ordered
# copy is made). Prints the figures; exit 1 on any failed check.
#
#   tests/soak/bigtiff_soak.sh [build/bin/pinhole] [OUT_DIR]     (OUT_DIR is removed afterwards unless KEEP=1)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
pinhole=${1:-$source_dir/build/bin/pinhole}
out=${2:-$(mktemp -d /tmp/pinhole-bigtiff-soak.XXXXXX)}
plan=$here/plans/bigtiff-2048-16bit.yaml
python=/usr/bin/python3
mkdir -p "$out"
[[ ${KEEP:-0} == 1 ]] || trap 'rm -rf "$out"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
now() { date +%s.%N; }

"$pinhole" scan --dry-run "$plan" | tee "$out/dry-run.txt" | grep '^stack:'
grep -q '^stack: .*: BigTIFF' "$out/dry-run.txt" || fail "the dry run does not say BigTIFF"

t0=$(now)
"$pinhole" scan "$plan" -q --out "$out" > "$out/scan.txt" || { cat "$out/scan.txt"; fail "pinhole scan failed"; }
t1=$(now)
stack=$out/bigtiff-2048-16bit.ome.tif
report=$out/bigtiff-2048-16bit.report.json
[[ -f $stack ]] || fail "no stack written"
[[ ! -e $stack.partial ]] || fail "the partial file is still there"

t2=$(now)
"$pinhole" measure --json --prefilter none \
  --min-object-um3 "$($python -c 'import json,sys; print(json.load(open(sys.argv[1]))["settings"]["min_object_um3"])' "$report")" \
  --auto-iso-stride "$($python -c 'import json,sys; print(json.load(open(sys.argv[1]))["settings"]["auto_iso_stride"])' "$report")" \
  "$stack" > "$out/measure.json" || fail "pinhole measure failed"
t3=$(now)

$python - "$stack" "$report" "$out/measure.json" "$t0" "$t1" "$t2" "$t3" <<'PY'
import json, os, sys, time
import xml.etree.ElementTree as ET
import tifffile

stack, report_path, measure_path = sys.argv[1:4]
t0, t1, t2, t3 = map(float, sys.argv[4:8])
report, measured = json.load(open(report_path)), json.load(open(measure_path))
problems = []
def check(ok, what):
    if not ok:
        problems.append(what)

scan = report["scan"]
size = os.path.getsize(stack)
check(scan["state"] == "completed", f"scan state {scan['state']}: {scan['reason']}")
check(scan["stack_bigtiff"] is True, "report: stack_bigtiff is not true")
check(scan["planes_written"] == 520, f"report: {scan['planes_written']} planes written")
check(size > 4 * 2**30, f"the file is {size} bytes, not over 4 GiB")
check(all(c["dropped"] == 0 for c in scan["counters"]), "a sink dropped frames")

t4 = time.monotonic()
with tifffile.TiffFile(stack) as tif:
    check(tif.is_bigtiff, "tifffile: not BigTIFF")
    check(tif.is_ome, "tifffile: not OME")
    series = tif.series[0]
    check(list(series.shape) == [520, 2048, 2048], f"tifffile: shape {series.shape}")
    check(str(series.dtype) == "uint16", f"tifffile: dtype {series.dtype}")
    ome = ET.fromstring(tif.ome_metadata)
    ns = {"ome": ome.tag.split("}")[0].strip("{")}
    pixels = ome.find("ome:Image/ome:Pixels", ns)
    px, pz = float(pixels.get("PhysicalSizeX")), float(pixels.get("PhysicalSizeZ"))
    check(abs(px - 0.1946) < 1e-9, f"tifffile: PhysicalSizeX {px}")
    check(abs(pz - 0.05) < 1e-9, f"tifffile: PhysicalSizeZ {pz}")
    check([c.get("Name") for c in pixels.findall("ome:Channel", ns)] == ["green"], "tifffile: channel names")
    zs = [float(p.get("PositionZ")) for p in sorted(pixels.findall("ome:Plane", ns), key=lambda p: int(p.get("TheZ")))]
    check(len(zs) == 520 and all(b > a for a, b in zip(zs, zs[1:])), "tifffile: PositionZ not strictly increasing")
    # The last plane lies past 4 GiB: read it (and a few more) as tifffile sees them.
    last = series.pages[519]
    check(last.dataoffsets[0] > 2**32, f"the last plane starts at byte {last.dataoffsets[0]}, not past 4 GiB")
    means = [float(series.pages[i].asarray().mean()) for i in (0, 260, 519)]
t5 = time.monotonic()

live = report["objects"]
check(len(live) == len(measured["objects"]) and len(live) > 0,
      f"{len(live)} objects live, {len(measured['objects'])} measured from the file")
for a, b in zip(live, measured["objects"]):
    for key in ("volume_um3", "enclosed_volume_um3", "area_um2", "centroid_um", "voxels"):
        check(a[key] == b[key], f"object {a['id']}: {key} live {a[key]} vs file {b[key]}")
check(report["settings"]["iso"] == measured["settings"]["iso"], "iso differs")

print(json.dumps({
    "file_bytes": size, "file_gib": round(size / 2**30, 3), "planes": 520,
    "scan_wall_s": round(t1 - t0, 1), "report_wall_s": round(scan["timings"]["wall_s"], 1),
    "final_after_last_frame_ms": scan["timings"]["final_after_last_frame_ms"],
    "measure_file_s": round(t3 - t2, 1), "tifffile_s": round(t5 - t4, 1),
    "tifffile": {"is_bigtiff": True, "shape": [520, 2048, 2048], "PhysicalSizeX": px, "PhysicalSizeZ": pz,
                 "plane_means_0_260_519": [round(m, 1) for m in means]},
    "objects": len(live), "problems": problems}, indent=1))
sys.exit(1 if problems else 0)
PY
echo "bigtiff soak: OK"
