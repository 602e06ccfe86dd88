#!/usr/bin/env bash
# Installs a built tree into a staging directory (DESTDIR) and checks what a lab
# machine would get: the layout, the installed programs and Python module
# running from there, the systemd unit (systemd-analyze verify, and every path
# it names present), the profile it starts with, and a program outside the tree
# built against the installed library through CMake and through pkg-config.
#   tools/check-install.sh BUILD_DIR [STAGE_DIR]     (ctest runs it as install.staging)
set -euo pipefail
build=$(cd "$1" && pwd)
stage=${2:-$build/install-check}
src=$(cd "$(dirname "$0")/.." && pwd)
python=${PINHOLE_PYTHON:-/usr/bin/python3}

cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
prefix=$(cache CMAKE_INSTALL_PREFIX)
libdir=$(cache CMAKE_INSTALL_LIBDIR)
pydir=$(cache PINHOLE_PYTHON_INSTALL_DIR)
case "$prefix" in /usr) etc=/etc ;; *) etc=$prefix/etc ;; esac

rm -rf "$stage"
mkdir -p "$stage"
DESTDIR="$stage" cmake --install "$build" >"$stage.log"
root=$stage$prefix
failures=0
fail() { echo "check-install: $*" >&2; failures=$((failures + 1)); }
need() { for f in "$@"; do [ -e "$stage$f" ] || fail "missing $f"; done; }

need "$prefix/bin/pinhole" "$prefix/bin/pinholed" \
  "$prefix/include/pinhole/processing.hpp" "$prefix/include/pinhole/processing/streaming_measurer.hpp" \
  "$prefix/$libdir/libpinhole_processing.a" \
  "$prefix/$libdir/cmake/pinhole/pinholeConfig.cmake" "$prefix/$libdir/cmake/pinhole/pinholeConfigVersion.cmake" \
  "$prefix/$libdir/cmake/pinhole/pinholeTargets.cmake" "$prefix/$libdir/pkgconfig/pinhole-processing.pc" \
  "$prefix/$pydir/pinhole/__init__.py" "$prefix/$pydir/pinhole/__init__.pyi" "$prefix/$pydir/pinhole/py.typed" \
  "$prefix/share/pinhole/dyes.yaml" "$prefix/share/pinhole/hardware/sim.yaml" \
  "$prefix/share/pinhole/scans/bead-quick.yaml" "$prefix/share/pinhole/specimens/bead.yaml" \
  "$etc/pinhole/hardware/instrument.yaml" \
  "$prefix/lib/systemd/system/pinholed.service" "$prefix/lib/sysusers.d/pinhole.conf" \
  "$prefix/share/doc/pinhole/README.md"
ls "$root/$pydir"/pinhole/_pinhole*.so >/dev/null 2>&1 || fail "missing the extension module in $prefix/$pydir/pinhole"
# Nothing internal: the installed headers are the public ones.
if ls "$root/include/pinhole/processing" | grep -qv '\.hpp$'; then fail "non-header files in include/"; fi
for h in local_operator ellipse_fit_measurer; do
  [ ! -e "$root/include/pinhole/processing/$h.hpp" ] || fail "$h.hpp installed without its library"
done

# The programs and the module run from the stage.
"$root/bin/pinhole" --version >/dev/null || fail "installed pinhole does not run"
"$root/bin/pinholed" --help >/dev/null || fail "installed pinholed does not run"
PYTHONPATH="$root/$pydir" "$python" - "$root/$pydir" <<'PY' || fail "the installed Python module does not measure"
import sys
import numpy as np
import pinhole
assert pinhole.__file__.startswith(sys.argv[1]), pinhole.__file__
z, y, x = np.mgrid[0:20, 0:32, 0:32]
ball = ((x - 16) ** 2 + (y - 16) ** 2 + (2 * (z - 10)) ** 2 < 64).astype(np.uint8) * 200
(o,) = pinhole.measure(ball, (0.1, 0.1, 0.2), iso=100, prefilter="none", blur_sigma_um=None).objects
assert 1.9 < o.volume_um3 < 2.4, o  # a ball of radius 0.8 um: 2.14 um3
PY

