#!/usr/bin/env bash
# Runs a shell command line inside Debian's own kernel, booted in qemu, where SocketCAN exists:
# the CAN modules loaded and vcan0 and vcan1 created and up. For the tests of the SocketCAN
# wrapper on a build machine whose kernel has no CAN (socket(PF_CAN) fails with EAFNOSUPPORT).
#
#   bash tools/can_vm.sh [--timeout SECONDS] [--smp N] [--mem MB] [--console FILE] [--quiet] -- 'command line'
#
# The command runs as root in the current directory, on the host's own file system (shared
# read-write over 9p, so the project's binaries, their shared libraries and can-utils work as
# they are), with /tmp and /run of the VM's own. Its output (stdout and stderr together) is this
# script's stdout; a line on stderr says how long the VM took. PLCRT_*, GTEST_*, *SAN_OPTIONS,
# CTEST_*, PATH, HOME, LANG, LC_* and TZ are passed through. --console FILE keeps the VM's
# console (kernel messages, module loading, /init's time stamps).
# Exit status: the command's; 77 when the VM cannot run here (one line says what is missing);
# 124 when --timeout (default 600 s) killed it; 125 when the VM died before the command ended.
#
# The kernel: the package linux-image-amd64 depends on (linux-image-6.1.0-NN-amd64 on Debian
# 12), fetched once with `apt-get download` and unpacked with dpkg-deb (not installed) into
# ${PLCRT_CAN_VM_CACHE:-~/.cache/plcrt/can-vm}; only the kernel and the modules the VM loads are
# kept (75 MB). PLCRT_CAN_VM_KERNEL=linux-image-... picks another package. The initramfs is
# made on each run (busybox-static, those modules, tools/can_vm_init.sh as /init): a fraction of
# a second.
#
# Boot time under TCG (no /dev/kvm; KVM is used when /dev/kvm is there): the bzImage spends
# 10 s of a 19 s boot decompressing itself, so the script boots the uncompressed vmlinux through
# its PVH entry point instead, and skips the crypto self-tests (cryptomgr.notests, 1 s) and the
# CPU vulnerability mitigations (mitigations=off, 0.9 s). Measured on a 2-core host busy with a
# build: 8 to 10 s for `true`, launch to exit. One virtual CPU (--smp 1, the default) runs the
# CAN tests in half the time two do on that host: two TCG vCPU threads compete with the build
# and with each other's cross-CPU interrupts.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

timeout_s=600
smp=1
mem=1024
quiet=0
console_copy=""
usage() {
  echo "usage: bash tools/can_vm.sh [--timeout SECONDS] [--smp N] [--mem MB] [--console FILE] [--quiet] -- 'command line'" >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case $1 in
    --timeout) [ $# -ge 2 ] || usage; timeout_s=$2; shift 2 ;;
    --timeout=*) timeout_s=${1#*=}; shift ;;
    --smp) [ $# -ge 2 ] || usage; smp=$2; shift 2 ;;
    --mem) [ $# -ge 2 ] || usage; mem=$2; shift 2 ;;
    --console) [ $# -ge 2 ] || usage; console_copy=$2; shift 2 ;;
    --quiet) quiet=1; shift ;;
    --) shift; break ;;
    -h|--help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
    -*) echo "can_vm: unknown option '$1'" >&2; usage ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || usage
cmd="$*"
for n in "$timeout_s" "$smp" "$mem"; do
  [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "can_vm: '$n' is not a positive whole number" >&2; exit 2; }
done

