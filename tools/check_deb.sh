#!/usr/bin/env bash
# The Debian package end to end: cpack builds plcrt_<version>_<arch>.deb from BUILD_DIR, its
# file list is compared with the list derived from the source tree, its Depends must cover every
# shared library the binary needs, the systemd unit passes `systemd-analyze verify`, and the
# binary extracted from the package runs an emulator diagram on the real-time clock.
# Usage: tools/check_deb.sh BUILD_DIR        (exit 0 pass, 1 fail, 77 skipped)
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
# How long the installed binary runs the emulator diagram: one variable, the argument as
# `plcrt run` takes it.
RUN_DURATION=(--duration "2 s")
RUN_DIAGRAM=share/plcrt/diagrams/seeds/ph_ldr_star.yaml

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check_deb: FAIL: $*" >&2; exit 1; }
for tool in cpack dpkg-deb dpkg-shlibdeps objdump; do
  command -v "$tool" >/dev/null || { echo "check_deb: SKIP: '$tool' is not installed (run tools/setup.sh)"; exit 77; }
done

# 1. Build the package (staging in the temporary directory, not in the build tree).
(cd "$tmp" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1) ||
  { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB failed"; }
debs=("$tmp"/pkg/*.deb)
[ ${#debs[@]} -eq 1 ] && [ -f "${debs[0]}" ] || fail "expected one .deb in $tmp/pkg, found: ${debs[*]}"
deb=${debs[0]}
echo "check_deb: built $(basename "$deb")"

# 2. Control fields.
[ "$(dpkg-deb -f "$deb" Package)" = plcrt ] || fail "Package is '$(dpkg-deb -f "$deb" Package)', expected plcrt"
depends=$(dpkg-deb -f "$deb" Depends)
[ -n "$depends" ] || fail "the package has no Depends"

# 3. The file list against the one derived from the source tree and the install rules' layout.
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
libdir=$(cache CMAKE_INSTALL_LIBDIR)
config=$(cache CMAKE_BUILD_TYPE | tr '[:upper:]' '[:lower:]')
{
  echo usr/bin/plcrt
  for l in runtime blocks diagrams io; do echo "usr/$libdir/libplcrt_$l.a"; done
  for f in plcrtConfig.cmake plcrtConfigVersion.cmake plcrtTargets.cmake "plcrtTargets-$config.cmake"; do
    echo "usr/$libdir/cmake/plcrt/$f"
  done
  echo "usr/lib/systemd/system/plcrt@.service"
  (cd "$src" && for d in runtime blocks diagrams io; do (cd "$d/include" && find . -type f | sed "s|^\./|usr/include/|"); done)
  (cd "$src/diagrams" && find examples seeds emulator -type f | sed 's|^|usr/share/plcrt/diagrams/|')
  echo usr/share/plcrt/doc/README.md
  (cd "$src/docs" && find . -type f | sed 's|^\./|usr/share/plcrt/doc/|')
} | LC_ALL=C sort >"$tmp/expected.txt"
dpkg-deb -c "$deb" | awk '$1 !~ /^d/ { sub(/^\.\//, "", $6); print $6 }' | LC_ALL=C sort >"$tmp/actual.txt"
if ! diff -u "$tmp/expected.txt" "$tmp/actual.txt" >"$tmp/files.diff"; then
  cat "$tmp/files.diff" >&2
  fail "the package's files differ from the expected list (- expected, + in the package)"
fi
echo "check_deb: $(wc -l <"$tmp/actual.txt") files as expected"

# 4. Extract into a root of our own and check that Depends names the package of every shared
# library the binary needs (objdump's NEEDED entries, resolved with ldconfig and dpkg -S).
root=$tmp/root
mkdir -p "$root"
dpkg-deb -x "$deb" "$root"
bin=$root/usr/bin/plcrt
[ -x "$bin" ] || fail "usr/bin/plcrt is not executable in the package"
for lib in $(objdump -p "$bin" | awk '$1 == "NEEDED" { print $2 }'); do
  path=$(ldconfig -p | awk -v l="$lib" '$1 == l && !found { print $NF; found = 1 }')
  [ -n "$path" ] || fail "the binary needs $lib, which ldconfig does not know"
  real=$(readlink -f "$path")
  pkg=$(dpkg -S "$real" 2>/dev/null || dpkg -S "$path" 2>/dev/null || true)
  pkg=${pkg%%:*}
  [ -n "$pkg" ] || fail "no Debian package owns $path ($lib)"
  # Depends: "a (>= 1), b | c": one name per line, versions and spaces dropped, then a fixed match.
  echo "$depends" | tr ',|' '\n\n' | sed 's/(.*)//; s/ //g' | grep -Fxq "$pkg" ||
    fail "$lib is in $pkg, which is not in Depends: $depends"
done
echo "check_deb: Depends covers every library the binary needs ($depends)"

# 5. The unit: ExecStart as documented, and `systemd-analyze verify` of an instance. Verify
# resolves the unit's dependencies (sysinit.target, ...) under --root, so the root gets a copy
# of this machine's unit directory; the package's own files are extracted on top.
unit=$root/usr/lib/systemd/system/plcrt@.service
grep -qx 'ExecStart=/usr/bin/plcrt run /etc/plcrt/%i.station.yaml' "$unit" ||
  fail "the unit's ExecStart is not '/usr/bin/plcrt run /etc/plcrt/%i.station.yaml': $(grep ExecStart "$unit")"
for key in Type=notify Restart=on-failure LimitRTPRIO=99 LimitMEMLOCK=infinity; do
  grep -qx "$key" "$unit" || fail "the unit has no line '$key'"
done
grep -q '^WatchdogSec=' "$unit" || fail "the unit has no WatchdogSec"
if command -v systemd-analyze >/dev/null && [ -d /usr/lib/systemd/system ]; then
  vroot=$tmp/vroot
  mkdir -p "$vroot/usr/lib/systemd"
  cp -a /usr/lib/systemd/system "$vroot/usr/lib/systemd/"
  dpkg-deb -x "$deb" "$vroot"
  # verify exits 0 on settings it ignores with a message; any output is a finding.
  out=$(systemd-analyze verify --root="$vroot" plcrt@ci.service 2>&1) || fail "systemd-analyze verify: $out"
  [ -z "$out" ] || fail "systemd-analyze verify printed: $out"
  echo "check_deb: systemd-analyze verify plcrt@ci.service: clean"
else
  echo "check_deb: SKIP: systemd-analyze is not installed (Debian package systemd, tools/setup.sh installs it)"
  exit 77
fi

# 6. The installed binary, from the package's tree, on an emulator diagram installed with it.
(cd "$root/usr" && "$bin" check "$RUN_DIAGRAM" >/dev/null) || fail "installed plcrt check $RUN_DIAGRAM failed"
t0=$(date +%s%N)
set +e
(cd "$root/usr" && timeout 120 "$bin" run "$RUN_DIAGRAM" "${RUN_DURATION[@]}") >"$tmp/run.out" 2>"$tmp/run.err"
rc=$?
set -e
t1=$(date +%s%N)
cat "$tmp/run.out" "$tmp/run.err"
[ $rc -eq 0 ] || fail "installed plcrt run ${RUN_DURATION[*]} exited $rc"
[ -s "$tmp/run.out" ] || fail "installed plcrt run printed no summary"
wall_ms=$(( (t1 - t0) / 1000000 ))
# A run of 2 s of scans on absolute deadlines cannot end early; ending well before means it did
# not run the diagram.
[ $wall_ms -ge 1900 ] || fail "installed plcrt run ${RUN_DURATION[*]} ended after $wall_ms ms"
echo "check_deb: installed plcrt ran $RUN_DIAGRAM for $wall_ms ms"
echo "check_deb: PASS"