# The unit: systemd's own check, on a copy whose paths point into the stage
# (verify resolves them on this machine, whose systemd has the targets the unit names).
unit=$prefix/lib/systemd/system/pinholed.service
if command -v systemd-analyze >/dev/null; then
  staged=(-e "s|$prefix/|$stage$prefix/|g")
  case "$etc" in "$prefix"/*) ;; *) staged+=(-e "s|$etc/|$stage$etc/|g") ;; esac
  sed "${staged[@]}" "$stage$unit" >"$stage/pinholed.service"
  systemd-analyze verify "$stage/pinholed.service" >"$stage/verify.log" 2>&1 \
    || { cat "$stage/verify.log" >&2; fail "systemd-analyze verify $unit"; }
  if grep -q . "$stage/verify.log"; then cat "$stage/verify.log" >&2; fail "systemd-analyze verify warned"; fi
else
  fail "systemd-analyze not installed"
fi
exec_start=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$stage$unit")
[ -x "$stage$exec_start" ] || fail "ExecStart $exec_start is not an installed program"
for f in $(grep -v '^#' "$stage$unit" | sed -n 's/.*--\(hardware\|plan-dir\) \([^ ]*\).*/\2/p'); do need "$f"; done
grep -q '^StateDirectory=pinholed$' "$stage$unit" || fail "the unit has no StateDirectory=pinholed"
grep -q '^u pinhole ' "$root/lib/sysusers.d/pinhole.conf" || fail "sysusers.d does not create the user pinhole"
# The profile's references (dyes, specimen) point into the installed share/pinhole.
for f in $(sed -n 's/^ *\(dyes\|specimen\): \(\/[^ ]*\).*/\2/p' "$stage$etc/pinhole/hardware/instrument.yaml"); do need "$f"; done

# pinholed starts as the unit starts it (its profile, its plan directory, a
# state directory), on a loopback port of its choosing, answers /api/v1/health and
# stops on SIGTERM with exit 0. The profile's absolute paths point into the stage.
sed "${staged[@]}" "$stage$etc/pinhole/hardware/instrument.yaml" >"$stage/instrument.yaml"
mkdir -p "$stage/state"
"$stage$exec_start" --hardware "$stage/instrument.yaml" --plan-dir "$root/share/pinhole/scans" \
  --listen 127.0.0.1:0 --port-file "$stage/port" --state-dir "$stage/state" --log-level warn \
  >"$stage/pinholed.log" 2>&1 &
daemon=$!
for _ in $(seq 100); do [ -s "$stage/port" ] || sleep 0.1; done
if [ -s "$stage/port" ] && curl -sf "http://127.0.0.1:$(cat "$stage/port")/api/v1/health" >"$stage/health.json"; then
  kill -TERM "$daemon"
  wait "$daemon" || fail "pinholed did not exit 0 on SIGTERM"
else
  kill -KILL "$daemon" 2>/dev/null || true
  cat "$stage/pinholed.log" >&2
  fail "the installed pinholed did not start on the installed profile"
fi

# A consumer of the installed library, through its CMake package and through pkg-config.
consumer=$stage/consumer
cmake -S "$src/examples" -B "$consumer" -DCMAKE_PREFIX_PATH="$root" -DCMAKE_BUILD_TYPE=Release \
  >"$stage/consumer.log" 2>&1 || { cat "$stage/consumer.log" >&2; fail "the example does not configure"; }
cmake --build "$consumer" >>"$stage/consumer.log" 2>&1 || { cat "$stage/consumer.log" >&2; fail "the example does not build"; }
"$consumer/measure_stack" || fail "the CMake-built example did not measure its ball"
pc_flags=$(PKG_CONFIG_PATH="$root/$libdir/pkgconfig" pkg-config --cflags --libs pinhole-processing)
# shellcheck disable=SC2086
c++ -std=c++20 -O1 "$src/examples/measure_stack.cpp" $pc_flags -o "$stage/measure_stack_pc" \
  || fail "the example does not build with pkg-config's flags"
"$stage/measure_stack_pc" 1.5 >/dev/null || fail "the pkg-config-built example did not measure its ball"

if [ "$failures" -gt 0 ]; then
  echo "check-install: $failures problem(s) in $stage" >&2
  exit 1
fi
echo "check-install: $stage$prefix laid out, unit verified, consumer built and run"