case $PWD/ in
  /tmp/*|/run/*) echo "can_vm: the VM has a /tmp and /run of its own: run from a directory outside them (this is $PWD)" >&2; exit 2 ;;
esac

skip() { echo "can_vm: SKIP: $*" >&2; exit 77; }
say() { [ "$quiet" = 1 ] || echo "can_vm: $*" >&2; }

# ---- what the host needs ----------------------------------------------------------------------
[ "$(uname -m)" = x86_64 ] || skip "needs an x86_64 host (Debian's amd64 kernel under qemu-system-x86_64), this is $(uname -m)"
need() { command -v "$1" >/dev/null || skip "'$1' is not installed (apt-get install $2; tools/setup.sh installs it)"; }
need qemu-system-x86_64 qemu-system-x86
need cpio cpio
need xz xz-utils
need dpkg-deb dpkg
need apt-get apt
need flock util-linux
need timeout coreutils
[ -x /bin/busybox ] || skip "/bin/busybox is missing (apt-get install busybox-static)"
# The initramfs has no C library: only the static build of busybox runs there.
if ldd /bin/busybox >/dev/null 2>&1; then
  skip "/bin/busybox is dynamically linked (apt-get install busybox-static)"
fi
[ -x /bin/bash ] || skip "/bin/bash is missing on the host (the command runs in it)"

# ---- the kernel, fetched and unpacked once -----------------------------------------------------
# The modules the VM loads (their dependencies are added): the 9p file system over virtio-pci
# for the host's files, and SocketCAN: raw and broadcast-manager sockets, the gateway (cangw),
# the virtual interfaces vcan and vxcan.
MODULES="virtio_pci 9pnet_virtio 9p can_raw can_bcm can_gw vcan vxcan"
cache=${PLCRT_CAN_VM_CACHE:-${HOME:-/root}/.cache/plcrt/can-vm}
mkdir -p "$cache" || skip "cannot create the cache directory $cache"
prep=""
work=""
cleanup() {
  [ -z "$prep" ] || rm -rf "$prep"
  [ -z "$work" ] || rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

exec 9>"$cache/.lock"
flock 9  # two runs at once: one prepares, the other waits and reuses

pkg=${PLCRT_CAN_VM_KERNEL:-}
if [ -z "$pkg" ]; then
  # apt-cache takes seconds on a busy machine: its answer is kept until the package lists change.
  lists=$(stat -c '%n %Y %s' /var/lib/apt/lists/*Packages* 2>/dev/null | md5sum | cut -d' ' -f1)
  if [ -f "$cache/resolved" ] && [ "$(head -n 1 "$cache/resolved")" = "$lists" ]; then
    pkg=$(sed -n 2p "$cache/resolved")
  else
    pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*\)$/\1/p' | head -n 1)
    [ -z "$pkg" ] || printf '%s\n%s\n' "$lists" "$pkg" >"$cache/resolved"
  fi
fi
if [ -z "$pkg" ]; then
  # apt knows no linux-image-amd64 (apt-get update never ran, or this is not Debian): a kernel
  # prepared before still serves.
  pkg=$(cd "$cache" && ls -1td linux-image-*/ 2>/dev/null | sed 's|/$||' | while read -r d; do
          [ -f "$d/ready" ] && { echo "$d"; break; }; done || true)
  [ -n "$pkg" ] || skip "apt-cache cannot resolve linux-image-amd64 (run apt-get update) and no kernel is cached in $cache"
fi
kdir=$cache/$pkg

# Prints the path of the uncompressed .ko for module file $1, decompressing into $2.
plain_ko() {
  local f=$1 out=$2/${1##*/}
  case $f in
    *.ko) cp "$f" "$out" ;;
    *.ko.xz) out=${out%.xz}; xz -dc "$f" >"$out" ;;
    *.ko.gz) out=${out%.gz}; gzip -dc "$f" >"$out" ;;
    *.ko.zst) command -v zstd >/dev/null || skip "$f is zstd-compressed and zstd is not installed"
              out=${out%.zst}; zstd -qdc "$f" >"$out" ;;
    *) return 1 ;;
  esac
  echo "$out"
}

