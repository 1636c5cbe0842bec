#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer targets with clang in WORK_DIR and runs each from a seed corpus.
#   run_fuzz.sh SOURCE_DIR WORK_DIR SECONDS [RUNS [SET [STRIDER_SIM STRIDER_LOG]]]
# SET: can (default: frame decoder, topology parser), ops (operator link: command and obstacle verifiers, the
# robot's messages as strider-ctl handles them) or flog (the flight log reader; its seeds are real logs written here
# by STRIDER_SIM and cut by STRIDER_LOG).
# With RUNS (the CTest), each target runs that many inputs from a fixed seed (-seed=1), so a CI result does not depend
# on how fast the machine is; SECONDS is then only a guard. Without RUNS it fuzzes for SECONDS with a random seed
# (exploration: tests/fuzz/run_fuzz.sh . /tmp/fuzz 600).
# Exit 0 pass, 1 a fuzzer found a crash (its reproducer is in WORK_DIR/artifacts), 77 skipped (no clang).
set -euo pipefail
src=$1 work=$2 secs=${3:-20} runs=${4:-} set=${5:-can} sim=${6:-} slog=${7:-}
case "$set" in
  can) targets=(fuzz_topology_parser fuzz_frame_decoder) ;;
  ops) targets=(fuzz_command_verifier fuzz_obstacle_verifier fuzz_robot_messages) ;;
  flog) targets=(fuzz_flight_log)
        [[ -x "$sim" && -x "$slog" ]] || { echo "run_fuzz.sh: flog needs STRIDER_SIM and STRIDER_LOG" >&2; exit 2; } ;;
  *) echo "run_fuzz.sh: SET must be can, ops or flog (got '$set')" >&2; exit 2 ;;
esac
cxx=$(command -v clang++ || command -v clang++-14 || true)
if [[ -z "$cxx" ]]; then
  echo "fuzz: SKIP: clang++ (with libFuzzer) is not installed (apt-get install clang)"
  exit 77
fi
mkdir -p "$work"
cmake -S "$src/tests/fuzz/standalone" -B "$work/build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "$t"); done
[[ $set == ops ]] && build_targets+=(--target fuzz_seed_writer)
cmake --build "$work/build" -j2 "${build_targets[@]}" >"$work/build.log" 2>&1 || { tail -40 "$work/build.log"; exit 1; }

# Seeds: the shipped topologies; frames as [bus, length, wire image] records (a reply, an FD IMU frame, a bus-off
# error frame, a short frame).
rm -rf "$work/corpus_topology" "$work/corpus_frames" "$work/corpus_commands" "$work/corpus_obstacles" \
  "$work/corpus_robot" "$work/corpus_flog" "$work/seed_runs" "$work/artifacts"
mkdir -p "$work/corpus_topology" "$work/corpus_frames" "$work/corpus_commands" "$work/corpus_obstacles" \
  "$work/corpus_robot" "$work/corpus_flog" "$work/artifacts"
# Operator link: valid messages of every kind, signed with each target's key (fuzz_seed_writer.cpp).
if [[ $set == ops ]]; then
  "$work/build/fuzz_seed_writer" "$work/corpus_commands" "$work/corpus_obstacles" "$work/corpus_robot" || exit 1
fi
# Flight log: real logs, small (libFuzzer mutates whole inputs): 30 ms of stand at every tick (raw header + deflate
# blocks of every per-tick stream), 100 ms cut out of an obstacle walk (obstacles, plans, events) and that cut torn.
if [[ $set == flog ]]; then
  "$sim" --scenario stand --duration 0.03 --out "$work/seed_runs/stand" --no-csv --quiet || exit 1
  "$sim" --scenario obstacle --duration 2.5 --log-rate-hz 100 --out "$work/seed_runs/obstacle" --no-csv --quiet || exit 1
  cp "$work/seed_runs/stand/log-000000.sfl" "$work/corpus_flog/stand"
  "$slog" cut "$work/seed_runs/obstacle" --from 2.0 --to 2.1 -o "$work/corpus_flog/obstacle_cut" || exit 1
  head -c 9000 "$work/corpus_flog/obstacle_cut" >"$work/corpus_flog/obstacle_torn"
fi
cp "$src"/firmware/params/can_topology*.yaml "$work/corpus_topology/"
frame16() { printf "\\x$1\\x10$2\\x00\\x00\\x00\\x08\\x00\\x00\\x00$3"; }
frame16 00 '\x02\x01' '\x82\x80\x00\x80\x08\x00\x4b\x00' >"$work/corpus_frames/reply"
printf '\x01\x10\x40\x00\x00\x20\x08\x00\x00\x00' >"$work/corpus_frames/busoff"  # CAN_ERR_FLAG | CAN_ERR_BUSOFF
head -c 8 /dev/zero >>"$work/corpus_frames/busoff"
printf '\x04\x48\x80\x01\x00\x00\x18\x04\x00\x00' >"$work/corpus_frames/imu_fd"
head -c 64 /dev/zero >>"$work/corpus_frames/imu_fd"
printf '\x00\x07\x02\x01\x00\x00\x06' >"$work/corpus_frames/short"
# Regression inputs: a sequence used as a key made the unknown-key check throw yaml-cpp's BadConversion (CI, stop 11).
printf 'buses:\n  - {name: can0, [a, b]: 1}\n' >"$work/corpus_topology/regress_seq_key"
printf '{k: v}: 2\n' >"$work/corpus_topology/regress_map_key"
fail=0
limit_extra=()
for t in "${targets[@]}"; do
  # The frame decoder is ~30x faster per input than the YAML parser, so it gets 30x the runs; the operator-link
  # decoders (an HMAC and a fixed-size decode per input) 10x.
  n=$runs
  [[ $t == fuzz_frame_decoder ]] && corpus="$work/corpus_frames" && n=${runs:+$((runs * 30))}
  [[ $t == fuzz_topology_parser ]] && corpus="$work/corpus_topology"
  [[ $t == fuzz_command_verifier ]] && corpus="$work/corpus_commands" && n=${runs:+$((runs * 10))}
  [[ $t == fuzz_obstacle_verifier ]] && corpus="$work/corpus_obstacles" && n=${runs:+$((runs * 10))}
  [[ $t == fuzz_robot_messages ]] && corpus="$work/corpus_robot" && n=${runs:+$((runs * 10))}
  max_len=4096
  # The reader reopens a whole log per input (~250 inputs/s): RUNS as given, inputs up to 64 KB, 512 MB of heap.
  [[ $t == fuzz_flight_log ]] && corpus="$work/corpus_flog" && max_len=65536 && limit_extra=(-malloc_limit_mb=512)
  limit=(-max_total_time="$secs")
  [[ -n "$n" ]] && limit=(-runs="$n" -seed=1 -max_total_time="$secs")
  echo "fuzz: $t: ${n:+$n runs from seed 1, }at most ${secs} s"
  mkdir -p "$work/tmp"
  if ! TMPDIR="$work/tmp" "$work/build/$t" "${limit[@]}" ${limit_extra[@]+"${limit_extra[@]}"} -max_len="$max_len" -rss_limit_mb=2048 -timeout=10 \
       -artifact_prefix="$work/artifacts/$t-" -print_final_stats=1 "$corpus" >"$work/$t.log" 2>&1; then
    tail -60 "$work/$t.log"
    echo "fuzz: FAIL $t (reproducer in $work/artifacts)"
    fail=1
  else
    grep -E "stat::number_of_executed_units|Done [0-9]+ runs" "$work/$t.log" | tail -2
  fi
done
exit $fail
