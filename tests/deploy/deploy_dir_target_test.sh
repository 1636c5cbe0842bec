#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Deploys the image of this build tree to a directory target with tools/deploy and checks it independently: the
# installed files against the source tree and the .deb, the manifest (fields, completeness, SHA-256), the version
# that strider-fw --version reports, the units, the CAN bring-up commands; then that a tampered file, a package
# whose manifest disagrees with its version, and a rollback behave.
#   deploy_dir_target_test.sh SOURCE_DIR BUILD_DIR          (exit 77 = skipped: this tree builds no strider-fw)
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 SOURCE_DIR BUILD_DIR" >&2; exit 2; }
src=$(realpath "$1") build=$(realpath "$2")
deploy="$src/tools/deploy"
if [[ ! -x "$build/firmware/strider-fw" ]]; then
  echo "SKIP: $build/firmware/strider-fw is not built (no strider-fw target in this tree): nothing to deploy"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target="$tmp/robot" pkgs="$tmp/packages"
failures=0
check() {  # check DESCRIPTION COMMAND...: runs COMMAND, reports, counts failures
  local what="$1"; shift
  if "$@" >"$tmp/check.out" 2>&1; then echo "ok   $what"; else
    echo "FAIL $what"; sed 's/^/       /' "$tmp/check.out" | head -20; failures=$((failures + 1)); fi
}

echo "== deploy $build to dir:$target"
"$deploy" --build-dir "$build" --no-configure --no-build --package-dir "$pkgs" "dir:$target"
deb=$(ls "$pkgs"/strider-fw_*.deb)
version=$(dpkg-deb -f "$deb" Version)
usr="$target/usr"
manifest="$usr/share/strider/MANIFEST"

echo "== installed files"
for f in bin/strider-fw share/strider/robot/draco3.urdf share/strider/params/can_topology.yaml \
         share/strider/params/can_topology_classic.yaml share/strider/scenarios/stand.yaml \
         share/strider/can/can-links.conf lib/strider/strider-can-up share/strider/MANIFEST \
         lib/systemd/system/strider-fw.service lib/systemd/system/strider-can.service; do
  check "installed: /usr/$f" test -s "$usr/$f"
done
check "strider-fw and strider-can-up are executable" test -x "$usr/bin/strider-fw" -a -x "$usr/lib/strider/strider-can-up"
for d in robot params scenarios; do
  check "share/strider/$d equals firmware/$d" diff -r "$src/firmware/$d" "$usr/share/strider/$d"
done
check "no strider-sim (ODE) in the image" test ! -e "$usr/bin/strider-sim"
check "strider-fw does not link ODE" bash -c "! readelf -d '$usr/bin/strider-fw' | grep -q 'libode'"

echo "== manifest"
for field in package version commit source_tree build_type toolchain compiler cxx_flags warning_flags linker_flags; do
  check "manifest has '$field:'" grep -q "^$field: " "$manifest"
done
check "manifest package line is the .deb's version" grep -qxF "package: strider-fw $version" "$manifest"
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
check "manifest build type is the tree's ($build_type)" grep -qxF "build_type: $build_type" "$manifest"
sed '1,/^files:/d' "$manifest" | awk '{print $2}' | sort >"$tmp/listed"
dpkg-deb --fsys-tarfile "$deb" | tar -t | sed -n 's|^\./usr/||p' | grep -v -e '/$' -e '^$' | grep -vx 'share/strider/MANIFEST' | sort >"$tmp/packaged"
check "manifest lists exactly the packaged files (but itself)" diff "$tmp/packaged" "$tmp/listed"
check "manifest file count line matches" grep -qx "files: $(wc -l <"$tmp/listed") (sha256, relative to the install prefix)" "$manifest"
check "installed files match the manifest hashes" bash -c "cd '$usr' && sed '1,/^files:/d' share/strider/MANIFEST | sha256sum -c --strict --quiet -"
check "manifest hash of strider-fw is the .deb's binary" bash -c \
  "grep -qx \"\$(dpkg-deb --fsys-tarfile '$deb' | tar -xO ./usr/bin/strider-fw | sha256sum | cut -d' ' -f1)  bin/strider-fw\" '$manifest'"

echo "== version"
"$usr/bin/strider-fw" --version >"$tmp/version.txt"
first=$(head -1 "$tmp/version.txt")
commit=$(sed -n 's/^commit: //p' "$manifest")
project_version=$(sed -n 's/^version: //p' "$manifest")
check "--version first line names program, version, commit, build type ($first)" \
  bash -c "[[ '$first' == 'strider-fw $project_version (commit $commit, $build_type, '* ]]"
check "--version prints the installed MANIFEST" bash -c "diff <(sed 1d '$tmp/version.txt') '$manifest'"

echo "== package metadata"
dpkg-deb -f "$deb" Package Depends Architecture >"$tmp/control"
check "package is strider-fw" grep -qx "Package: strider-fw" "$tmp/control"
check "Depends from dpkg-shlibdeps (libc6, libstdc++6, Ipopt)" \
  bash -c "grep '^Depends:' '$tmp/control' | grep -q 'libc6' && grep '^Depends:' '$tmp/control' | grep -q 'libstdc++6' && grep '^Depends:' '$tmp/control' | grep -q 'coinor-libipopt1v5'"
