#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The vcan test: boots Debian's kernel under qemu-system-x86_64 (TCG, no KVM) with can.ko, can-raw.ko, can-dev.ko and
# vcan.ko and a busybox initramfs holding strider-fw, strider-busim and their shared libraries, brings up vcan0..vcan4
# with the CAN FD MTU (72), runs stand + 4 steps and one injected fault (bus-off) on real SocketCAN, reports over the
# serial console, and checks the reports.
#   vcan_qemu_test.sh FW BUSIM SOURCE_DIR WORK_DIR
# Exit 0 pass, 1 fail, 77 skipped (only when qemu-system-x86_64 cannot run at all).
set -euo pipefail
fw=$1 busim=$2 src=$3 work=$4
t_start=$(date +%s)
log() { echo "vcan-test: $*"; }

# ---- 0. Can qemu run here at all? -----------------------------------------------------------------------------
qemu=$(command -v qemu-system-x86_64 || true)
if [[ -z "$qemu" ]]; then
  log "SKIP: qemu-system-x86_64 is not installed (apt-get install qemu-system-x86); the vcan test needs it"
  exit 77
fi
if ! "$qemu" -version >/dev/null 2>&1; then
  log "SKIP: $qemu does not run on this machine"
  exit 77
fi
busybox_bin=$(command -v busybox || true)
if [[ -z "$busybox_bin" ]] || ldd "$busybox_bin" >/dev/null 2>&1; then
  log "FAIL: a static busybox is needed for the initramfs (apt-get install busybox-static)"
  exit 1
fi
mkdir -p "$work"

# ---- 1. Debian's kernel with the CAN modules (fetched once, kept in the build directory) -------------------------
kdir="$work/kernel"
if ! compgen -G "$kdir/x/boot/vmlinuz-*" >/dev/null; then
  mkdir -p "$kdir"
  (
    cd "$kdir"
    # linux-image-amd64 is a metapackage; the kernel itself is its linux-image-<abi>-amd64 dependency.
    pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
    if [[ -z "$pkg" ]]; then
      log "FAIL: cannot resolve linux-image-amd64's kernel package (apt-get update, Debian sources needed)"
      exit 1
    fi
    log "fetching $pkg (apt-get download, no install)"
    rm -f ./*.deb
    apt-get download "$pkg" >/dev/null 2>apt.err || { cat apt.err; log "FAIL: apt-get download $pkg failed"; exit 1; }
    dpkg -x ./*.deb x
    rm -f ./*.deb
  )
fi
vmlinuz=$(ls "$kdir"/x/boot/vmlinuz-* | head -1)
kver=${vmlinuz##*/vmlinuz-}
mods="$kdir/x/lib/modules/$kver/kernel"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  [[ -f "$mods/$m" ]] || { log "FAIL: $kver has no $m"; exit 1; }
done
log "kernel $kver"

# ---- 2. initramfs ----------------------------------------------------------------------------------------------
root="$work/initramfs"
rm -rf "$root"
mkdir -p "$root"/{bin,sbin,proc,sys,dev,tmp,lib/modules,opt/strider/bin,opt/strider/share/strider}
cp "$busybox_bin" "$root/bin/busybox"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  cp "$mods/$m" "$root/lib/modules/"
done
cp "$fw" "$busim" "$root/opt/strider/bin/"
# Shared libraries (and the dynamic loader) at their host paths.
for exe in "$fw" "$busim"; do
  ldd "$exe" | awk '/=> \//{print $3} /^\s*\/lib/{print $1}' | while read -r lib; do
    dest="$root$(dirname "$lib")"
    mkdir -p "$dest"
    [[ -f "$dest/$(basename "$lib")" ]] || cp -L "$lib" "$dest/"
  done
done
mkdir -p "$root/lib64"
cp -L /lib64/ld-linux-x86-64.so.2 "$root/lib64/"
# Data: the model, parameter files and scenarios (the image's share/strider), plus the test's short walk.
data="$root/opt/strider/share/strider"
cp -r "$src/firmware/robot" "$src/firmware/params" "$src/firmware/scenarios" "$data/"
cp "$src/tests/vcan/walk4.yaml" "$data/scenarios/vcan_walk4.yaml"
cp "$src/tests/vcan/init.sh" "$root/init"
chmod +x "$root/init"
initrd="$work/initrd.gz"
(cd "$root" && find . | cpio -o -H newc 2>/dev/null | gzip -1 >"$initrd")
log "initramfs $(du -h "$initrd" | cut -f1) ($(du -sh "$root" | cut -f1) unpacked)"

