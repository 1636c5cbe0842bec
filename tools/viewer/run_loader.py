#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Turns a Strider output directory into the viewer's JSON (the page's only input; schema in tools/viewer/README.md).

  run directory (strider-sim / strider-fw --out): summary.json and/or log.csv, timing.csv, footsteps.csv,
      obstacles.csv, scenario.yaml                       -> LoadRun() -> replay {header..., "frames": [frame...]}
  campaign directory (strider-sim --campaign --out): campaign.json, runs/<i>/   -> LoadCampaign() -> run table

All run loading is here. log.csv gives the per-tick state; the run's binary flight log (*.sfl, read with
tools/log/strider_log.py) gives the measured joint positions and every obstacle (ReadFlightLog). The frame it
builds is the same object the live stream sends (live_sources.py), so the page draws both with one code path.
usage: tools/viewer/run_loader.py DIR [--rate-hz HZ]   (prints the replay or campaign JSON)"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

SCHEMA = "strider-replay/1"
CAMPAIGN_SCHEMA = "strider-campaign/1"
DEFAULT_MODEL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "firmware", "robot",
                             "draco3.urdf")
# DRACO3's nominal standing posture (the controller's stand pose), drawn when a log carries no joint positions.
NOMINAL_POSTURE = {
    "l_hip_fe": -0.565, "r_hip_fe": -0.565,
    "l_knee_fe_jp": 0.565, "r_knee_fe_jp": 0.565, "l_knee_fe_jd": 0.565, "r_knee_fe_jd": 0.565,
    "l_ankle_fe": -0.565, "r_ankle_fe": -0.565,
    "l_shoulder_aa": 0.523, "r_shoulder_aa": -0.523,
    "l_elbow_fe": -1.57, "r_elbow_fe": -1.57,
}
# The footstep planner's constant-velocity obstacle prediction horizon (control/footstep/footstep_terms.hpp
# prediction_horizon_s, not a logged value): the page draws each obstacle's predicted path over it.
PREDICTION_HORIZON_S = 3.0
MODES = ["init", "damping", "stand", "walk"]
# The flight log's joint columns, in their order: the 25 actuated joints, core::kJointNames[core::kActuatedJoint[i]]
# (control/core/robot_dims.hpp; firmware/runtime/flight_recorder.cpp writes them as the header's "labels joint").
LOG_JOINTS = ("l_hip_ie", "l_hip_aa", "l_hip_fe", "l_knee_fe_jd", "l_ankle_fe", "l_ankle_ie",
              "r_hip_ie", "r_hip_aa", "r_hip_fe", "r_knee_fe_jd", "r_ankle_fe", "r_ankle_ie",
              "l_shoulder_fe", "l_shoulder_aa", "l_shoulder_ie", "l_elbow_fe", "l_wrist_ps", "l_wrist_pitch",
              "r_shoulder_fe", "r_shoulder_aa", "r_shoulder_ie", "r_elbow_fe", "r_wrist_ps", "r_wrist_pitch",
              "neck_pitch")
# The URDF joints each log column drives. The rolling knee: the log has one coordinate per knee (theta, labelled
# knee_fe_jd; control/model/knee_coupling.hpp: theta = q_jd = q_jp) and the URDF two hinges moving 1:1: both get it.
LOG_TO_URDF = {n: (n,) for n in LOG_JOINTS}
LOG_TO_URDF["l_knee_fe_jd"] = ("l_knee_fe_jp", "l_knee_fe_jd")
LOG_TO_URDF["r_knee_fe_jd"] = ("r_knee_fe_jp", "r_knee_fe_jd")
LOG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "log")  # strider_log.py
Q_UNIT = 1e-3  # frame "q" is in mrad (integers): 1 mrad is 0.4 mm at the foot, and ints keep the JSON small
DEFAULT_RATE_HZ = 100.0
MAX_RATE_HZ = 1000.0


class LoadError(Exception):
    """A directory or file the viewer cannot show; the message names the file and what is wrong."""


def _floats(text, what):
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        raise LoadError("%s: expected numbers, got '%s'" % (what, text)) from None


