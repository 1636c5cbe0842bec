# SPDX-License-Identifier: MIT
"""Live telemetry for the viewer: a source publishes frames (the replay's frame schema, run_loader.MakeFrame) into a
Broadcaster, which numbers them and hands each WebSocket client its own bounded queue.

Sources today: RecordedRunSource (strider-view --live-replay DIR) plays a recorded run at real time as if it came
from the robot. A source of the robot's LCM state telemetry ([ops], not built yet) is another TelemetrySource: its
header() from the model file and the first status message, its Run() turning each telemetry message into a frame
and calling publish(frame)."""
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

    def Subscribe(self):
        s = Subscriber()
        with self.lock_:
            self.subscribers_.append(s)
        return s

    def Unsubscribe(self, s):
        with self.lock_:
            self.subscribers_.remove(s)
