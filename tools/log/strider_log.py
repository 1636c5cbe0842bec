#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Python reader of the Strider flight log (format: tools/log/README.md; the C++ reader is
firmware/loaders/flight_log.cpp, the command-line tool strider-log). Standard library + numpy.

  import strider_log
  run = strider_log.open_run("out/walk")          # a run directory, a log root (its latest run) or one .sfl
  state = run.stream("state")                      # numpy structured array, one row per record, in cycle order
  state["est_x"], state["t"]                       # fields by name (t = cycle / rate_hz where a stream has none)
  joints = run.stream("joints"); joints["q"]       # arrays: shape (n, 25); run.labels["joint"] names the columns
  run.events()                                     # [{"t", "cycle", "kind", "code", "index", ...}]
  run.info                                         # header info (program, rate_hz, start_utc, ...)

usage: strider_log.py info|csv|events PATH [--stream NAME]"""
import os
import struct
import sys
import zlib

import numpy as np

MAGIC = b"SFLB"
HEADER_SIZE = 48
MAX_PAYLOAD = 8 << 20
TYPES = {"u8": "<u1", "i8": "<i1", "u16": "<u2", "i16": "<i2", "u32": "<u4", "i32": "<i4", "u64": "<u8",
         "i64": "<i8", "f32": "<f4", "f64": "<f8", "char": "S1"}
SIZES = {"u8": 1, "i8": 1, "u16": 2, "i16": 2, "u32": 4, "i32": 4, "u64": 8, "i64": 8, "f32": 4, "f64": 8, "char": 1}
_HDR = struct.Struct("<4sHHBBHIIIQQII")



def crc32(data):
    """The block checksum: CRC-32 (IEEE 802.3, zlib's)."""
    return zlib.crc32(data) & 0xFFFFFFFF


class FormatError(Exception):
    pass


class Field:
    def __init__(self, name, type_, count, offset, unit, scale, labels):
        self.name, self.type, self.count, self.offset = name, type_, count, offset
        self.unit, self.scale, self.labels = unit, scale, labels


class Stream:
    def __init__(self, id_, name, size, rate):
        self.id, self.name, self.size, self.rate, self.fields = id_, name, size, rate, []

    def dtype(self):
        names, formats, offsets = [], [], []
        for f in self.fields:
            names.append(f.name)
            if f.type == "char":
                formats.append("S%d" % f.count)
            else:
                formats.append((TYPES[f.type], (f.count,)) if f.count > 1 else TYPES[f.type])
            offsets.append(f.offset)
        return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": self.size})


class Schema:
    def __init__(self):
        self.info, self.labels, self.enums, self.streams = {}, {}, {}, {}

    @staticmethod
    def parse(text):
        s = Schema()
        lines = text.split("\n")
        first = lines[0].split() if lines else []
        if first != ["SFL", "1"]:
            raise FormatError("not a Strider flight log header (version 1)")
        by_id = {}
        for n, line in enumerate(lines[1:], 2):
            tok = line.split()
            if not tok:
                continue
            k = tok[0]
            if k == "info" and len(tok) >= 2:
                s.info[tok[1]] = line.split(None, 2)[2] if len(tok) > 2 else ""
            elif k == "labels" and len(tok) >= 2:
                s.labels[tok[1]] = tok[2:]
            elif k == "enum" and len(tok) >= 2 and len(tok) % 2 == 0:
                s.enums[tok[1]] = {int(tok[i]): tok[i + 1] for i in range(2, len(tok), 2)}
            elif k == "stream" and len(tok) == 5:
                st = Stream(int(tok[1]), tok[2], int(tok[3]), tok[4])
                by_id[st.id] = st
                s.streams[st.name] = st
            elif k == "field" and len(tok) in (8, 9):
                st = by_id.get(int(tok[1]))
                if st is None:
                    raise FormatError("header line %d: field of undeclared stream" % n)
                f = Field(tok[5], tok[3], int(tok[4]), int(tok[2]), tok[6], float(tok[7]),
                          tok[8] if len(tok) == 9 else "")
                if f.type not in SIZES or f.offset + f.count * SIZES[f.type] > st.size:
                    raise FormatError("header line %d: field %s outside its record" % (n, f.name))
                st.fields.append(f)
            else:
                raise FormatError("header line %d: cannot parse '%s'" % (n, line[:60]))
        s.by_id = by_id
        return s


class LogFile:
    """One .sfl file: its schema, its valid blocks, and what was damaged (torn tail, bad CRC, resyncs)."""

    def __init__(self, path=None, data=None):
        self.path = path
        self.data = data if data is not None else open(path, "rb").read()
        self.schema = None
        self.blocks = []  # (stream id, count, codec, raw size, payload offset, payload size, first cycle)
        self.bad_blocks = self.resyncs = self.torn_tail_bytes = self.skipped_bytes = 0
        self.clean_end, self.end_text = False, ""
        self._scan()
        if self.schema is None:
            raise FormatError("%s: no valid header block" % (path or "bytes"))

    def _scan(self):
        d, size, pos = self.data, len(self.data), 0
        while pos + HEADER_SIZE <= size:
            h = d[pos:pos + HEADER_SIZE]
            ok = h[:4] == MAGIC and struct.unpack_from("<I", h, 44)[0] == crc32(h[:44])
            if ok:
                (_, btype, stream, codec, version, _, psize, raw, count, seq, first, pcrc, _) = _HDR.unpack(h)
                ok = 1 <= btype <= 3 and codec <= 1 and version == 1 and psize <= MAX_PAYLOAD
            if not ok:
                nxt = d.find(MAGIC, pos + 1)
                nxt = size if nxt < 0 else nxt
                self.resyncs += 1
                self.skipped_bytes += nxt - pos
                pos = nxt
                continue
            if pos + HEADER_SIZE + psize > size:
                self.torn_tail_bytes = size - pos
                self.skipped_bytes += size - pos
                pos = size
                break
            p0 = pos + HEADER_SIZE
            payload = d[p0:p0 + psize]
            nxt = p0 + psize
            if crc32(payload) != pcrc:
                self.bad_blocks += 1
                self.skipped_bytes += nxt - pos
                pos = nxt
                continue
            if btype == 1 and self.schema is None:
                try:
                    self.schema = Schema.parse(payload.decode("utf-8"))
                except (FormatError, ValueError, UnicodeDecodeError):
                    self.bad_blocks += 1
            elif btype == 3:
                self.clean_end, self.end_text = True, payload.decode("utf-8", "replace")
            elif btype == 2 and self.schema is not None:
                self.blocks.append((stream, count, codec, raw, p0, psize, first))
            pos = nxt
        if pos < size:
            self.torn_tail_bytes = size - pos
            self.skipped_bytes += size - pos

    def records(self, name):
        """Raw records of one stream in this file as a 2-D uint8 array (n, record size)."""
        st = self.schema.streams.get(name)
        if st is None:
            return None
        out = []
        for (sid, count, codec, raw, p0, psize, _) in self.blocks:
            if sid != st.id or count == 0 or raw != count * st.size:
                continue
            payload = self.data[p0:p0 + psize]
            if codec == 0:
                if psize != raw:
                    self.bad_blocks += 1
                    continue
                out.append(np.frombuffer(payload, np.uint8).reshape(count, st.size))
                continue
            try:
                b = zlib.decompress(payload)
            except zlib.error:
                self.bad_blocks += 1
                continue
            if len(b) != raw:
                self.bad_blocks += 1
                continue
            # Undo the shuffle (byte j of every record together), then the XOR with the previous record.
            a = np.frombuffer(b, np.uint8).reshape(st.size, count).T
            out.append(np.bitwise_xor.accumulate(a, axis=0))
        if not out:
            return np.zeros((0, st.size), np.uint8)
        return np.concatenate(out)


def _index(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    try:
        return int(stem.rsplit("-", 1)[1])
    except (IndexError, ValueError):
        return 1 << 62


def find_run(path):
    """(directory, log-tier files, full-tier files) of a run directory, a log root or one file."""
    if os.path.isfile(path):
        return os.path.dirname(path), [path], []
    if not os.path.isdir(path):
        raise FormatError("%s: no such file or directory" % path)
    names = [n for n in os.listdir(path) if n.endswith(".sfl") and os.path.isfile(os.path.join(path, n))]
    if not names:
        if os.path.exists(os.path.join(path, "latest")):
            return find_run(os.path.join(path, "latest"))
        runs = sorted(n for n in os.listdir(path) if n.startswith("run-") and os.path.isdir(os.path.join(path, n)))
        for r in reversed(runs):
            try:
                return find_run(os.path.join(path, r))
            except FormatError:
                continue
        raise FormatError("%s: no flight log (*.sfl) here, nor a run directory with one" % path)
    full = lambda n: n.startswith("full-") or n.startswith("fault-")  # noqa: E731
    log = sorted((os.path.join(path, n) for n in names if n.startswith("log-")), key=_index)
    other = sorted(os.path.join(path, n) for n in names if not n.startswith("log-") and not full(n))
    return path, log + other, sorted((os.path.join(path, n) for n in names if full(n)), key=_index)


class Run:
    """The flight log of one run: both tiers merged (the decimated whole run, the full-rate windows filled in)."""

    def __init__(self, path):
        self.dir, self.log_files, self.full_files = find_run(path)
        self.files = []
        for p in self.log_files + self.full_files:
            try:
                self.files.append(LogFile(p))
            except (OSError, FormatError):
                pass
        if not self.files:
            raise FormatError("%s: no readable flight log file" % path)
        first = self.files[0].schema
        self.schema, self.info, self.labels, self.enums = first, first.info, first.labels, first.enums
        self.rate_hz = float(self.info.get("rate_hz", "1000"))

    def raw(self, name):
        """Records of a stream as bytes (n, size) in cycle order: the log tier's files in order, merged with the
        full-rate tier's (a record present in both tiers, same cycle and same bytes, is given once; at equal cycles
        the log tier's records come first), as StreamCursor does in C++."""
        st = self.schema.streams.get(name)
        if st is None:
            raise FormatError("no stream '%s' (streams: %s)" % (name, " ".join(self.schema.streams)))
        tiers = []
        for paths in (self.log_files, self.full_files):
            parts = [r for r in (f.records(name) for f in self.files if f.path in paths)
                     if r is not None and r.shape[1] == st.size]
            a = np.concatenate(parts) if parts else np.zeros((0, st.size), np.uint8)
            cyc = a[:, 0:8].copy().view("<u8").ravel()
            order = np.argsort(cyc, kind="stable")
            tiers.append(a[order])
        a, b = tiers
        if len(a) and len(b):  # drop the full tier's copies of records the log tier holds
            ca = a[:, 0:8].copy().view("<u8").ravel()
            cb = b[:, 0:8].copy().view("<u8").ravel()
            cand = np.isin(cb, ca)
            if cand.any():
                have = {}
                for row in a[np.isin(ca, cb[cand])]:
                    k = row.tobytes()
                    have[k] = have.get(k, 0) + 1
                keep = np.ones(len(b), bool)
                for i in np.nonzero(cand)[0]:
                    k = b[i].tobytes()
                    if have.get(k, 0) > 0:
                        have[k] -= 1
                        keep[i] = False
                b = b[keep]
        m = np.concatenate([a, b])
        cyc = m[:, 0:8].copy().view("<u8").ravel()
        return m[np.argsort(cyc, kind="stable")], st

    def stream(self, name):
        """A numpy structured array of the stream; fields scaled into their units are given as float arrays
        by value(); t is added as cycle / rate_hz when the stream has no t."""
        a, st = self.raw(name)
        rec = np.ascontiguousarray(a).view(st.dtype()).ravel()
        return StreamData(rec, st, self.rate_hz)

    def events(self):
        s = self.stream("events")
        out = []
        kinds = self.enums.get("event_kind", {})
        for i in range(len(s)):
            kind = kinds.get(int(s["kind"][i]), str(int(s["kind"][i])))
            code = int(s["code"][i])
            out.append({"t": float(s["t"][i]), "cycle": int(s["cycle"][i]), "kind": kind, "code": code,
                        "code_name": self.enums.get("code." + kind, {}).get(code, str(code)),
                        "index": int(s["index"][i]), "value": float(s["value"][i]),
                        "value2": float(s["value2"][i]), "text": s["text"][i].split(b"\0")[0].decode("utf-8", "replace")})
        return out


class StreamData:
    def __init__(self, rec, st, rate_hz):
        self.rec, self.schema, self.rate_hz = rec, st, rate_hz
        self.fields = {f.name: f for f in st.fields}

    def __len__(self):
        return len(self.rec)

    def __contains__(self, name):
        return name in self.fields or name == "t"

    def __getitem__(self, name):
        if name == "t" and "t" not in self.fields:
            return self.rec["cycle"].astype(np.float64) / self.rate_hz
        f = self.fields[name]
        v = self.rec[name]
        return v * f.scale if f.scale != 1.0 else v


def open_run(path):
    return Run(path)


LEGACY_LOG_COLUMNS = (
    "t,cycle,mode,faults,est_x,est_y,est_z,roll,pitch,yaw,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,"
    "lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,stance_l,stance_r,lfoot_ref_x,lfoot_ref_y,lfoot_ref_z,"
    "rfoot_ref_x,rfoot_ref_y,rfoot_ref_z,fz_l,fz_r,mpc_seq,mpc_age,plan_seq,mpc_solved,mpc_iterations,"
    "planner_ran,planner_iterations,planner_clearance,planner_safe,wbc_iterations,wbc_status,"
    "true_x,true_y,true_z,true_com_x,true_com_y,true_com_z,true_lfoot_x,true_lfoot_y,true_lfoot_z,"
    "true_rfoot_x,true_rfoot_y,true_rfoot_z,clearance,obstacles,o0_x,o0_y,o0_z,o1_x,o1_y,o1_z").split(",")


def legacy_rows(run):
    """Dicts with the old log.csv's columns (floats), one per state record: what the viewer and plots read."""
    state = run.stream("state")
    n = len(state)
    cols = {}
    cyc = state["cycle"]
    truth = run.stream("truth") if "truth" in run.schema.streams else None
    tix = None
    if truth is not None and len(truth):
        pos = np.searchsorted(truth["cycle"], cyc)
        pos = np.clip(pos, 0, len(truth) - 1)
        tix = np.where(truth["cycle"][pos] == cyc, pos, -1)
    obs = run.stream("obstacles")
    for c in LEGACY_LOG_COLUMNS:
        if c.startswith("true_") or c == "clearance" or c == "obstacles" or (len(c) == 4 and c[0] == "o"):
            if tix is not None and c in truth.fields:
                v = np.where(tix >= 0, truth[c][np.maximum(tix, 0)].astype(np.float64), 0.0)
            elif c == "obstacles" or (len(c) == 4 and c[0] == "o"):
                v = np.zeros(n)
                if len(obs):
                    j = np.searchsorted(obs["cycle"], cyc, side="right") - 1
                    have = j >= 0
                    jj = np.maximum(j, 0)
                    cnt = obs["count"][jj].astype(np.float64)
                    if c == "obstacles":
                        v = np.where(have, cnt, 0.0)
                    else:
                        i, axis = int(c[1]), c[3]
                        v = np.where(have & (cnt > i), obs["p" + axis][jj, i].astype(np.float64), 0.0)
            else:
                v = np.zeros(n)
        else:
            v = state[c].astype(np.float64)
        cols[c] = v
    return cols


def _fmt(v, kind):
    if kind == "f32":
        return "%.7g" % v
    if kind == "t":
        return "%.6f" % v
    if kind == "f64":
        return "%.9g" % v
    return "%d" % v


def write_legacy_csv(run, out):
    """log.csv as strider-log csv writes it (the same text, for the tests that compare the two readers)."""
    cols = legacy_rows(run)
    st = run.schema.streams["state"]
    kinds = {f.name: f.type for f in st.fields}
    tr = run.schema.streams.get("truth")
    if tr is not None:
        kinds.update({f.name: f.type for f in tr.fields})
    obs = run.schema.streams.get("obstacles")
    kinds["obstacles"] = "u8"
    for i in range(8):
        for a in "xyz":
            kinds["o%d_%s" % (i, a)] = "f32"
    out.write(",".join(LEGACY_LOG_COLUMNS) + "\n")
    fmts = [("t" if c == "t" else ("f32" if kinds.get(c, "f32") == "f32" else
                                   ("f64" if kinds.get(c) == "f64" else "int"))) for c in LEGACY_LOG_COLUMNS]
    arrays = [cols[c] for c in LEGACY_LOG_COLUMNS]
    del obs
    for i in range(len(arrays[0])):
        out.write(",".join(_fmt(a[i], k) for a, k in zip(arrays, fmts)) + "\n")


def main(argv):
    if len(argv) < 3 or argv[1] not in ("info", "csv", "events"):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        run = open_run(argv[2])
        if argv[1] == "info":
            print("run", run.dir)
            for k, v in run.info.items():
                print("  %-16s %s" % (k, v))
            for f in run.files:
                print("  %s: %d blocks, %d bad, torn tail %d B, %s" % (
                    os.path.basename(f.path), len(f.blocks), f.bad_blocks, f.torn_tail_bytes,
                    "end: " + f.end_text if f.clean_end else "no end block"))
            for name in run.schema.streams:
                print("  stream %-10s %d records" % (name, len(run.stream(name))))
        elif argv[1] == "events":
            for e in run.events():
                print("%12.3f %10d %-18s %-24s index=%d value=%.9g value2=%.9g %s" % (
                    e["t"], e["cycle"], e["kind"], e["code_name"], e["index"], e["value"], e["value2"], e["text"]))
        else:
            write_legacy_csv(run, sys.stdout)
    except (OSError, FormatError) as e:
        print("strider_log: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
