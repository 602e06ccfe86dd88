#!/usr/bin/env bash
# Installs the Debian 12 packages pinhole builds, tests and demos with.
# Idempotent: asks apt only for what dpkg does not already list as installed,
# so a second run on a ready machine touches nothing and needs no network.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config ccache
  # libraries of the four layers
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libtiff-dev
  # image operators of the report's segmentation methods (processing/segmentation:
  # local operators, contours and ellipse fits; core and imgproc)
  libopencv-dev
  # pinhole reproduce's plots: PLplot, and its cairo driver for PNG files
  libplplot-dev plplot-driver-cairo
  # OME-XML parsing in acquisition/storage (a real XML parser, not string search)
  libpugixml-dev
  # the daemon: its HTTP server (Boost.Beast and Asio, header-only: every connection
  # asynchronous); the HTTP client of the CLI and the tests (cpp-httplib, header-only);
  # its PNG previews (libpng: OpenCV's imgcodecs would load GDAL into the daemon);
  # curl drives its integration tests
  libboost-dev libcpp-httplib-dev libpng-dev zlib1g-dev curl
  # make fuzz: clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # .ci/run's format and tidy checks (tools/check-format.sh, tools/check-tidy.sh)
  clang-format clang-tidy
  # tests
  libgtest-dev libgmock-dev libbenchmark-dev
  # real readers the integration tests open our stacks with
  python3-tifffile python3-numpy imagej openjdk-17-jdk-headless
  # the Python module (python/) and its tests: pybind11, Debian's python3 headers, pytest
  pybind11-dev python3-pybind11 python3-dev python3-pytest
  # the install check (tools/check-install.sh): systemd-analyze verify of the installed unit
  systemd
  # real drivers (drivers/aravis, drivers/usb, drivers/v4l2) and the fakes their tests run against
  libaravis-dev aravis-tools aravis-tools-cli
  libusb-1.0-0-dev umockdev libumockdev-dev libftdi1-dev
  v4l-utils libv4l-dev
  # network namespaces for the fake GigE Vision camera fixtures (unshare, ip)
  iproute2 util-linux
  # make bench: the peers tests/bench/compare_peers.py times pinhole against, and a profiler
  python3-vtk9 python3-skimage valgrind
  # the live view (web/): node and npm bundle it at build time; its end-to-end
  # test drives it in headless Chromium (playwright-core from npm, the system browser)
  nodejs chromium
)
# Debian's npm, unless the installed nodejs brings its own (NodeSource's does,
# and conflicts with Debian's package).
if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