def _origin(el, what):
    o = el.find("origin")
    xyz = _floats(o.get("xyz", "0 0 0"), what + " origin xyz") if o is not None else [0.0, 0.0, 0.0]
    rpy = _floats(o.get("rpy", "0 0 0"), what + " origin rpy") if o is not None else [0.0, 0.0, 0.0]
    if len(xyz) != 3 or len(rpy) != 3:
        raise LoadError("%s: origin needs 3 numbers in xyz and rpy" % what)
    return xyz, rpy


def LoadModel(path=DEFAULT_MODEL):
    """Links (collision primitives in the link frame) and joints (parent, child, origin, axis) of a URDF."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise LoadError("model %s: %s" % (path, e)) from None
    links = []
    for link in root.findall("link"):
        shapes = []
        for c in link.findall("collision"):
            name = link.get("name")
            xyz, rpy = _origin(c, "link %s collision" % name)
            g = c.find("geometry")
            prim = list(g)[0] if g is not None and len(g) else None
            if prim is None:
                raise LoadError("model %s: link %s has a collision without geometry" % (path, name))
            if prim.tag == "box":
                size = _floats(prim.get("size", ""), "link %s box size" % name)
            elif prim.tag == "sphere":
                size = [float(prim.get("radius"))]
            elif prim.tag == "cylinder":
                size = [float(prim.get("radius")), float(prim.get("length"))]
            else:
                raise LoadError("model %s: link %s: collision geometry '%s' is not box, sphere or cylinder"
                                % (path, name, prim.tag))
            shapes.append({"type": prim.tag, "size": size, "xyz": xyz, "rpy": rpy})
        links.append({"name": link.get("name"), "collisions": shapes})
    joints = []
    for j in root.findall("joint"):
        name = j.get("name")
        xyz, rpy = _origin(j, "joint " + name)
        axis = j.find("axis")
        joints.append({
            "name": name, "type": j.get("type"),
            "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": xyz, "rpy": rpy,
            "axis": _floats(axis.get("xyz"), "joint %s axis" % name) if axis is not None else [1.0, 0.0, 0.0],
        })
    children = {j["child"] for j in joints}
    roots = [lk["name"] for lk in links if lk["name"] not in children]
    if len(roots) != 1:
        raise LoadError("model %s: expected one root link, found %s" % (path, roots))
    return {"name": root.get("name"), "file": os.path.basename(path), "root": roots[0], "links": links,
            "joints": joints, "joint_names": [j["name"] for j in joints if j["type"] in ("revolute", "continuous")]}


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise LoadError("%s: empty file (no header)" % path)
    return rows[0], rows[1:]


def _columns(path, header, names):
    missing = [n for n in names if n not in header]
    if missing:
        raise LoadError("%s: missing column(s) %s" % (path, ", ".join(missing)))
    return {n: header.index(n) for n in names}


LOG_COLUMNS = ["t", "cycle", "mode", "faults", "est_x", "est_y", "est_z", "roll", "pitch", "yaw",
               "com_x", "com_y", "com_z", "com_ref_x", "com_ref_y", "com_ref_z",
               "lfoot_x", "lfoot_y", "lfoot_z", "rfoot_x", "rfoot_y", "rfoot_z", "stance_l", "stance_r",
               "lfoot_ref_x", "lfoot_ref_y", "lfoot_ref_z", "rfoot_ref_x", "rfoot_ref_y", "rfoot_ref_z",
               "fz_l", "fz_r", "mpc_solved", "mpc_iterations", "planner_ran", "planner_iterations",
               "planner_clearance", "true_x", "true_y", "true_z", "true_com_x", "true_com_y", "true_com_z",
               "true_lfoot_x", "true_lfoot_y", "true_lfoot_z", "true_rfoot_x", "true_rfoot_y", "true_rfoot_z",
               "clearance", "obstacles", "o0_x", "o0_y", "o0_z", "o1_x", "o1_y", "o1_z"]
TIMING_COLUMNS = ["cycle", "tick_us", "wbc_us", "planner_us", "mpc_solve_ms"]


def ReadRunLog(run_dir):
    """The per-tick data of a run as a list of dicts (one per tick) with the keys the frames need, and notes on
    what was shown instead of what is missing. Today: log.csv + timing.csv; the flight log reader goes here."""
    log_path = os.path.join(run_dir, "log.csv")
    header, rows = _read_csv(log_path)
    ix = _columns(log_path, header, LOG_COLUMNS)
    timing = {}
    timing_path = os.path.join(run_dir, "timing.csv")
    if os.path.exists(timing_path):
        th, trows = _read_csv(timing_path)
        tx = _columns(timing_path, th, TIMING_COLUMNS)
        for r in trows:
            if len(r) == len(th):
                timing[r[tx["cycle"]]] = [float(r[tx[k]]) for k in TIMING_COLUMNS[1:]]
    ticks = []
    for n, r in enumerate(rows):
        if len(r) != len(header):
            raise LoadError("%s: line %d has %d fields, the header %d" % (log_path, n + 2, len(r), len(header)))
        try:
            v = {k: float(r[i]) for k, i in ix.items()}
        except ValueError as e:
            raise LoadError("%s: line %d: %s" % (log_path, n + 2, e)) from None
        v["timing"] = timing.get(r[ix["cycle"]])
        ticks.append(v)
    if not ticks:
        raise LoadError("%s: no rows" % log_path)
    return ticks


def _strider_log():
    if LOG_DIR not in sys.path:
        sys.path.insert(0, LOG_DIR)
    import strider_log  # noqa: E402 (tools/log/strider_log.py: the one reader of the format)
    return strider_log


def ReadFlightLog(run_dir, cycles, window):
    """Joint positions and obstacle centres per frame from the run's flight log (*.sfl in run_dir), for frames
    starting at the given control cycles, each covering `window` cycles (the first record inside the window).
    Returns {"labels": [log joint names], "q": [per frame: [rad or None per joint] or None], "obstacles": [per frame:
    [[x y z]...] or None], "obstacle_source": str, "shapes": {index: (shape, size)}, "notes": [...]}, or None when
    the directory holds no flight log. A damaged log gives what reads and says what did not; it never raises."""
    try:
        names = sorted(n for n in os.listdir(run_dir) if n.endswith(".sfl"))
    except OSError:
        return None
    if not names:
        return None
    out = {"files": names, "labels": list(LOG_JOINTS), "q": None, "obstacles": None, "obstacle_source": None,
           "shapes": {}, "notes": []}
    try:
        import numpy as np
        sl = _strider_log()
        run = sl.open_run(run_dir)
    except Exception as e:  # ImportError (no numpy), FormatError, OSError: all mean "nominal posture"
        out["notes"].append("flight log unreadable (%s: %s)" % (type(e).__name__, e))
        return out
    for f in run.files:
        damage = []
        if f.bad_blocks:
            damage.append("%d bad block(s)" % f.bad_blocks)
        if f.torn_tail_bytes:
            damage.append("torn tail of %d B" % f.torn_tail_bytes)
        if f.resyncs:
            damage.append("%d resync(s)" % f.resyncs)
        if damage:
            out["notes"].append("%s: %s skipped" % (os.path.basename(f.path), ", ".join(damage)))
    unread = len(run.log_files) + len(run.full_files) - len(run.files)
    if unread:
        out["notes"].append("%d .sfl file(s) without a readable header" % unread)
    cycles = np.asarray(cycles, dtype=np.uint64)

    def pick(rec_cycles):  # index of the first record in each frame's window, or -1
        if len(rec_cycles) == 0:
            return np.full(len(cycles), -1)
        i = np.searchsorted(rec_cycles, cycles, side="left")
        ok = i < len(rec_cycles)
        ii = np.minimum(i, len(rec_cycles) - 1)
        ok &= rec_cycles[ii] < cycles + np.uint64(window)
        return np.where(ok, ii, -1)

    try:
        labels = run.labels.get("joint") or list(LOG_JOINTS)
        if tuple(labels) != LOG_JOINTS:
            out["notes"].append("the log's joint labels differ from firmware's order (mapped by name)")
        unknown = [n for n in labels if n not in LOG_TO_URDF]
        if unknown:
            out["notes"].append("log joints not in the model, not drawn: %s" % " ".join(unknown))
        out["labels"] = labels
        j = run.stream("joints")
        if len(j):
            raw = j.rec["q"]  # fixed point; INT32_MIN: not finite
            q = raw.astype(np.float64) * j.fields["q"].scale
            bad = raw == np.iinfo(np.int32).min
            ix = pick(j.rec["cycle"])
            out["q"] = [None if k < 0 else [None if b else float(v) for v, b in zip(q[k], bad[k])] for k in ix]
            missing = int((ix < 0).sum())
            if missing:
                out["notes"].append("%d of %d frames have no joint record (drawn at the nominal posture)"
                                    % (missing, len(ix)))
        else:
            out["notes"].append("the flight log has no joint records")
    except Exception as e:  # a log that parses but whose joints stream does not: keep the rest
        out["q"] = None
        out["notes"].append("joint positions unreadable (%s: %s)" % (type(e).__name__, e))
    try:
        tr = run.stream("truth") if "truth" in run.schema.streams else None
        if tr is not None and len(tr) and "obstacles" in tr:
            ix = pick(tr.rec["cycle"])
            n_max = sum(1 for k in range(64) if ("o%d_x" % k) in tr.fields)
            cnt = np.minimum(tr["obstacles"].astype(int), n_max)
            c = [np.stack([tr["o%d_%s" % (k, a)] for a in "xyz"], 1) for k in range(n_max)]
            out["obstacles"] = [None if k < 0 else [c[i][k].tolist() for i in range(cnt[k])] for k in ix]
            out["obstacle_source"] = "ground truth"
        ob = run.stream("obstacles")
        if len(ob):
            cnt, sh = ob["count"].astype(int), ob["shape"]
            for k in range(len(ob)):  # shapes and sizes of every obstacle the controller was given
                for i in range(min(cnt[k], sh.shape[1])):
                    if i not in out["shapes"]:
                        out["shapes"][i] = (int(sh[k, i]), [float(ob[a][k, i]) for a in ("sx", "sy", "sz")])
                if len(out["shapes"]) >= sh.shape[1]:
                    break
            if out["obstacles"] is None:  # the robot: what the controller was given (last record at or before)
                oc = ob.rec["cycle"]
                i = np.searchsorted(oc, cycles, side="right") - 1
                out["obstacles"] = [None if k < 0 else
                                    [[float(ob[a][k, m]) for a in ("px", "py", "pz")] for m in range(cnt[k])]
                                    for k in i]
                out["obstacle_source"] = "the controller's obstacles"
    except Exception as e:
        out["obstacles"] = None
        out["notes"].append("obstacles unreadable (%s: %s)" % (type(e).__name__, e))
    return out


def _r(x, nd=4):
    return round(x, nd) if math.isfinite(x) else None


def _v(t, keys, nd=4):
    return [_r(t[k], nd) for k in keys]


def _has_truth(ticks):
    return any(t["true_z"] != 0.0 for t in ticks)


def MakeFrame(window, truth, q=None, obstacles=None):
    """One frame (the schema shared with the live stream) from the ticks of its window: the state at the first
    tick, tick/WBC times as the maximum over the window, every MPC and planner solve of the window as an event.
    q: the flight log's joint positions [rad] (header q_joints order) or None; obstacles: every obstacle centre
    from the flight log, or None (then the two of log.csv)."""
    t = window[0]
    base_keys = ["true_x", "true_y", "true_z"] if truth else ["est_x", "est_y", "est_z"]
    lf = ["true_lfoot_x", "true_lfoot_y", "true_lfoot_z"] if truth else ["lfoot_x", "lfoot_y", "lfoot_z"]
    rf = ["true_rfoot_x", "true_rfoot_y", "true_rfoot_z"] if truth else ["rfoot_x", "rfoot_y", "rfoot_z"]
    com = _v(t, ["true_com_x", "true_com_y", "true_com_z"] if truth else ["com_x", "com_y", "com_z"])
    com_ref = _v(t, ["com_ref_x", "com_ref_y", "com_ref_z"])
    n_obs = int(t["obstacles"]) if obstacles is None else len(obstacles)
    mpc, planner, tick_us, wbc_us = [], [], None, None
    for w in window:
        tm = w["timing"]
        if tm is not None:
            tick_us = max(tick_us or 0.0, tm[0])
            wbc_us = max(wbc_us or 0.0, tm[1])
        if w["mpc_solved"]:
            mpc.append([_r(w["t"]), _r(tm[3], 3) if tm else None, int(w["mpc_iterations"])])
        if w["planner_ran"]:
            planner.append([_r(w["t"]), _r(tm[2], 2) if tm else None, int(w["planner_iterations"])])
    err = None
    if truth:
        err = _r(math.dist([t["est_x"], t["est_y"], t["est_z"]], [t["true_x"], t["true_y"], t["true_z"]]))
    return {
        "t": _r(t["t"]), "cycle": int(t["cycle"]), "mode": int(t["mode"]), "faults": int(t["faults"]),
        "base": _v(t, base_keys) + _v(t, ["roll", "pitch", "yaw"]),
        "q": None if q is None else [None if v is None or not math.isfinite(v) else int(round(v / Q_UNIT))
                                     for v in q],
        "com": com, "com_ref": com_ref,
        "feet": [_v(t, lf), _v(t, rf)],
        "feet_ref": [_v(t, ["lfoot_ref_x", "lfoot_ref_y", "lfoot_ref_z"]),
                     _v(t, ["rfoot_ref_x", "rfoot_ref_y", "rfoot_ref_z"])],
        "stance": [int(t["stance_l"]), int(t["stance_r"])],
        "fz": [_r(t["fz_l"], 1), _r(t["fz_r"], 1)],
        "obstacles": ([[_r(v) for v in p] for p in obstacles] if obstacles is not None else
                      [_v(t, ["o%d_x" % i, "o%d_y" % i, "o%d_z" % i]) for i in range(min(n_obs, 2))]),
        "obstacle_count": n_obs,
        "clearance": _r(t["clearance"]) if truth and n_obs > 0 else None,
        # -1 is the log's "no value" (the planner had no finite clearance to report).
        "planner_clearance": _r(t["planner_clearance"]) if n_obs > 0 and t["planner_clearance"] != -1.0 else None,
        "com_error": _r(math.dist(com[:2], com_ref[:2])) if None not in com + com_ref else None,
        "est_error": err,
        "tick_us": _r(tick_us, 1) if tick_us is not None else None,
        "wbc_us": _r(wbc_us, 1) if wbc_us is not None else None,
        "mpc": mpc, "planner": planner,
    }


def _footsteps(run_dir):
    path = os.path.join(run_dir, "footsteps.csv")
    out = {"nominal": [], "planned": []}
    if not os.path.exists(path):
        return out
    header, rows = _read_csv(path)
    ix = _columns(path, header, ["kind", "index", "foot", "x", "y", "z", "yaw", "t_touchdown", "t_liftoff"])
    for r in rows:
        kind = r[ix["kind"]]
        if kind not in out:
            raise LoadError("%s: kind '%s' is not nominal or planned" % (path, kind))
        out[kind].append({"index": int(r[ix["index"]]), "foot": int(r[ix["foot"]]),
                          "xyz": [float(r[ix[k]]) for k in ("x", "y", "z")], "yaw": float(r[ix["yaw"]]),
                          "t_touchdown": float(r[ix["t_touchdown"]]), "t_liftoff": float(r[ix["t_liftoff"]])})
    return out


def ActualFootsteps(ticks, truth):
    """Where each foot stood while walking: one step per stance phase (mode walk), at the sole's position in the
    middle of the phase; its yaw is the torso's (the sole's own yaw is not logged)."""
    steps = []
    for foot, side in ((0, "l"), (1, "r")):
        keys = ["true_%sfoot_%s" % (side, a) for a in "xyz"] if truth else ["%sfoot_%s" % (side, a) for a in "xyz"]
        start = None
        for i, t in enumerate(ticks + [None]):
            on = t is not None and t["mode"] == 3 and t["stance_" + side] == 1
            if on and start is None:
                start = i
            elif not on and start is not None:
                mid = ticks[(start + i - 1) // 2]
                steps.append({"foot": foot, "xyz": _v(mid, keys), "yaw": _r(mid["yaw"]),
                              "t_touchdown": _r(ticks[start]["t"]), "t_liftoff": _r(ticks[i - 1]["t"])})
                start = None
    steps.sort(key=lambda s: s["t_touchdown"])
    for n, s in enumerate(steps):
        s["index"] = n
    return steps


def _obstacle_shapes(run_dir):
    path = os.path.join(run_dir, "obstacles.csv")
    if not os.path.exists(path):
        return []
    header, rows = _read_csv(path)
    ix = _columns(path, header, ["index", "shape", "size_x", "size_y", "size_z"])
    out = []
    for r in rows:
        shape = r[ix["shape"]]
        if shape not in ("sphere", "cylinder", "box"):
            raise LoadError("%s: shape '%s' is not sphere, cylinder or box" % (path, shape))
        out.append({"index": int(r[ix["index"]]), "shape": shape,
                    "size": [float(r[ix[k]]) for k in ("size_x", "size_y", "size_z")]})
    return out


def _read_text(path):
    with open(path) as f:
        return f.read()


def _read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise LoadError("%s: %s" % (path, e)) from None


def Classify(directory):
    """'run' or 'campaign'; LoadError naming what a run or a campaign directory holds otherwise."""
    if not os.path.isdir(directory):
        raise LoadError("%s is not a directory" % directory)
    if os.path.isfile(os.path.join(directory, "campaign.json")):
        return "campaign"
    if os.path.isfile(os.path.join(directory, "log.csv")):
        return "run"
    raise LoadError("%s is neither a run directory (log.csv, from strider-sim/strider-fw --out) nor a campaign "
                    "directory (campaign.json, from strider-sim --campaign --out)" % directory)


def _joint_map(model, labels):
    """For each model joint (model["joint_names"] order), the index of the frame "q" entry that drives it, or -1
    (drawn at the nominal posture)."""
    m = [-1] * len(model["joint_names"])
    at = {n: i for i, n in enumerate(model["joint_names"])}
    for k, name in enumerate(labels):
        for urdf in LOG_TO_URDF.get(name, ()):
            if urdf in at:
                m[at[urdf]] = k
    return m


def Header(run_dir, model, truth, rate_hz, tick_hz, name=None, flight=None):
    """Everything of a run but its frames: also the first message of a live stream. flight: ReadFlightLog()."""
    summary_path = os.path.join(run_dir, "summary.json")
    scenario_path = os.path.join(run_dir, "scenario.yaml")
    nominal = [NOMINAL_POSTURE.get(n, 0.0) for n in model["joint_names"]]
    files = sorted(f for f in os.listdir(run_dir) if os.path.isfile(os.path.join(run_dir, f)))
    notes = flight["notes"] if flight else []
    if flight is None:
        joints = "nominal standing posture (no flight log *.sfl in the run directory; log.csv has no joints)"
    elif flight["q"] is None:
        joints = "nominal standing posture (flight log without joint positions: %s)" % "; ".join(notes)
    else:
        joints = "measured joint positions (flight log %s)" % ", ".join(flight["files"])
    if flight is not None and flight["obstacles"] is not None:
        obstacles = "every obstacle (flight log: %s)" % flight["obstacle_source"]
    else:
        obstacles = "the first two obstacles (log.csv logs two centres)"
    labels = flight["labels"] if flight and flight["q"] is not None else []
    return {
        "schema": SCHEMA,
        "kind": "run",
        "name": name or os.path.basename(os.path.abspath(run_dir)),
        "files": files,
        "shown": {
            "joints": joints,
            "base": ("ground-truth position (simulation) with the estimated orientation" if truth
                     else "estimated position and orientation"),
            "feet": ("ground-truth soles (simulation); sole yaw = torso yaw (not logged)" if truth
                     else "estimated soles; sole yaw = torso yaw (not logged)"),
            "obstacles": obstacles,
            "planned_footsteps": "the final plan (footsteps.csv); per-tick plans are not logged",
            "prediction": "constant velocity over %.1f s (the planner's default horizon), velocity from the logged "
                          "centres" % PREDICTION_HORIZON_S,
        },
        "frame_rate_hz": rate_hz,
        "tick_rate_hz": tick_hz,
        "model": model,
        "nominal_q": nominal,
        # Frame "q": integers in q_unit rad, in q_joints order (the flight log's); q_map: for each model joint the
        # q index that drives it (both rolling-knee hinges get the knee's one coordinate), -1 = nominal_q.
        "q_joints": labels,
        "q_unit": Q_UNIT,
        "q_map": _joint_map(model, labels),
        "log_notes": [n for n in notes if flight["q"] is not None] if flight else [],
        "summary": _read_json(summary_path) if os.path.exists(summary_path) else None,
        "scenario_yaml": _read_text(scenario_path) if os.path.exists(scenario_path) else None,
        "obstacle_shapes": _obstacle_shapes(run_dir),
        "prediction_horizon_s": PREDICTION_HORIZON_S,
        "modes": MODES,
    }


def LoadRun(run_dir, model=None, rate_hz=DEFAULT_RATE_HZ, name=None):
    """The replay of one run directory: header, footsteps (nominal, planned, actual) and frames at rate_hz."""
    if not (0.0 < rate_hz <= MAX_RATE_HZ):
        raise LoadError("--rate-hz must be in (0, %g], got %g" % (MAX_RATE_HZ, rate_hz))
    if Classify(run_dir) != "run":
        raise LoadError("%s is a campaign directory, not a run" % run_dir)
    model = model or LoadModel()
    ticks = ReadRunLog(run_dir)
    dt = ticks[1]["t"] - ticks[0]["t"] if len(ticks) > 1 else 0.001
    tick_hz = round(1.0 / dt) if dt > 0 else 1000
    every = max(1, int(round(tick_hz / rate_hz)))
    truth = _has_truth(ticks)
    starts = range(0, len(ticks), every)
    flight = ReadFlightLog(run_dir, [int(ticks[i]["cycle"]) for i in starts], every)
    replay = Header(run_dir, model, truth, tick_hz / every, tick_hz, name, flight)
    for i, (shape, size) in sorted((flight or {}).get("shapes", {}).items()):  # obstacles.csv has not these
        if i not in {o["index"] for o in replay["obstacle_shapes"]} and shape in (0, 1, 2):
            replay["obstacle_shapes"].append({"index": i, "shape": ("sphere", "cylinder", "box")[shape], "size": size})
    fs = _footsteps(run_dir)
    fs["actual"] = ActualFootsteps(ticks, truth)
    replay["footsteps"] = fs
    fq = flight["q"] if flight and flight["q"] is not None else [None] * len(starts)
    fo = flight["obstacles"] if flight and flight["obstacles"] is not None else None
    replay["frames"] = [MakeFrame(ticks[i:i + every], truth, fq[n], fo[n] if fo is not None else None)
                        for n, i in enumerate(starts)]
    return replay


# Per-run keys of the campaign's failure taxonomy (strider-sim --campaign; firmware/sim/campaign.hpp): not parameters.
TAXONOMY_KEYS = ("outcome", "fell", "contact", "first_fault", "first_fault_s", "first_contact_s", "fall_s", "exit_code",
                 "obstacle_count")


def FailureClass(run):
    """The campaign's own failure class when it has one ("outcome": success | fall | contact | short_of_goal |
    unreachable | crashed; older files: "failure_class"), else one derived from the run's summary."""
    if run.get("outcome"):
        return "" if run["outcome"] == "success" else run["outcome"]
    if run.get("failure_class"):
        return run["failure_class"]
    if run.get("success"):
        return ""
    s = run.get("summary")
    if not isinstance(s, dict):
        return "no summary (run did not finish)"
    if s.get("fell"):
        return "fell"
    if s.get("collisions", 0) > 0:
        return "collision"
    if s.get("faults"):
        return "fault"
    if not s.get("goal_reached", True):
        return "goal not reached"
    return "failed"


