# SPDX-License-Identifier: MIT
"""Live telemetry for the viewer: a source publishes frames (the replay's frame schema, run_loader.MakeFrame) into a
Broadcaster, which numbers them and hands each WebSocket client its own bounded queue.

Sources: RecordedRunSource (strider-view --live-replay DIR) plays a recorded run at real time as if it came from the
robot; LcmTelemetrySource (strider-view --live) runs strider-view-bridge on the robot's LCM link and turns its JSON
lines into frames and link status messages ({"type": "link"}: the bridge's counters, its state)."""
import collections
import json
import threading
import time

import run_loader

LIVE_RATE_HZ = 50.0  # frames per second of a live stream (the page draws at most its display rate anyway)
CLIENT_QUEUE = 64    # frames a slow client may fall behind before the oldest are dropped (seen as seq gaps)


class TelemetrySource:
    """The interface of a live source: a header once, then frames until stop is set."""

    def header(self):
        raise NotImplementedError

    def Run(self, publish, stop):
        """Calls publish(frame) for every frame until stop (a threading.Event) is set."""
        raise NotImplementedError


class RecordedRunSource(TelemetrySource):
    """A recorded run streamed at real time (its frames at their logged times), from the start again at its end."""

    def __init__(self, run_dir, rate_hz=LIVE_RATE_HZ, loop=True):
        self.replay_ = run_loader.LoadRun(run_dir, rate_hz=rate_hz)
        self.loop_ = loop

    def header(self):
        h = {k: v for k, v in self.replay_.items() if k not in ("frames", "footsteps")}
        # A live robot knows its plans, not where it will have stepped.
        h["footsteps"] = {k: v for k, v in self.replay_["footsteps"].items() if k != "actual"}
        h["footsteps"]["actual"] = []
        h["kind"] = "live"
        h["source"] = "recorded run streamed at real time (strider-view --live-replay)"
        return h

    def Run(self, publish, stop):
        frames = self.replay_["frames"]
        t_first = frames[0]["t"]
        while not stop.is_set():
            start = time.monotonic()
            for f in frames:
                deadline = start + (f["t"] - t_first)
                delay = deadline - time.monotonic()
                if delay > 0 and stop.wait(delay):
                    return
                publish(f)
            if not self.loop_:
                return


class Subscriber:
    """One client's queue: the newest CLIENT_QUEUE messages; older ones are dropped and counted."""

    def __init__(self):
        self.queue_ = collections.deque(maxlen=CLIENT_QUEUE)
        self.cond_ = threading.Condition()
        self.dropped = 0

    def Put(self, message):
        with self.cond_:
            if len(self.queue_) == self.queue_.maxlen:
                self.dropped += 1
            self.queue_.append(message)
            self.cond_.notify()

    def Get(self, timeout):
        """The oldest queued message, or None after timeout seconds without one."""
        with self.cond_:
            if not self.queue_ and not self.cond_.wait(timeout):
                return None
            return self.queue_.popleft() if self.queue_ else None


class Broadcaster:
    """Runs a source on its own thread and fans its frames out as JSON text, numbered (seq) and stamped (sent_unix)."""

    def __init__(self, source):
        self.source_ = source
        self.header_ = source.header()
        self.lock_ = threading.Lock()
        self.subscribers_ = []
        self.seq_ = 0
        self.stop_ = threading.Event()
        self.status_ = None  # the newest link status message (JSON bytes), sent to a client when it connects
        if hasattr(source, "status"):
            source.status = self.PublishStatus
        self.thread_ = threading.Thread(target=self.source_.Run, args=(self.Publish, self.stop_), daemon=True)

    def header(self):
        return self.header_

    def Start(self):
        self.thread_.start()

    def Stop(self):
        self.stop_.set()
        self.thread_.join(timeout=2.0)

    def Publish(self, frame):
        with self.lock_:
            self.seq_ += 1
            message = json.dumps({"type": "frame", "seq": self.seq_, "sent_unix": round(time.time(), 4),
                                  "frame": frame}, separators=(",", ":"), allow_nan=False).encode()
            for s in self.subscribers_:
                s.Put(message)

    def PublishStatus(self, status):
        """A link status message (not a frame: no seq), to every client now and to each new one first."""
        message = json.dumps({"type": "link", "sent_unix": round(time.time(), 4), "link": status},
                             separators=(",", ":"), allow_nan=False).encode()
        with self.lock_:
            self.status_ = message
            for s in self.subscribers_:
                s.Put(message)

    def Subscribe(self):
        s = Subscriber()
        with self.lock_:
            self.subscribers_.append(s)
            if self.status_ is not None:
                s.Put(self.status_)
        return s

    def Unsubscribe(self, s):
        with self.lock_:
            self.subscribers_.remove(s)


