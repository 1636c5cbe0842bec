#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The CAN bring-up chain without CAN hardware: can_links.py turns topologies into link settings (FD and classic,
# per-bus overrides, bad input named), and strider-can-up turns those into ip commands (dry run and a run through a
# recording stand-in for ip), refusing bad lines and missing interfaces.
#   can_bringup_test.sh SOURCE_DIR
set -euo pipefail
[[ $# -eq 1 ]] || { echo "usage: $0 SOURCE_DIR" >&2; exit 2; }
src=$(realpath "$1")
gen="$src/firmware/deploy/can_links.py" up="$src/firmware/deploy/strider-can-up"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
ok() { echo "ok   $1"; }
no() { echo "FAIL $1"; [[ ! -f "$tmp/why" ]] || sed 's/^/       /' "$tmp/why"; rm -f "$tmp/why"; failures=$((failures + 1)); }

/usr/bin/python3 "$gen" --topology "$src/firmware/params/can_topology.yaml" --out "$tmp/fd.conf" --print-interfaces >"$tmp/ifaces"
/usr/bin/python3 - "$src/firmware/params/can_topology.yaml" "$tmp/fd.conf" >"$tmp/why" 2>&1 <<'PY' && ok "FD topology: every bus with its bitrate, data bitrate, fd on" || no "FD topology"
import sys, yaml
buses = yaml.safe_load(open(sys.argv[1]))["buses"]
lines = [l.split() for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
assert len(lines) == len(buses), (len(lines), len(buses))
for b, l in zip(buses, lines):
    want = [b["interface"], f"bitrate={b['bitrate']}", f"dbitrate={b['data_bitrate']}", "fd=on", "restart-ms=100", "txqueuelen=1000"]
    assert l == want, (l, want)
PY
[[ "$(paste -sd, "$tmp/ifaces")" == "can0,can1,can2,can3,can4" ]] && ok "--print-interfaces lists can0..can4" || no "--print-interfaces: $(paste -sd, "$tmp/ifaces")"

/usr/bin/python3 "$gen" --topology "$src/firmware/params/can_topology_classic.yaml" --out "$tmp/classic.conf" --restart-ms 250 --txqueuelen 64
grep -qx "can0 bitrate=1000000 fd=off restart-ms=250 txqueuelen=64" "$tmp/classic.conf" && ok "classic topology: fd=off, no dbitrate, options applied" || { cp "$tmp/classic.conf" "$tmp/why"; no "classic topology"; }

cat >"$tmp/half.yaml" <<'Y'
buses:
  - {interface: can7, bitrate: 500000, data_bitrate: 2000000, fd: true}
  - {interface: can8, bitrate: 250000, fd: false}
Y
/usr/bin/python3 "$gen" --topology "$tmp/half.yaml" --out "$tmp/half.conf" --restart-ms 0
grep -qx "can7 bitrate=500000 dbitrate=2000000 fd=on restart-ms=0 txqueuelen=1000" "$tmp/half.conf" &&
  grep -qx "can8 bitrate=250000 fd=off restart-ms=0 txqueuelen=1000" "$tmp/half.conf" &&
  ok "other rates per bus; restart-ms 0 (off)" || { cp "$tmp/half.conf" "$tmp/why"; no "other rates"; }
printf 'buses:\n  - {interface: can0, bitrate: 1000000}\n  - {interface: can0, bitrate: 1000000}\n' >"$tmp/dup.yaml"
rc=0; /usr/bin/python3 "$gen" --topology "$tmp/dup.yaml" --out "$tmp/dup.conf" 2>"$tmp/why" || rc=$?
[[ $rc -eq 2 ]] && grep -q "buses\[1\].interface 'can0' appears twice" "$tmp/why" && ok "duplicate interface: exit 2 naming it" || no "duplicate interface (exit $rc)"

printf 'buses:\n  - {interface: can0, bitrate: -5, fd: false}\n' >"$tmp/bad.yaml"
rc=0; /usr/bin/python3 "$gen" --topology "$tmp/bad.yaml" --out "$tmp/bad.conf" 2>"$tmp/why" || rc=$?
[[ $rc -eq 2 ]] && grep -q 'buses\[0\].bitrate must be a positive integer' "$tmp/why" && ok "bad bitrate: exit 2 naming buses[0].bitrate" || no "bad bitrate (exit $rc)"

"$up" --dry-run "$tmp/fd.conf" >"$tmp/cmds"
[[ $(wc -l <"$tmp/cmds") -eq 20 ]] && ok "dry run: 4 ip commands per interface" || { cp "$tmp/cmds" "$tmp/why"; no "dry run count"; }
grep -qx "ip link set dev can3 type can bitrate 1000000 dbitrate 5000000 fd on restart-ms 100" "$tmp/cmds" && ok "dry run: FD bit timing + restart-ms" || no "dry run FD timing"
# (Into files, not pipes: grep -q exits at the first match, and under pipefail the writer's SIGPIPE would fail the
# check at random.)
"$up" --dry-run "$tmp/classic.conf" >"$tmp/classic.cmds"
grep -qx "ip link set dev can0 type can bitrate 1000000 fd off restart-ms 250" "$tmp/classic.cmds" && ok "dry run: classic timing says fd off" || { cp "$tmp/classic.cmds" "$tmp/why"; no "dry run classic"; }
"$up" --dry-run --down "$tmp/fd.conf" >"$tmp/down.cmds"
grep -qx "ip link set dev can4 down" "$tmp/down.cmds" && ok "--down brings interfaces down" || { cp "$tmp/down.cmds" "$tmp/why"; no "--down"; }

# A real run through a recording ip, on an interface that exists everywhere (lo): same commands as the dry run.
printf '#!/bin/sh\necho "ip $*" >>"%s/ip.log"\n' "$tmp" >"$tmp/ip" && chmod +x "$tmp/ip"
printf 'lo bitrate=1000000 dbitrate=5000000 fd=on restart-ms=100 txqueuelen=1000\n' >"$tmp/lo.conf"
STRIDER_IP="$tmp/ip" "$up" "$tmp/lo.conf"
diff <("$up" --dry-run "$tmp/lo.conf") "$tmp/ip.log" >"$tmp/why" && ok "a real run issues the dry run's commands" || no "real run"

bad() {  # bad DESCRIPTION WANT_RC PATTERN CONF_TEXT
  printf '%s\n' "$4" >"$tmp/b.conf"
  local rc=0; STRIDER_IP="$tmp/ip" "$up" "$tmp/b.conf" >"$tmp/why" 2>&1 || rc=$?
  [[ $rc -eq $2 ]] && grep -qE -- "$3" "$tmp/why" && ok "$1" || no "$1 (exit $rc)"
}
bad "missing interface: exit 1 naming it" 1 "interface can9 .* does not exist" "can9 bitrate=1000000 fd=off restart-ms=100 txqueuelen=10"
bad "unknown key: exit 2 naming it" 2 "unknown setting 'bitrat=1'" "can0 bitrat=1 fd=off"
bad "bad fd value: exit 2" 2 "fd must be on or off" "can0 bitrate=1 fd=yes restart-ms=1 txqueuelen=1"
bad "fd=on without dbitrate: exit 2" 2 "fd=on needs dbitrate" "can0 bitrate=1 fd=on restart-ms=1 txqueuelen=1"
bad "empty configuration: exit 2" 2 "names no interface" "# nothing"
echo "== summary: $failures failed check(s)"
[[ $failures -eq 0 ]]
