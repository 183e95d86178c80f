#!/usr/bin/env bash
# Installs every Debian package that the build, the tests and the benchmarks need.
# Idempotent: packages already installed are skipped, and apt is not touched at all when
# nothing is missing (CI machines are often reused).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git
  # core, simulators and the command-line tool
  libeigen3-dev libembree-dev libpng-dev libssl-dev
  nlohmann-json3-dev libtomlplusplus-dev libcli11-dev libspdlog-dev
  # the daemon: HTTP and events (libmicrohttpd, with TLS for the download links), its store,
  # systemd readiness, watchdog and journal, secrets and encryption at rest (libsodium)
  libmicrohttpd-dev libsqlite3-dev libsystemd-dev libsodium-dev
  # the real rig's drivers (V4L2 cameras, USB head controllers, GPIO lines), and umockdev, which
  # emulates their devices for the tests
  libusb-1.0-0-dev libgpiod-dev gpiod umockdev libumockdev-dev libglib2.0-dev
  # tests: an independent glTF reader to check the glb writer against, node + npm for the
  # Khronos glTF validator (tools/gltf-validator), an HTTP client (with TLS) for the daemon's
  # black-box tests, and openssl to make their certificates
  libtinygltf-dev nodejs libcpp-httplib-dev openssl
  # tests and benchmarks (PCL is the textbook baseline the cloud benchmark compares against)
  libgtest-dev libgmock-dev libbenchmark-dev libpcl-dev
  # fuzzing (scripts/fuzz.sh, docs/fuzzing.md): clang 16 with its libFuzzer, llvm-16's symbolizer
  clang-16 libclang-rt-16-dev llvm-16
  # the touch UI's browser tests: Debian's Chromium, headless (WebGL through SwiftShader), and
  # the font the UI is drawn in
  chromium fonts-liberation
)
# npm is Debian's package unless the installed node brings its own (NodeSource's nodejs does, and
# Debian's npm would conflict with it).
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