prepare() {
  say "preparing $pkg in $cache (once)"
  prep=$(mktemp -d "$cache/.prep.XXXXXX")
  (cd "$prep" && apt-get download "$pkg") >"$prep/apt.log" 2>&1 ||
    skip "cannot download $pkg (apt-get download: $(grep -v '^W:' "$prep/apt.log" | tail -n 1))"
  local deb
  deb=$(ls "$prep"/*.deb 2>/dev/null | head -n 1)
  [ -n "$deb" ] || skip "apt-get download $pkg produced no .deb"
  mkdir "$prep/x" "$prep/out" "$prep/out/modules"
  dpkg-deb -x "$deb" "$prep/x" || skip "dpkg-deb -x cannot unpack $deb"
  rm -f "$deb"
  local vmlinuz kver mdir
  vmlinuz=$(ls "$prep"/x/boot/vmlinuz-* 2>/dev/null | head -n 1)
  [ -n "$vmlinuz" ] || skip "$pkg has no /boot/vmlinuz-*"
  kver=${vmlinuz##*/vmlinuz-}
  mdir=$prep/x/lib/modules/$kver
  [ -f "$mdir/modules.order" ] || skip "$pkg has no lib/modules/$kver/modules.order"

  # Module dependencies from each module's own .modinfo ("depends=a,b"): the package carries no
  # modules.dep (depmod makes it at installation), and the host may have no kmod.
  declare -A path_of=() builtin=() seen=()
  local p n
  while read -r p; do n=${p##*/}; n=${n%%.ko*}; path_of[${n//-/_}]=$p; done <"$mdir/modules.order"
  if [ -f "$mdir/modules.builtin" ]; then
    while read -r p; do n=${p##*/}; n=${n%%.ko*}; builtin[${n//-/_}]=1; done <"$mdir/modules.builtin"
  fi
  local order=()
  visit() {  # depth first: a module's dependencies before it
    local m=${1//-/_} by=$2 f ko deps d
    [ -z "${seen[$m]:-}" ] || return 0
    seen[$m]=1
    [ -z "${builtin[$m]:-}" ] || return 0
    [ -n "${path_of[$m]:-}" ] || skip "module $m (needed by $by) is neither built into nor shipped with $pkg"
    f=$mdir/${path_of[$m]}
    for ko in "$f" "$f.xz" "$f.zst" "$f.gz" "${f%.ko*}.ko"; do [ -f "$ko" ] && break; done
    [ -f "$ko" ] || skip "module $m: ${path_of[$m]} is listed but missing in $pkg"
    ko=$(plain_ko "$ko" "$prep/out/modules") || skip "module $m: cannot read $ko"
    deps=$(tr '\0' '\n' <"$ko" | sed -n 's/^depends=//p' | head -n 1)
    for d in ${deps//,/ }; do visit "$d" "$m"; done
    order+=("${ko##*/}")
  }
  for n in $MODULES; do visit "$n" "the VM"; done
  printf '%s\n' "${order[@]}" >"$prep/out/modules.load"

  # The kernel. An x86 bzImage decompresses itself, which takes 10 s under TCG; a kernel with
  # CONFIG_PVH boots as the plain ELF vmlinux through its PVH entry note, which qemu loads
  # directly. The vmlinux is the payload of the bzImage: find its compressed stream, unpack it.
  cp "$vmlinuz" "$prep/out/vmlinuz"
  local config=$prep/x/boot/config-$kver magic="" unpack=() off
  if grep -q '^CONFIG_PVH=y' "$config" 2>/dev/null; then
    if grep -q '^CONFIG_KERNEL_XZ=y' "$config"; then magic='\xfd7zXZ\x00'; unpack=(xz -dc --single-stream)
    elif grep -q '^CONFIG_KERNEL_ZSTD=y' "$config" && command -v zstd >/dev/null; then magic='\x28\xb5\x2f\xfd'; unpack=(zstd -qdc)
    elif grep -q '^CONFIG_KERNEL_GZIP=y' "$config"; then magic='\x1f\x8b\x08\x00'; unpack=(gzip -dc)
    fi
  fi
  if [ -n "$magic" ]; then
    for off in $(LC_ALL=C grep -obUaP "$magic" "$vmlinuz" | cut -d: -f1 | head -n 4); do
      tail -c +$((off + 1)) "$vmlinuz" | "${unpack[@]}" >"$prep/out/vmlinux" 2>/dev/null || true
      if [ "$(head -c 4 "$prep/out/vmlinux" | od -An -c | tr -d ' ')" = '177ELF' ]; then break; fi
      rm -f "$prep/out/vmlinux"
    done
  fi
  echo "$kver" >"$prep/out/version"
  echo "$MODULES" >"$prep/out/ready"
  rm -rf "$kdir"
  mv "$prep/out" "$kdir"
  rm -rf "$prep"
  prep=""
}
if [ ! -f "$kdir/ready" ] || [ "$(cat "$kdir/ready")" != "$MODULES" ]; then prepare; fi
exec 9>&-  # the cache is ready: let other runs go
kver=$(cat "$kdir/version")
kernel=$kdir/vmlinux
[ -f "$kernel" ] || kernel=$kdir/vmlinuz

# ---- this run's initramfs ------------------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/can_vm.XXXXXX")
root=$work/root
mkdir -p "$root/bin" "$root/lib/modules" "$root/can_vm" "$root/proc" "$root/sys" "$root/dev" "$root/host"
cp /bin/busybox "$root/bin/busybox"
while read -r ko; do cp "$kdir/modules/$ko" "$root/lib/modules/"; done <"$kdir/modules.load"
cp "$kdir/modules.load" "$root/can_vm/modules"
cp "$here/can_vm_init.sh" "$root/init"
chmod 755 "$root/init"
echo "vcan0 vcan1" >"$root/can_vm/ifaces"
{
  echo "# made by tools/can_vm.sh: the command line and the environment it runs in"
  while read -r v; do
    case $v in
      PLCRT_*|GTEST_*|*SAN_OPTIONS|CTEST_*|PATH|HOME|LANG|LC_*|TZ) declare -p "$v" ;;
    esac
  done < <(compgen -e)
  # gtest and friends colour their output on a terminal (ttyS1 is one): only when ours is too.
  if [ -t 1 ]; then declare -p TERM 2>/dev/null || echo 'export TERM=dumb'; else echo 'export TERM=dumb'; fi
  printf 'cd -- %q || exit 126\n' "$PWD"
  printf '%s\n' "$cmd"
} >"$root/can_vm/run.sh"
(cd "$root" && find . | cpio -o -H newc --quiet) >"$work/initrd.cpio"

# ---- the VM ------------------------------------------------------------------------------------
accel=(-accel tcg,thread=multi -cpu max)
engine=TCG
if [ -w /dev/kvm ] && [ -r /dev/kvm ]; then accel=(-accel kvm -cpu host); engine=KVM; fi
qemu=(qemu-system-x86_64 -nodefaults -no-user-config -display none -no-reboot
      "${accel[@]}" -smp "$smp" -m "$mem"
      -kernel "$kernel" -initrd "$work/initrd.cpio"
      -append "console=ttyS0 panic=-1 quiet cryptomgr.notests mitigations=off"
      # The host's root, read-write; security_model=none: files are created as the user running
      # qemu, as if the command ran on the host; multidevs=remap keeps inode numbers unique
      # across the host's mounts.
      -virtfs "local,path=/,mount_tag=hostroot,security_model=none,multidevs=remap,id=hostroot"
      # ttyS0: the kernel's console and /init's messages, to a file; ttyS1: the command's output.
      -chardev "file,id=console,path=$work/console.log" -serial chardev:console
      -serial stdio)
t0=$(date +%s%N)
set +e
# --foreground: qemu stays in our process group, so Ctrl-C reaches it. `cat` gives qemu a pipe of
# its own as stdout, so it cannot change the flags of the caller's terminal or file.
timeout --foreground --kill-after=10 "$timeout_s" "${qemu[@]}" </dev/null 2>"$work/qemu.err" | cat
st=("${PIPESTATUS[@]}")
set -e
t1=$(date +%s%N)
total=$(( (t1 - t0) / 1000000 ))
con=$work/console.log
[ -z "$console_copy" ] || cp "$con" "$console_copy" 2>/dev/null || echo "can_vm: cannot write $console_copy" >&2
tail_console() {
  echo "can_vm: last lines of the VM's console:" >&2
  tail -n 25 "$con" 2>/dev/null | sed 's/^/  | /' >&2 || true
  [ ! -s "$work/qemu.err" ] || sed 's/^/  qemu: /' "$work/qemu.err" >&2
}
if [ "${st[0]}" = 124 ] || [ "${st[0]}" = 137 ]; then
  echo "can_vm: timed out after $timeout_s s: qemu killed (--timeout SECONDS to allow more)" >&2
  tail_console
  exit 124
fi
grep -h '^can_vm: SKIP:' "$con" >&2 2>/dev/null || true
rc=$(sed -n 's/^CAN_VM_EXIT=\([0-9][0-9]*\).*/\1/p' "$con" 2>/dev/null | tail -n 1)
if [ -z "$rc" ]; then
  echo "can_vm: the VM stopped before the command finished (qemu exit status ${st[0]})" >&2
  tail_console
  exit 125
fi
start=$(sed -n 's/^can_vm: command starts at \([0-9.]*\) s/\1/p' "$con" | tail -n 1)
end=$(sed -n 's/^can_vm: command ended at \([0-9.]*\) s/\1/p' "$con" | tail -n 1)
if [ -n "$start" ] && [ -n "$end" ]; then
  cmd_ms=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%d", (b - a) * 1000 }')
  # Boot and power-off: the whole run less the command.
  say "$(awk -v t="$total" -v c="$cmd_ms" -v k="$kver" -v e="$engine" -v n="$smp" -v r="$rc" 'BEGIN {
    printf "linux %s (%s, %d CPUs): boot and power-off %.1f s, command %.1f s, total %.1f s, exit %d",
           k, e, n, (t - c) / 1000, c / 1000, t / 1000, r }')"
fi
exit "$rc"
