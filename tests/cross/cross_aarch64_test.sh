#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Cross-builds the control libraries and their unit tests for aarch64 (g++-aarch64-linux-gnu, an arm64 sysroot
# unpacked from Debian's .debs) and runs them under qemu-aarch64-static. The sysroot and the build are cached in
# WORK_DIR, so a rerun only rebuilds what changed. Exit 77 (skip) only when the arm64 packages cannot be fetched.
#   cross_aarch64_test.sh SOURCE_DIR WORK_DIR [--jobs N]
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 SOURCE_DIR WORK_DIR [--jobs N]" >&2; exit 2; }
src=$(realpath "$1") work=$(realpath -m "$2")
jobs=2
if [[ $# -ge 4 && "$3" == --jobs ]]; then jobs="$4"; fi
sysroot="$work/sysroot" build="$work/build"
t0=$(date +%s)
elapsed() { echo "$(( $(date +%s) - t0 )) s"; }

for tool in aarch64-linux-gnu-g++ aarch64-linux-gnu-gcc qemu-aarch64-static readelf; do
  command -v "$tool" >/dev/null || {
    echo "FAIL: '$tool' not found: tools/setup installs g++-aarch64-linux-gnu and qemu-user-static"; exit 1; }
done

echo "== arm64 sysroot ($sysroot)"
rc=0
"$src/toolchain/sysroot/fetch-sysroot" --sysroot "$sysroot" || rc=$?
if [[ $rc -eq 3 ]]; then
  echo "SKIP: the arm64 packages cannot be fetched (see above): no cross build"
  exit 77
elif [[ $rc -ne 0 ]]; then
  echo "FAIL: fetch-sysroot exited $rc"; exit 1
fi

echo "== configure + build (STRIDER_CONTROL_ONLY, aarch64, -j$jobs) [$(elapsed)]"
cmake -S "$src" -B "$build" -G Ninja --toolchain "$src/toolchain/aarch64-linux-gnu.cmake" \
  -DSTRIDER_SYSROOT="$sysroot" -DSTRIDER_CONTROL_ONLY=ON -DCMAKE_BUILD_TYPE=Release -DSTRIDER_BUILD_TESTS=ON \
  -DSTRIDER_WITH_DART=OFF -DSTRIDER_WITH_CERES=OFF \
  >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; echo "FAIL: cross configure"; exit 1; }

# Exclusions: whole binaries (ctest -E) and test cases (GTEST_FILTER), each with its reason.
exclude_tests=() exclude_cases=()
while IFS= read -r line; do
  case "$line" in
    "test: "*) read -r _ name reason <<<"$line"; exclude_tests+=("$name"); echo "not run under qemu: $name ($reason)" ;;
    "case: "*) read -r _ name reason <<<"$line"; exclude_cases+=("$name"); echo "not run under qemu: $name ($reason)" ;;
  esac
done <"$src/tests/cross/qemu_exclusions.txt"

# Build only what the unit tests that run need (not the sim tests, tools or excluded binaries).
ctest --test-dir "$build" -L unit --show-only=json-v1 >"$work/tests.json"
mapfile -t targets < <(/usr/bin/python3 - "$work/tests.json" "${exclude_tests[@]}" <<'PY'
import json, os, sys
excluded = set(sys.argv[2:])
for t in json.load(open(sys.argv[1]))["tests"]:
    if t["name"] not in excluded and len(t["command"]) > 3:
        print(os.path.basename(t["command"][3]))
PY
)
[[ ${#targets[@]} -gt 0 ]] || { echo "FAIL: the cross build registers no unit test"; exit 1; }
cmake --build "$build" -j "$jobs" --target "${targets[@]}" >"$work/build.log" 2>&1 ||
  { tail -60 "$work/build.log"; echo "FAIL: cross build"; exit 1; }
echo "built ${#targets[@]} test binaries [$(elapsed)]"

echo "== the tests are aarch64 binaries run through qemu-aarch64-static -L $sysroot"
/usr/bin/python3 - "$work/tests.json" "$sysroot" "${exclude_tests[@]}" >"$work/tests.txt" <<'PY' || { cat "$work/tests.txt"; echo "FAIL: test commands"; exit 1; }
import json, subprocess, sys
tests = json.load(open(sys.argv[1]))["tests"]
sysroot, excluded = sys.argv[2], set(sys.argv[3:])
bad = []
for t in tests:
    cmd = t["command"]
    exe = cmd[3] if len(cmd) > 3 else ""
    if t["name"] in excluded:
        print(t["name"] + " (excluded)")
        continue
    machine = subprocess.run(["readelf", "-h", exe], capture_output=True, text=True).stdout if exe else ""
    if not (cmd[0].endswith("qemu-aarch64-static") and cmd[1:3] == ["-L", sysroot] and "AArch64" in machine):
        bad.append(f"{t['name']}: {' '.join(cmd)}")
    print(t["name"])
if not tests:
    bad.append("no unit tests registered in the cross build")
if bad:
    print("not aarch64 under qemu:\n  " + "\n  ".join(bad))
    sys.exit(1)
PY
echo "$(grep -vc excluded "$work/tests.txt") unit test binaries: $(grep -v excluded "$work/tests.txt" | paste -sd' ')"

echo "== run under qemu-aarch64 [$(elapsed)]"
ctest_args=(--test-dir "$build" -L unit --output-on-failure -j "$jobs")
if [[ ${#exclude_tests[@]} -gt 0 ]]; then
  ctest_args+=(-E "^($(IFS='|'; echo "${exclude_tests[*]}"))\$")
fi
filter="*"
if [[ ${#exclude_cases[@]} -gt 0 ]]; then filter="*-$(IFS=':'; echo "${exclude_cases[*]}")"; fi
rc=0
GTEST_FILTER="$filter" ctest "${ctest_args[@]}" || rc=$?
echo "== cross test: ctest exit $rc after $(elapsed)"
exit "$rc"