# ---- 3. Boot (TCG) ---------------------------------------------------------------------------------------------
console="$work/console.log"
log "booting qemu (TCG, 2 vCPUs); the serial console goes to $console"
set +e
timeout 540 "$qemu" -nographic -no-reboot -m 1536 -smp 2 -accel tcg,thread=multi \
  -kernel "$vmlinuz" -initrd "$initrd" -append "console=ttyS0 quiet panic=-1 rdinit=/init" \
  </dev/null >"$console" 2>&1
qrc=$?
set -e
t_end=$(date +%s)
log "qemu exited with $qrc after $((t_end - t_start)) s (total, including the image build)"
# The console with the firmware's lines, for the CTest log.
# (The firmware's BIOS clears the screen with escape sequences, which can precede the first line: match anywhere.)
grep -a -o -E "(VCAN|STRIDER|strider-).*" "$console" | sed 's/\r$//' || true
if [[ $qrc -eq 124 ]]; then
  log "FAIL: qemu did not finish within 540 s"
  exit 1
fi

# ---- 4. Checks -------------------------------------------------------------------------------------------------
fail=0
field() {  # field LINE KEY -> value of key=value in LINE
  tr ' ' '\n' <<<"$1" | sed -n "s/^$2=//p" | head -1
}
check() {  # check DESCRIPTION CONDITION...
  local what=$1
  shift
  if "$@"; then log "ok   $what"; else log "FAIL $what"; fail=1; fi
}
line() { { grep -a -o "$1.*" "$console" || true; } | sed 's/\r$//' | tail -1; }
setup=$(line "VCAN-SETUP")
walk_fw=$(line "VCAN-WALK STRIDER-FW RESULT")
walk_bs=$(line "VCAN-WALK STRIDER-BUSIM RESULT")
walk_rc=$(line "VCAN-WALK-RC")
fault_fw=$(line "VCAN-FAULT STRIDER-FW RESULT")
fault_bs=$(line "VCAN-FAULT STRIDER-BUSIM RESULT")
fault_rc=$(line "VCAN-FAULT-RC")
check "vcan0..vcan4 up with MTU 72 ($setup)" test "$(field "$setup" mtu72)" = "5"
check "stand + 4 steps: strider-fw exit 0 ($walk_rc)" test "$(field "$walk_rc" fw)" = "0"
check "stand + 4 steps: strider-busim exit 0" test "$(field "$walk_rc" busim)" = "0"
check "stand + 4 steps: no fault latched" test "$(field "$walk_fw" fault)" = "none"
check "stand + 4 steps: the walk ran to its end" test "$(field "$walk_fw" mode)" = "walk"
check "stand + 4 steps: no fall while controlled" test "$(field "$walk_bs" fell_under_control)" = "0"
moved=$(field "$walk_bs" moved_x)
check "stand + 4 steps: walked forward (moved_x = $moved m > 0.3 m)" awk -v m="${moved:-0}" 'BEGIN{exit !(m > 0.3)}'
check "stand + 4 steps: replies were real CAN FD frames (rx_replies > 100000)" \
  awk -v n="$(field "$walk_fw" rx_replies)" 'BEGIN{exit !(n > 100000)}'
check "fault: strider-fw exit 1 (runtime fault) ($fault_rc)" test "$(field "$fault_rc" fw)" = "1"
check "fault: the first fault is bus_off on vcan1" test "$(field "$fault_fw" fault)/$(field "$fault_fw" fault_target)" = "bus_off/vcan1"
eff=$(field "$fault_bs" fault0 | cut -d: -f4)
cyc=$(field "$fault_fw" fault_cycle)
damp=$(field "$fault_bs" first_damping_step)
check "fault: detected within 3 cycles (injected at step $eff, latched at cycle $cyc)" \
  awk -v e="${eff:--99}" -v c="${cyc:-99999}" 'BEGIN{exit !(e > 0 && c - e >= 0 && c - e <= 3)}'
check "fault: the robot was put in damping (first all-damping step $damp)" \
  awk -v e="${eff:--99}" -v d="${damp:--1}" 'BEGIN{exit !(d > 0 && d - e <= 4)}'
check "fault: no fall while controlled" test "$(field "$fault_bs" fell_under_control)" = "0"
log "vcan test took $(( $(date +%s) - t_start )) s"
exit $fail
