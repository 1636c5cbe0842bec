#!/bin/busybox sh
# SPDX-License-Identifier: MIT
# /init of the vcan test's initramfs: CAN modules, vcan0..vcan4 with the CAN FD MTU, then strider-busim and
# strider-fw on real SocketCAN: stand + 4 steps, and a bus-off fault. Every result line goes to the serial console.
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
export PATH=/opt/strider/bin:/bin STRIDER_DATA_DIR=/opt/strider/share/strider
for m in can can-raw can-dev vcan; do insmod /lib/modules/$m.ko || echo "VCAN-ERROR insmod $m failed"; done
up=0
for i in 0 1 2 3 4; do
  ip link add dev vcan$i type vcan && ip link set vcan$i mtu 72 && ip link set vcan$i up
  [ "$(cat /sys/class/net/vcan$i/mtu 2>/dev/null)" = "72" ] && up=$((up + 1))
done
echo "VCAN-SETUP kernel=$(uname -r) mtu72=$up cpus=$(nproc)"
IFS_LIST=vcan0,vcan1,vcan2,vcan3,vcan4

# run NAME FW_ARGS -- BUSIM_ARGS: strider-busim in the background, strider-fw in the foreground, both bus-paced.
run() {
  name=$1
  fwargs=$2
  bsargs=$3
  t0=$(date +%s)
  strider-busim --transport can --interfaces $IFS_LIST --idle-exit 60 --quiet $bsargs >/tmp/busim.out 2>/tmp/busim.err &
  bs=$!
  strider-fw --transport can --interfaces $IFS_LIST --pace bus --bus-wait-ms 2000 --probe-timeout 60 --quiet \
    $fwargs >/tmp/fw.out 2>/tmp/fw.err
  fwrc=$?
  # strider-busim ends by itself once every driver was disabled; stop it otherwise.
  i=0
  while kill -0 $bs 2>/dev/null && [ $i -lt 20 ]; do sleep 1; i=$((i + 1)); done
  kill -TERM $bs 2>/dev/null
  wait $bs
  bsrc=$?
  sed "s/^/$name /" /tmp/fw.out
  sed "s/^/$name /" /tmp/busim.out
  sed "s/^/$name stderr /" /tmp/fw.err | head -5
  sed "s/^/$name busim-stderr /" /tmp/busim.err | head -5
  echo "$name-RC fw=$fwrc busim=$bsrc seconds=$(( $(date +%s) - t0 ))"
}
run VCAN-WALK "--scenario vcan_walk4" ""
run VCAN-FAULT "--scenario stand --duration 0.9" "--fault bus_off:vcan1@0.6"
echo "VCAN-DONE"
sync
poweroff -f
