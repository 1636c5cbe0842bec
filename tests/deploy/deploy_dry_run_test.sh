#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tools/deploy without a robot: --dry-run prints every step of a deployment and of a rollback and runs nothing
# (ssh, scp, cmake, cpack and apt are stand-ins that record any call), and bad arguments exit 2 naming them.
#   deploy_dry_run_test.sh SOURCE_DIR
set -euo pipefail
[[ $# -eq 1 ]] || { echo "usage: $0 SOURCE_DIR" >&2; exit 2; }
deploy="$(realpath "$1")/tools/deploy"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/bin"
for tool in ssh scp cmake cpack apt-get systemctl sudo; do
  printf '#!/bin/sh\necho "%s $*" >>"%s/calls"\nexit 0\n' "$tool" "$tmp" >"$tmp/bin/$tool"
  chmod +x "$tmp/bin/$tool"
done
failures=0
expect() {  # expect DESCRIPTION PATTERN FILE
  if grep -qE -- "$2" "$3"; then echo "ok   $1"; else echo "FAIL $1: no /$2/ in:"; sed 's/^/       /' "$3"; failures=$((failures + 1)); fi
}

PATH="$tmp/bin:$PATH" "$deploy" --dry-run robot@draco3-pc >"$tmp/out" 2>&1 || { cat "$tmp/out"; echo "FAIL dry run exited non-zero"; exit 1; }
expect "configure with the robot PC toolchain" '^  \+ cmake -S .* --toolchain .*/toolchain/robot-pc-x86_64.cmake .*-DCMAKE_BUILD_TYPE=Release' "$tmp/out"
expect "build strider-fw" '^  \+ cmake --build .* --target strider-fw' "$tmp/out"
expect "package with cpack" '^  \+ cpack --config .*/CPackConfig.cmake -G DEB' "$tmp/out"
expect "copy over scp" '^  \+ scp .*strider-fw_<version>_.*\.deb robot@draco3-pc:/var/lib/strider/releases/' "$tmp/out"
expect "install with apt-get (sudo)" '^  \+ ssh robot@draco3-pc -- sudo -n apt-get install -y --allow-downgrades .*/var/lib/strider/releases/strider-fw_' "$tmp/out"
expect "record the release for rollback" 'ln -sfn strider-fw_.* current .* tee -a history' "$tmp/out"
expect "restart both services" 'systemctl restart strider-can.service strider-fw.service' "$tmp/out"
expect "check the service stays active" 'systemctl is-active --quiet strider-fw.service' "$tmp/out"
expect "verify the manifest hashes" 'sha256sum -c' "$tmp/out"
expect "check --version" '^  \+ ssh robot@draco3-pc -- /usr/bin/strider-fw --version' "$tmp/out"
expect "say how to roll back" 'roll back with: tools/deploy --rollback robot@draco3-pc' "$tmp/out"
[[ ! -s "$tmp/calls" ]] && echo "ok   --dry-run ran no command" || { echo "FAIL --dry-run ran:"; cat "$tmp/calls"; failures=$((failures + 1)); }

PATH="$tmp/bin:$PATH" "$deploy" --dry-run root@draco3-pc --deb /nonexistent.deb --no-restart >"$tmp/out2" 2>&1
expect "--deb skips the build" '^\[deploy\] step 1: use the package /nonexistent.deb' "$tmp/out2"
expect "--no-restart skips the restart" 'restart services: skipped \(--no-restart\)' "$tmp/out2"
if grep -q 'sudo' "$tmp/out2"; then echo "FAIL root@ target should not use sudo"; failures=$((failures + 1)); else echo "ok   no sudo for root@"; fi

PATH="$tmp/bin:$PATH" "$deploy" --dry-run --rollback robot@draco3-pc >"$tmp/out3" 2>&1
expect "rollback reads the release history" 'cat /var/lib/strider/releases/history' "$tmp/out3"
expect "rollback reinstalls and restarts" 'systemctl restart strider-can.service strider-fw.service' "$tmp/out3"
[[ ! -s "$tmp/calls" ]] && echo "ok   --dry-run --rollback ran no command" || { echo "FAIL --dry-run --rollback ran:"; cat "$tmp/calls"; failures=$((failures + 1)); }

bad() {  # bad DESCRIPTION PATTERN ARGS...: tools/deploy ARGS must exit 2 and print PATTERN
  local what="$1" pattern="$2"; shift 2
  local rc=0
  PATH="$tmp/bin:$PATH" "$deploy" "$@" >"$tmp/bad" 2>&1 || rc=$?
  if [[ $rc -eq 2 ]] && grep -qE -- "$pattern" "$tmp/bad"; then echo "ok   $what"; else
    echo "FAIL $what (exit $rc):"; sed 's/^/       /' "$tmp/bad"; failures=$((failures + 1)); fi
}
bad "no target" "missing HOST" --dry-run
bad "unknown option named" "unknown option '--bogus'" --bogus robot
bad "missing --deb file named" "--deb: no such file '/nonexistent.deb'" --deb /nonexistent.deb robot
bad "bad host named" "'bad host!' is not a" "bad host!"
bad "dir:/ refused" "dir:/ would unpack over this machine" dir:/
bad "--to without --rollback" "--to VERSION goes with --rollback" --to 1.0 robot
bad "--build-dir without a value" "--build-dir needs a value" robot --build-dir
bad "relative --releases" "--releases must be an absolute path" --releases rel robot
echo "== summary: $failures failed check(s)"
[[ $failures -eq 0 ]]
