#!/bin/busybox sh
# /init of the initramfs that tools/can_vm.sh builds: runs as PID 1 in Debian's kernel under
# qemu. It loads the modules listed in /can_vm/modules (in that order: dependencies first),
# mounts the host's root file system (9p, tag hostroot) on /host, creates vcan0 and vcan1, then
# runs /can_vm/run.sh chrooted into the host's file system with its output on the second serial
# port (ttyS1, the caller's stdout), and reports the exit status on the console (ttyS0) as
# CAN_VM_EXIT=N before powering off. Nothing here may read stdin: there is none.
/bin/busybox mkdir -p /proc /sys /dev /host
/bin/busybox --install -s /bin
export PATH=/bin

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

finish() {
  sync
  echo "can_vm: powering off at $(cut -d' ' -f1 /proc/uptime) s"
  echo "CAN_VM_EXIT=$1"
  poweroff -f
  # poweroff -f does not return; if it ever did, PID 1 exiting makes the kernel panic
  # (panic=-1: reboot at once, and qemu -no-reboot quits).
  sleep 5
  exit "$1"
}
# A missing piece of the VM (not of the command): the host script exits 77 with this line.
fail() {
  echo "can_vm: SKIP: $*"
  finish 77
}

while read -r m; do
  [ -n "$m" ] || continue
  insmod "/lib/modules/$m" || fail "insmod $m failed in the VM's kernel"
done </can_vm/modules
echo "can_vm: $(wc -l </can_vm/modules) modules loaded at $(cut -d' ' -f1 /proc/uptime) s"

# cache=loose: the VM keeps the pages it read, which makes starting a test binary and its
# shared libraries 1.4 s instead of 2.2 s (measured under TCG); what the command writes reaches
# the host at the latest with the sync before power-off. (A larger msize made no difference.)
mount -t 9p -o trans=virtio,version=9p2000.L,cache=loose hostroot /host ||
  fail "cannot mount the host's root file system over 9p"

for i in $(cat /can_vm/ifaces); do
  ip link add dev "$i" type vcan || fail "ip link add dev $i type vcan failed"
  ip link set "$i" up || fail "ip link set $i up failed"
done

# The command's view: the host's files, the VM's own kernel interfaces, and /tmp and /run of its
# own (tmpfs) so that it never trips over the host's sockets and lock files there.
mount -t proc proc /host/proc
mount -t sysfs sysfs /host/sys
mount -t devtmpfs devtmpfs /host/dev
mkdir -p /host/dev/pts /host/dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
cp /can_vm/run.sh /host/run/can_vm_run.sh

stty -F /dev/ttyS1 raw -echo 2>/dev/null
echo "can_vm: command starts at $(cut -d' ' -f1 /proc/uptime) s"
chroot /host /bin/bash /run/can_vm_run.sh </dev/null >/dev/ttyS1 2>&1
rc=$?
echo "can_vm: command ended at $(cut -d' ' -f1 /proc/uptime) s"
umount /host/dev/pts /host/dev/shm /host/dev /host/tmp /host/run /host/proc /host/sys 2>/dev/null
finish "$rc"
