// SPDX-License-Identifier: MIT
// Health of a live telemetry link from the frames' sequence numbers and arrival times (no DOM: node can test it).

export class LinkHealth {
  constructor(windowMs = 1000) {
    this.windowMs = windowMs;
    this.arrivals = [];   // arrival times [ms] within the last window
    this.received = 0;
    this.dropped = 0;     // sequence numbers skipped (frames the server or the network lost)
    this.outOfOrder = 0;  // frames whose sequence number is not above the newest one's
    this.lastSeq = null;
    this.lastArrival = null;
  }

  /// A frame with sequence number seq arrived at nowMs. Returns false for an out-of-order frame (not to be drawn).
  OnFrame(seq, nowMs) {
    this.received += 1;
    this.lastArrival = nowMs;
    this.arrivals.push(nowMs);
    while (this.arrivals.length && this.arrivals[0] <= nowMs - this.windowMs) this.arrivals.shift();
    if (this.lastSeq !== null && seq <= this.lastSeq) {
      this.outOfOrder += 1;
      return false;
    }
    if (this.lastSeq !== null) this.dropped += seq - this.lastSeq - 1;
    this.lastSeq = seq;
    return true;
  }

  /// A new connection: its sequence numbers may start again (a restarted server); the counters go on.
  Reconnected() { this.lastSeq = null; }

  /// {rate_hz, age_ms, received, dropped, out_of_order} at nowMs (age null before the first frame).
  State(nowMs) {
    const recent = this.arrivals.filter((a) => a > nowMs - this.windowMs).length;
    return {
      rate_hz: recent * 1000 / this.windowMs,
      age_ms: this.lastArrival === null ? null : nowMs - this.lastArrival,
      received: this.received, dropped: this.dropped, out_of_order: this.outOfOrder,
    };
  }
}