# ---- The live robot: strider-view-bridge's JSON lines (tools/viewer/bridge) -> frames and link status ----

BRIDGE_READY_S = 5.0    # the bridge must say "ready" within this (it loads the key and opens LCM first)
BRIDGE_RESTART_S = 2.0  # after the bridge dies, it is started again this much later
OBSTACLE_HOLD_S = 1.0   # verified obstacle sets are drawn this long after their arrival
MAX_LINE = 65536        # a bridge line longer than this is not ours: dropped and counted


class BridgeError(Exception):
    """The bridge could not start (bad key file, bad URL): its own message, for an exit-2 error."""


def _num(v, lo, hi):
    """v as a float when it is a finite number in [lo, hi]; ValueError otherwise (bool is no number here)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
        raise ValueError("number out of [%g, %g]: %r" % (lo, hi, v))
    return float(v)


def _int(v, lo, hi):
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise ValueError("integer out of [%d, %d]: %r" % (lo, hi, v))
    return v


def _vec(v, n, lim):
    if not isinstance(v, list) or len(v) != n:
        raise ValueError("vector of %d expected: %r" % (n, v))
    return [round(_num(x, -lim, lim), 4) for x in v]


MAX_COUNT = (1 << 53) - 1
REASONS = ("malformed", "no_key", "bad_mac", "stale", "future", "replayed", "too_many_senders", "bad_kind",
           "non_finite", "out_of_range", "queue_full", "rejected_by_mode")
SHAPES = ("sphere", "cylinder", "box")


def _channel_stats(c):
    out = {k: _int(c[k], 0, MAX_COUNT) for k in ("received", "accepted", "lost", "out_of_order", "restarts",
                                                  "rejected_total")}
    rej = c["rejected"]
    if not isinstance(rej, dict) or any(k not in REASONS for k in rej):
        raise ValueError("unknown reject reason in %r" % rej)
    out["rejected"] = {k: _int(v, 0, MAX_COUNT) for k, v in rej.items()}
    return out


def StateToFrame(s, obstacles):
    """A bridge 'state' line (already bounded by the bridge; checked again here) as a frame of the replay schema
    (run_loader.MakeFrame) plus a 'live' part with what only telemetry has. ValueError when anything is off.
    What telemetry_t does not carry is null: CoM and its reference, the feet's positions, contact forces."""
    t = round(_num(s["t"], 0.0, 1e9), 4)
    mask = int(s["fault_mask"], 16) if isinstance(s["fault_mask"], str) and len(s["fault_mask"]) <= 18 else None
    if mask is None or mask >= 1 << 64:
        raise ValueError("fault_mask: %r" % s["fault_mask"])
    steps = []
    for f in s["footsteps"][:4]:
        xy = _vec(f["xy"], 2, 1e3)
        steps.append({"foot": _int(int(f["foot"]) if isinstance(f["foot"], float) and f["foot"].is_integer()
                                   else f["foot"], 0, 1),
                      "xyz": xy + [0.0], "yaw": round(_num(f["yaw"], -7, 7), 4),
                      "t_touchdown": round(_num(f["t_touchdown"], -1e9, 1e9), 4)})
    clearance = _num(s["planner_clearance"], -1.0, 1e4)
    return {
        "t": t, "cycle": _int(s["cycle"], 0, MAX_COUNT), "mode": _int(s["mode"], 0, 4),
        "faults": mask & MAX_COUNT, "faults_hex": "0x%x" % mask,
        "base": _vec(s["position"], 3, 1e3) + _vec(s["rpy"], 3, 7.0),
        "q": None, "com": None, "com_ref": None, "feet": None, "feet_ref": None,
        "stance": [1 if x else 0 for x in _vec(s["stance"], 2, 1)],
        "fz": [None, None],
        "obstacles": [o["position"] for o in obstacles],
        "obstacle_count": _int(s["obstacles"], 0, 8),
        "clearance": None,
        "planner_clearance": round(clearance, 4) if clearance >= 0 else None,
        "com_error": None, "est_error": None,
        "tick_us": round(_num(s["tick_us"], 0, 1e9), 1), "wbc_us": round(_num(s["wbc_us"], 0, 1e9), 1),
        "mpc": [], "planner": [],
        "live": {
            "seq": _int(s["seq"], 1, MAX_COUNT), "latency_ms": round(_num(s["latency_ms"], -1e12, 1e12), 2),
            "velocity": _vec(s["velocity"], 3, 100), "angular_velocity": _vec(s["angular_velocity"], 3, 100),
            "goal_active": s["goal_active"] is True, "goal": _vec(s["goal"], 3, 1e3),
            "goal_distance": round(_num(s["goal_distance"], -1, 1e4), 3), "goal_reached": s["goal_reached"] is True,
            "cmd_velocity": _vec(s["cmd_velocity"], 3, 100), "steps_remaining": _int(s["steps_remaining"], -1, 100000),
            "footsteps": steps, "mpc_iterations": _int(s["mpc_iterations"], 0, 1000000),
            "mpc_status": _int(s["mpc_status"], -128, 127), "mpc_failures": _int(s["mpc_failures"], 0, MAX_COUNT),
            "mpc_age": round(_num(s["mpc_age"], -1, 1e9), 3), "planner_safe": s["planner_safe"] is True,
            "overruns": _int(s["overruns"], 0, MAX_COUNT), "first_fault": _int(s["first_fault"], -1, 63),
            "fault_bits": [_int(b, 0, 63) for b in s["fault_bits"][:64]],
            "heartbeat_age": round(_num(s["heartbeat_age"], -1, 1e9), 3),
            "obstacle_age": round(_num(s["obstacle_age"], -1, 1e9), 3),
            "obstacle_freshness": _int(s["obstacle_freshness"], 0, 2), "key_loaded": s["key_loaded"] is True,
            "commands_accepted": _int(s["commands_accepted"], 0, MAX_COUNT),
            "commands_rejected": _int(s["commands_rejected"], 0, MAX_COUNT),
            "obstacles_rejected": _int(s["obstacles_rejected"], 0, MAX_COUNT),
            "telemetry_drops": _int(s["telemetry_drops"], 0, MAX_COUNT),
            "obstacles_shown": [{"shape": o["shape"], "size": o["size"], "position": o["position"]}
                                for o in obstacles],
        },
    }, _int(s["mpc_seq"], -1, MAX_COUNT), _num(s["mpc_solve_ms"], 0, 1e6), s["planner_ran"] is True, \
        _num(s["planner_us"], 0, 1e9)