check "Depends names iproute2 and systemd" bash -c "grep '^Depends:' '$tmp/control' | grep -q 'iproute2' && grep '^Depends:' '$tmp/control' | grep -q 'systemd'"
dpkg-deb -e "$deb" "$tmp/control.d"
check "maintainer scripts postinst/prerm/postrm are executable" test -x "$tmp/control.d/postinst" -a -x "$tmp/control.d/prerm" -a -x "$tmp/control.d/postrm"
check "postinst does not start the controller" bash -c \
  "! grep -v '^[[:space:]]*#' '$tmp/control.d/postinst' | grep -Eq 'systemctl .*(start|restart|enable).*strider-fw'"

echo "== systemd units"
fw_unit="$usr/lib/systemd/system/strider-fw.service" can_unit="$usr/lib/systemd/system/strider-can.service"
for kv in "Requires=strider-can.service" "After=strider-can.service" "Restart=on-failure" "RestartPreventExitStatus=2" \
          "LimitRTPRIO=99" "LimitMEMLOCK=infinity" 'ExecStart=/usr/bin/strider-fw $STRIDER_FW_ARGS'; do
  check "strider-fw.service: $kv" grep -qxF "$kv" "$fw_unit"
done
# [ops] The service stands and waits for the operator over LCM, with the key handed over as a systemd credential
# (DynamicUser cannot read the root-owned 0600 key file), and runs without a key when there is none.
for kv in "DynamicUser=yes" "LoadCredential=operator.key:/etc/strider/operator.key" "SetCredential=operator.key:none"; do
  check "strider-fw.service: $kv" grep -qxF "$kv" "$fw_unit"
done
fw_args=$(sed -n 's/^Environment="STRIDER_FW_ARGS=\(.*\)"$/\1/p' "$fw_unit")
for arg in "--scenario stand" "--until-stopped" "--lcm-url udpm://239.255.76.67:7667?ttl=0" "--key-credential operator.key"; do
  check "strider-fw.service STRIDER_FW_ARGS has '$arg'" bash -c "[[ ' $fw_args ' == *' $arg '* ]]"
done
check "strider-fw.service runs no fixed duration (--until-stopped, no --duration)" bash -c "[[ '$fw_args' != *--duration* ]]"
check "the package ships no operator key (nothing under /etc/strider)" bash -c \
  "! dpkg-deb --fsys-tarfile '$deb' | tar -t | grep -Eq '^\./etc/strider/|operator\.key'"
check "strider-fw accepts the unit's arguments (--help lists --until-stopped and --key-credential)" bash -c \
  "'$usr/bin/strider-fw' --help | grep -q -- '--until-stopped' && '$usr/bin/strider-fw' --help | grep -q -- '--key-credential'"
check "strider-fw.service sets no systemd scheduling (the program sets per-thread priorities)" \
  bash -c "! grep -Eq '^CPUScheduling' '$fw_unit'"
for kv in "Type=oneshot" "RemainAfterExit=yes" "Before=strider-fw.service" \
          "ExecStart=/usr/lib/strider/strider-can-up /usr/share/strider/can/can-links.conf"; do
  check "strider-can.service: $kv" grep -qxF "$kv" "$can_unit"
done
check "strider-can.service waits for every topology interface's device" bash -c \
  "for i in \$(/usr/bin/python3 -c 'import yaml,sys; print(\" \".join(b[\"interface\"] for b in yaml.safe_load(open(sys.argv[1]))[\"buses\"]))' '$src/firmware/params/can_topology.yaml'); do grep -q \"^After=.*sys-subsystem-net-devices-\$i.device\" '$can_unit' || exit 1; done"
if command -v systemd-analyze >/dev/null; then
  # verify checks the Exec paths on this machine: verify copies whose paths point into the directory target.
  mkdir -p "$tmp/units"
  for u in strider-can strider-fw; do
    sed "s|=/usr/|=$target/usr/|; s| /usr/share/| $target/usr/share/|g; s|=-/etc/|=-$target/etc/|" \
      "$usr/lib/systemd/system/$u.service" >"$tmp/units/$u.service"
  done
  check "systemd-analyze verify accepts both units (no unknown keys, executables exist)" bash -c \
    "cd '$tmp/units' && systemd-analyze verify ./strider-can.service ./strider-fw.service 2>&1 | { ! grep -E 'Unknown|ignoring|rror|not executable|Failed'; }"
fi

echo "== CAN bring-up"
/usr/bin/python3 - "$src/firmware/params/can_topology.yaml" >"$tmp/can.expected" <<'PY'
import sys, yaml
for b in yaml.safe_load(open(sys.argv[1]))["buses"]:
    i = b["interface"]
    timing = f"bitrate {int(b['bitrate'])}" + (f" dbitrate {int(b['data_bitrate'])} fd on" if b.get("fd") else " fd off")
    print(f"ip link set dev {i} down\nip link set dev {i} type can {timing} restart-ms 100\n"
          f"ip link set dev {i} txqueuelen 1000\nip link set dev {i} up")
