#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# Build-time generator: CAN topology YAML (firmware/params/can_topology*.yaml) -> the link settings strider-can-up
# applies at boot, one line per interface: "IFACE bitrate=N [dbitrate=N] fd=on|off restart-ms=N txqueuelen=N".
"""Writes the CAN link configuration of a topology file for strider-can-up (see --help)."""
import argparse
import os
import sys

import yaml


def fail(msg):
    print(f"can_links.py: {msg}", file=sys.stderr)
    sys.exit(2)


def positive_int(bus, key, value, origin):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0 or int(value) != value:
        fail(f"{origin}: buses[{bus}].{key} must be a positive integer (got {value!r})")
    return int(value)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--topology", required=True, help="CAN topology YAML")
    ap.add_argument("--out", required=True, help="link configuration to write")
    ap.add_argument("--restart-ms", type=int, default=100,
                    help="bus-off auto restart [ms], 0 = off (default 100)")
    ap.add_argument("--txqueuelen", type=int, default=1000,
                    help="interface tx queue [frames] (default 1000)")
    ap.add_argument("--print-interfaces", action="store_true", help="print the interface names, one a line")
    a = ap.parse_args()
    if a.restart_ms < 0:
        fail(f"--restart-ms must be 0 (off) or positive (got {a.restart_ms})")
    if a.txqueuelen <= 0:
        fail(f"--txqueuelen must be positive (got {a.txqueuelen})")
    try:
        with open(a.topology, encoding="utf-8") as f:
            topo = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail(f"--topology {a.topology}: {e}")
    buses = topo.get("buses") if isinstance(topo, dict) else None
    if not isinstance(buses, list) or not buses:
        fail(f"{a.topology}: 'buses' must be a non-empty list")
    lines = [f"# Generated from {os.path.basename(a.topology)} by firmware/deploy/can_links.py; strider-can-up applies it at boot.",
             "# interface  bitrate [bit/s]  dbitrate [bit/s, FD data phase]  fd  restart-ms [ms]  txqueuelen [frames]"]
    names = []
    for i, bus in enumerate(buses):
        if not isinstance(bus, dict) or not isinstance(bus.get("interface"), str) or not bus["interface"]:
            fail(f"{a.topology}: buses[{i}].interface must be a name such as can0")
        name = bus["interface"]
        if name in names:
            fail(f"{a.topology}: buses[{i}].interface '{name}' appears twice")
        names.append(name)
        bitrate = positive_int(i, "bitrate", bus.get("bitrate"), a.topology)
        fd = bus.get("fd", False)
        if not isinstance(fd, bool):
            fail(f"{a.topology}: buses[{i}].fd must be true or false (got {fd!r})")
        fields = [name, f"bitrate={bitrate}"]
        if fd:
            fields.append(f"dbitrate={positive_int(i, 'data_bitrate', bus.get('data_bitrate', bitrate), a.topology)}")
        fields.append("fd=" + ("on" if fd else "off"))
        # restart-ms and txqueuelen are link settings, not part of the topology (its parser rejects unknown keys).
        fields.append(f"restart-ms={a.restart_ms}")
        fields.append(f"txqueuelen={a.txqueuelen}")
        lines.append(" ".join(fields))
    with open(a.out, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    if a.print_interfaces:
        print("\n".join(names))


if __name__ == "__main__":
    main()
