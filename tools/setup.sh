#!/usr/bin/env bash
# Installs every Debian package plcrt needs to build, test and plot. Safe to run twice:
# apt-get install skips what is already there. Needs root (or sudo) and Debian's archive.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config
  libyaml-cpp-dev libeigen3-dev libcli11-dev libfmt-dev libspdlog-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
  libfuzzylite-dev fuzzylite
  libslicot-dev liblapack-dev libblas-dev gfortran
  graphviz python3 python3-numpy python3-matplotlib python3-scipy
  # sd_notify for plcrt run under systemd; the .deb test (dpkg-shlibdeps, systemd-analyze);
  # cyclictest for tools/bench_latency.sh
  libsystemd-dev dpkg-dev systemd rt-tests
  # SocketCAN: libsocketcan (interface state, bit rate, restart) and can-utils (candump, the
  # independent observer of the CAN tests); the CAN stage boots Debian's kernel in qemu
  # (tools/can_vm.sh) with a busybox initramfs, because the build machine's kernel may have no CAN
  libsocketcan-dev can-utils qemu-system-x86 busybox-static cpio
  # clang and its libFuzzer runtime for the CAN decoders' fuzz targets (tools/fuzz_can.sh, soak)
  clang libclang-rt-14-dev
  # Cyclone DDS (C API, idlc, ddsperf for the command latency benchmark), its DDS Security
  # plugins (libddsc0debian, which cyclonedds-dev pulls in anyway; named for what the secure mode
  # loads from it) and openssl for the certificates of that mode (tools/dds_certs.sh)
  cyclonedds-dev cyclonedds-tools libddsc0debian openssl
)
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PKGS[@]} packages present"
fi