PY
check "strider-can-up --dry-run applies the topology's bitrate/dbitrate/fd, restart-ms 100, txqueuelen 1000" \
  bash -c "diff '$tmp/can.expected' <('$usr/lib/strider/strider-can-up' --dry-run '$usr/share/strider/can/can-links.conf')"

echo "== dpkg installs and removes the package (maintainer scripts under DPKG_ROOT)"
if [[ $(id -u) -eq 0 ]]; then
  droot="$tmp/dpkg-root"
  mkdir -p "$droot/var/lib/dpkg/info" "$droot/var/lib/dpkg/updates" "$droot/var/lib/dpkg/triggers"
  : >"$droot/var/lib/dpkg/status"
  # --force-depends: the empty root has none of the Depends; --force-script-chrootless: scripts see DPKG_ROOT.
  check "dpkg -i into an empty root" dpkg --root="$droot" --force-script-chrootless --force-depends -i "$deb"
  check "dpkg reports strider-fw $version installed" bash -c \
    "dpkg-query --admindir='$droot/var/lib/dpkg' -W -f='\${Status} \${Version}' strider-fw | grep -qx 'install ok installed $version'"
  check "postinst enabled strider-can.service (and not strider-fw.service)" bash -c \
    "test -L '$droot/etc/systemd/system/multi-user.target.wants/strider-can.service' && test ! -e '$droot/etc/systemd/system/multi-user.target.wants/strider-fw.service'"
  check "dpkg-installed files match the manifest" bash -c "cd '$droot/usr' && sed '1,/^files:/d' share/strider/MANIFEST | sha256sum -c --strict --quiet -"
  check "dpkg -r removes it" dpkg --root="$droot" --force-script-chrootless -r strider-fw
  check "prerm disabled strider-can.service, no file left" bash -c \
    "test ! -e '$droot/etc/systemd/system/multi-user.target.wants/strider-can.service' && test ! -e '$droot/usr/bin/strider-fw' && test ! -e '$droot/usr/share/strider/MANIFEST'"
else
  echo "skip dpkg --root install (needs root)"
fi

echo "== a tampered file is caught"
printf '#\n' >>"$usr/share/strider/params/can_topology.yaml"
check "tools/deploy --verify-only fails and names the file" bash -c \
  "! '$deploy' --verify-only 'dir:$target' >'$tmp/verify.out' 2>&1 && grep -q 'share/strider/params/can_topology.yaml: FAILED' '$tmp/verify.out'"
cp "$src/firmware/params/can_topology.yaml" "$usr/share/strider/params/can_topology.yaml"
check "tools/deploy --verify-only passes once restored" "$deploy" --verify-only "dir:$target"

echo "== a package whose manifest disagrees with its version is refused"
dpkg-deb -R "$deb" "$tmp/repack"
v2="${version}.test2"
sed -i "s/^Version: .*/Version: $v2/" "$tmp/repack/DEBIAN/control"
dpkg-deb -b -Zxz "$tmp/repack" "$tmp/bad.deb" >/dev/null
check "deploy of a package with a stale manifest fails" bash -c \
  "! '$deploy' --deb '$tmp/bad.deb' 'dir:$target' >'$tmp/bad.out' 2>&1 && grep -q 'its MANIFEST says' '$tmp/bad.out'"
check "the installed image is still the first one" grep -qxF "package: strider-fw $version" "$manifest"

echo "== deploy a second release, then roll back"
sed -i "s/^package: strider-fw .*/package: strider-fw $v2/" "$tmp/repack/usr/share/strider/MANIFEST"
printf 'extra: true\n' >"$tmp/repack/usr/share/strider/params/only_in_v2.yaml"
mkdir -p "$tmp/v2" && dpkg-deb -b -Zxz "$tmp/repack" "$tmp/v2/strider-fw_${v2}_$(dpkg --print-architecture).deb" >/dev/null
check "deploy of release 2 succeeds" "$deploy" --deb "$tmp/v2/strider-fw_${v2}_$(dpkg --print-architecture).deb" "dir:$target"
check "strider-fw --version reports release 2" bash -c "'$usr/bin/strider-fw' --version | grep -qxF 'package: strider-fw $v2'"
check "tools/deploy --rollback succeeds" "$deploy" --rollback "dir:$target"
check "after rollback strider-fw --version reports release 1" bash -c "'$usr/bin/strider-fw' --version | grep -qxF 'package: strider-fw $version'"
check "rollback removed the file only release 2 had" test ! -e "$usr/share/strider/params/only_in_v2.yaml"
check "after rollback the files match the manifest" "$deploy" --verify-only "dir:$target"
check "rollback to a version never deployed fails" bash -c "! '$deploy' --rollback --to 9.9.9 'dir:$target' >/dev/null 2>&1"

echo "== summary: $failures failed check(s)"
[[ $failures -eq 0 ]]
