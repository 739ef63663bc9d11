#!/usr/bin/env bash
# Installs a built tree into a temporary prefix and builds + runs a consumer project against it
# with find_package(plcrt). Usage: tools/check_install.sh BUILD_DIR
set -euo pipefail
build=${1:?build dir}
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/tests/install_consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer" -j2 >/dev/null
"$tmp/consumer/consumer"