def _run_parameters(run):
    p = {}
    obs = run.get("obstacles") or []
    if obs:
        p["obstacles"] = len(obs)
        p["radius_m"] = [o.get("radius_m") for o in obs]
        p["entry_time_s"] = [o.get("entry_time_s") for o in obs]
        p["speed_mps"] = [o.get("speed_mps") for o in obs]
    for k, v in run.items():  # other scalar parameters a campaign kind may add
        if k not in ("index", "seed", "success", "summary", "obstacles", "failure_class") + TAXONOMY_KEYS and \
                not isinstance(v, (dict, list)):
            p[k] = v
    return p


def LoadCampaign(campaign_dir):
    """The run table of a campaign directory, failures first (then by index); each row names its run directory."""
    c = _read_json(os.path.join(campaign_dir, "campaign.json"))
    if not isinstance(c, dict):
        raise LoadError("%s/campaign.json: expected an object" % campaign_dir)
    runs = c.get("runs")
    if runs is None:  # push_map campaigns record cells: list the run directories instead
        runs = []
        runs_dir = os.path.join(campaign_dir, "runs")
        names = sorted(os.listdir(runs_dir), key=lambda n: (len(n), n)) if os.path.isdir(runs_dir) else []
        for n in names:
            if not n.isdigit():
                continue
            sp = os.path.join(runs_dir, n, "summary.json")
            s = _read_json(sp) if os.path.exists(sp) else None
            ok = isinstance(s, dict) and not s.get("fell") and s.get("collisions", 0) == 0
            runs.append({"index": int(n), "seed": s.get("seed") if s else None, "success": ok, "summary": s})
    rows = []
    for run in runs:
        if not isinstance(run, dict) or "index" not in run:
            raise LoadError("%s/campaign.json: every run needs an index" % campaign_dir)
        s = run.get("summary") if isinstance(run.get("summary"), dict) else {}
        rel = "runs/%d" % int(run["index"])
        rows.append({
            "index": int(run["index"]), "seed": run.get("seed"), "success": bool(run.get("success")),
            "failure_class": FailureClass(run), "parameters": _run_parameters(run),
            "fell": s.get("fell"), "collisions": s.get("collisions"), "goal_reached": s.get("goal_reached"),
            "min_clearance_m": s.get("min_obstacle_clearance_m"), "sim_time_s": s.get("sim_time_s"),
            "path": rel, "viewable": os.path.isfile(os.path.join(campaign_dir, rel, "log.csv")),
        })
    rows.sort(key=lambda r: (r["success"], r["index"]))
    return {"schema": CAMPAIGN_SCHEMA, "kind": "campaign", "name": c.get("name", os.path.basename(campaign_dir)),
            "campaign_kind": c.get("kind"), "seed": c.get("seed"), "config": c.get("config"),
            "totals": c.get("totals"), "runs": rows}


def main(argv):
    args = argv[1:]
    rate = DEFAULT_RATE_HZ
    if "--rate-hz" in args:
        i = args.index("--rate-hz")
        try:
            rate = float(args[i + 1])
        except (IndexError, ValueError):
            print("run_loader: --rate-hz needs a number in (0, %g]" % MAX_RATE_HZ, file=sys.stderr)
            return 2
        del args[i:i + 2]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        kind = Classify(args[0])
        out = LoadCampaign(args[0]) if kind == "campaign" else LoadRun(args[0], rate_hz=rate)
    except LoadError as e:
        print("run_loader: %s" % e, file=sys.stderr)
        return 2
    json.dump(out, sys.stdout, separators=(",", ":"), allow_nan=False)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
