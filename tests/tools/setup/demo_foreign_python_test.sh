#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# [setup] tools/demo with someone else's python3 first on PATH (pyenv, conda, a venv without matplotlib): the plots
# are still written, because the tools run Debian's /usr/bin/python3. The foreign python3 fails every import and
# records that it was called, so the test also shows that it was on PATH and that nothing used it.
#   demo_foreign_python_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 SOURCE_DIR BUILD_DIR" >&2; exit 2; }
src=$(realpath "$1") build=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin"
cat >"$tmp/bin/python3" <<SH
#!/bin/sh
echo "\$0 \$*" >>"$tmp/foreign-calls"
echo "ModuleNotFoundError: No module named 'matplotlib' (a python3 without Debian's packages)" >&2
exit 1
SH
chmod +x "$tmp/bin/python3"
[[ "$(PATH="$tmp/bin:$PATH" command -v python3)" == "$tmp/bin/python3" ]] || { echo "FAIL: the foreign python3 is not first on PATH"; exit 1; }
PATH="$tmp/bin:$PATH" "$src/tools/demo" walk --duration 2.5 --build-dir "$build" --no-setup --out "$tmp/out" \
  | tee "$tmp/demo.out"
failures=0
for png in topview.png solve_times.png tracking.png; do
  if [[ -s "$tmp/out/$png" ]]; then echo "ok   $png written"; else echo "FAIL $png missing"; failures=$((failures + 1)); fi
done
# [viewer] the demo's video (10 frames/s of the 2.5 s run) and the command that opens the run in the viewer.
frames=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,nb_read_frames \
  -of csv=p=0 "$tmp/out/demo.mp4" 2>/dev/null || true)
if [[ "$frames" == h264,2[5-6] ]]; then echo "ok   demo.mp4: $frames frames"; else echo "FAIL demo.mp4: '$frames'"; failures=$((failures + 1)); fi
if grep -qxF "demo: view it  $(printf '%q %q' "$src/tools/viewer/strider-view" "$tmp/out")" "$tmp/demo.out"; then
  echo "ok   the viewer command is printed"
else
  echo "FAIL no 'demo: view it' line for $tmp/out"; failures=$((failures + 1))
fi
if [[ -s "$tmp/foreign-calls" ]]; then
  echo "FAIL the foreign python3 was called:"; sed 's/^/       /' "$tmp/foreign-calls"; failures=$((failures + 1))
else
  echo "ok   the foreign python3 on PATH was never called"
fi
exit $((failures > 0))