def ObstaclesOf(line):
    """The verified obstacle list of a bridge 'obstacles' line, checked."""
    out = []
    for o in line["list"][:8]:
        if o["shape"] not in SHAPES:
            raise ValueError("shape %r" % o["shape"])
        out.append({"shape": o["shape"], "position": _vec(o["position"], 3, 50), "velocity": _vec(o["velocity"], 3, 5),
                    "size": _vec(o["size"], 3, 5)})
    return out


class LcmTelemetrySource(TelemetrySource):
    """The live robot (strider-view --live): runs strider-view-bridge, which subscribes to the LCM link, checks
    and bounds every message, and writes JSON lines; turns them into frames (at most LIVE_RATE_HZ) and link status
    messages. The bridge dying is reported to the page and it is started again."""

    def __init__(self, bridge, url, key_file, rate_hz=LIVE_RATE_HZ):
        self.argv_ = [bridge, "--lcm-url", url, "--key-file", key_file]
        self.url_ = url
        self.period_ = 1.0 / rate_hz
        self.status = None  # set by the Broadcaster: status(dict) sends a link message to every page
        self.proc_ = None
        self.starts = 0
        self.proc_ = self._start()  # a bad key or URL: BridgeError now, before the server listens

    def _start(self):
        import subprocess
        try:
            p = subprocess.Popen(self.argv_, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
        except OSError as e:
            raise BridgeError("cannot run the bridge %s: %s (build it: cmake --build build --target "
                              "strider-view-bridge)" % (self.argv_[0], e.strerror or e)) from None
        self.starts += 1
        self.stderr_tail_ = collections.deque(maxlen=20)
        threading.Thread(target=self._drain_stderr, args=(p,), daemon=True).start()
        ready = threading.Event()
        first = []

        def wait_first():
            first.append(p.stdout.readline(MAX_LINE))
            ready.set()
        threading.Thread(target=wait_first, daemon=True).start()
        if not ready.wait(BRIDGE_READY_S) or not first[0].startswith(b'{"type":"ready"'):
            p.kill()
            rc = p.wait()
            time.sleep(0.05)  # the stderr thread's last lines
            msg = " / ".join(self.stderr_tail_) or "no message"
            raise BridgeError("the bridge did not start (exit %s): %s" % (rc, msg))
        return p

    def _drain_stderr(self, p):
        for line in p.stderr:
            self.stderr_tail_.append(line.decode("utf-8", "replace").strip()[:300])

    def header(self):
        model = run_loader.LoadModel()
        return {
            "schema": run_loader.SCHEMA, "kind": "live", "name": "live robot",
            "source": "robot telemetry over LCM (%s), through strider-view-bridge" % self.url_,
            "shown": {
                "joints": "nominal standing posture (telemetry_t has no joint positions)",
                "base": "the robot's estimated position and orientation (telemetry_t)",
                "feet": "not drawn: telemetry_t has no foot positions (stance flags in the text)",
                "com": "not drawn: telemetry_t has no CoM or MPC reference",
                "forces": "not drawn: telemetry_t has no contact forces",
                "planned_footsteps": "the next four footsteps of the robot's contact plan (telemetry_t)",
                "obstacles": "obstacle sets on STRIDER_OBSTACLES whose signature verifies with --key-file "
                             "(telemetry_t has only their count)",
            },
            "frame_rate_hz": round(1.0 / self.period_, 1), "tick_rate_hz": 1000.0,
            "model": model, "nominal_q": [run_loader.NOMINAL_POSTURE.get(n, 0.0) for n in model["joint_names"]],
            "summary": None, "scenario_yaml": None, "obstacle_shapes": [],
            "footsteps": {"nominal": [], "planned": [], "actual": []},
            "prediction_horizon_s": run_loader.PREDICTION_HORIZON_S, "modes": run_loader.MODES,
        }

    def _send_status(self, **kw):
        if self.status is not None:
            self.status(kw)

    def Run(self, publish, stop):
        while not stop.is_set():
            p = self.proc_ or self._try_start(stop)
            self.proc_ = None
            if p is None:
                continue
            self._pump(p, publish, stop)
            if stop.is_set():
                p.terminate()
                p.wait()
                return
            rc = p.wait()
            time.sleep(0.05)
            self._send_status(bridge="died", bridge_rc=rc, bridge_message=" / ".join(self.stderr_tail_)[-300:],
                              restart_in_s=BRIDGE_RESTART_S)
            stop.wait(BRIDGE_RESTART_S)

    def _try_start(self, stop):
        try:
            return self._start()
        except BridgeError as e:
            self._send_status(bridge="died", bridge_rc=None, bridge_message=str(e)[-300:],
                              restart_in_s=BRIDGE_RESTART_S)
            stop.wait(BRIDGE_RESTART_S)
            return None

    def _pump(self, p, publish, stop):
        obstacles, obstacles_at = [], 0.0
        pending, mpc, planner, last_mpc_seq = None, [], [], None
        last_publish = 0.0
        malformed = 0
        self._send_status(bridge="running", bridge_pid=p.pid, bridge_starts=self.starts)
        for raw in iter(lambda: p.stdout.readline(MAX_LINE), b""):
            if stop.is_set():
                return
            now = time.monotonic()
            try:
                line = json.loads(raw)
                kind = line["type"]
                if kind == "state":
                    if now - obstacles_at > OBSTACLE_HOLD_S:
                        obstacles = []
                    frame, mpc_seq, solve_ms, planner_ran, planner_us = StateToFrame(line, obstacles)
                    if mpc_seq != last_mpc_seq and last_mpc_seq is not None:
                        mpc.append([frame["t"], round(solve_ms, 3), frame["live"]["mpc_iterations"]])
                    last_mpc_seq = mpc_seq
                    if planner_ran:
                        planner.append([frame["t"], round(planner_us, 2), 0])
                    pending = frame
                elif kind == "obstacles":
                    obstacles, obstacles_at = ObstaclesOf(line), now
                elif kind == "counters":
                    self._send_status(bridge="running", bridge_pid=p.pid, bridge_starts=self.starts,
                                      rate_hz=_num(line["rate_hz"], 0, 1e6), age_s=_num(line["age_s"], -1, 1e9),
                                      state=_channel_stats(line["state"]), events=_channel_stats(line["events"]),
                                      obstacles=_channel_stats(line["obstacles"]), bridge_malformed=malformed)
                elif kind == "event":
                    pass  # events: counted by the bridge; the page's event list is a replay's (not yet live)
                else:
                    raise ValueError("type %r" % kind)
            except (ValueError, KeyError, TypeError, AttributeError, IndexError):
                malformed += 1  # not the bridge's format (or its bug): never shown
                continue
            if pending is not None and now - last_publish >= self.period_:
                pending["mpc"], pending["planner"] = mpc[-32:], planner[-32:]
                publish(pending)
                pending, mpc, planner, last_publish = None, [], [], now
