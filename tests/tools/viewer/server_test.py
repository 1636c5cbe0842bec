#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""strider-view as a process: the address it binds, the paths it refuses (.., %2e%2e, absolute paths, symlinks out),
its errors on bad input, and the WebSocket of --live-replay (RFC 6455 handshake vector, framing, sequence).
usage: server_test.py REPO_ROOT DATA_DIR"""
import base64
import http.client
import json
import os
import re
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import unittest

ROOT, DATA = sys.argv[1], sys.argv[2]
VIEW = os.path.join(ROOT, "tools", "viewer", "strider-view")
SECRET = "strider-view-test-secret-7f3a"


class Server:
    """strider-view ARGS --port 0 until stopped; .host and .port from the line it prints once it listens."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(["/usr/bin/python3", VIEW, *args, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.search(r"at http://([0-9.]+):(\d+)/", line)
        if not m:
            self.proc.kill()
            raise AssertionError("strider-view printed '%s' (stderr: %s)" % (line, self.proc.stderr.read()))
        self.host, self.port = m.group(1), int(m.group(2))

    def Get(self, raw_path, host=None):
        """(status, body) of a GET with the path sent as given (http.client does not normalise it)."""
        c = http.client.HTTPConnection(self.host, self.port, timeout=10)
        c.putrequest("GET", raw_path, skip_accept_encoding=True, skip_host=host is not None)
        if host is not None:
            c.putheader("Host", host)
        c.endheaders()
        r = c.getresponse()
        body = r.read()
        c.close()
        return r.status, body

    def Stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)
        self.proc.stdout.close()
        self.proc.stderr.close()


def ListeningAddresses(port):
    """Local IPv4 addresses with a socket listening on port, from /proc/net/tcp (not from the server's word)."""
    out = []
    with open("/proc/net/tcp") as f:
        for line in f.readlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.split(":")
            if state == "0A" and int(p, 16) == port:
                out.append(socket.inet_ntoa(struct.pack("<I", int(addr, 16))))
    return out


def Run(*args):
    return subprocess.run(["/usr/bin/python3", VIEW, *args], capture_output=True, text=True, timeout=30)


class BindTest(unittest.TestCase):
    def test_default_is_loopback_only(self):
        s = Server(os.path.join(DATA, "run"))
        try:
            self.assertEqual(s.host, "127.0.0.1")
            self.assertEqual(ListeningAddresses(s.port), ["127.0.0.1"])
        finally:
            s.Stop()

    def test_host_flag(self):
        s = Server(os.path.join(DATA, "run"), "--host", "127.0.0.2")
        try:
            self.assertEqual(ListeningAddresses(s.port), ["127.0.0.2"])
            with self.assertRaises(ConnectionRefusedError):
                socket.create_connection(("127.0.0.1", s.port), timeout=5)
            self.assertEqual(s.Get("/api/info")[0], 200)
        finally:
            s.Stop()


class PathTest(unittest.TestCase):
    """A served run dir with a secret file beside it and symlinks pointing out."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="strider-view-test-")
        served = os.path.join(cls.tmp, "served")
        shutil.copytree(os.path.join(DATA, "run"), served)
        with open(os.path.join(cls.tmp, "secret.txt"), "w") as f:
            f.write(SECRET)
        os.symlink(os.path.join(cls.tmp, "secret.txt"), os.path.join(served, "link_to_secret"))
        os.symlink(cls.tmp, os.path.join(served, "link_to_parent"))
        os.symlink("../secret.txt", os.path.join(served, "relative_link"))
        cls.server = Server(served)

    @classmethod
    def tearDownClass(cls):
        cls.server.Stop()
        shutil.rmtree(cls.tmp)

    def test_files_inside_are_served(self):
        status, body = self.server.Get("/files/summary.json")
        self.assertEqual(status, 200)
        self.assertEqual(json.loads(body)["scenario"], "obstacle")
        status, body = self.server.Get("/api/replay")
        self.assertEqual(status, 200)
        self.assertEqual(json.loads(body)["schema"], "strider-replay/1")
        self.assertEqual(self.server.Get("/vendor/three/build/three.module.js")[0], 200)
        self.assertEqual(self.server.Get("/static/viewer.js")[0], 200)

    def test_paths_out_are_refused(self):
        for path in ["/files/../secret.txt", "/files/%2e%2e/secret.txt", "/files/%2E%2E%2Fsecret.txt",
                     "/files/..%2fsecret.txt", "/files//etc/passwd", "/files/%2fetc%2fpasswd",
                     "/files/" + os.path.join(self.tmp, "secret.txt"), "/files/link_to_secret",
                     "/files/relative_link", "/files/link_to_parent/secret.txt",
                     "/api/replay?run=..", "/api/replay?run=%2e%2e", "/api/replay?run=/tmp",
                     "/api/replay?run=link_to_parent", "/static/../run_loader.py", "/static/%2e%2e/strider-view",
                     "/files/a%00b"]:
            status, body = self.server.Get(path)
            self.assertEqual(status, 403, path)
            self.assertNotIn(SECRET.encode(), body, path)
            self.assertIn(b"error", body, path)

    def test_unknown_and_not_served(self):
        for path in ["/nothing", "/api/campaign", "/ws", "/vendor/three/package.json", "/files/no-such-file",
                     "/files/%252e%252e/secret.txt"]:
            status, body = self.server.Get(path)
            self.assertEqual(status, 404, path)
            self.assertNotIn(SECRET.encode(), body, path)

    def test_other_host_names_are_refused(self):  # DNS rebinding: a foreign name resolving to 127.0.0.1
        self.assertEqual(self.server.Get("/api/info", host="localhost:%d" % self.server.port)[0], 200)
        for host in ["evil.example:%d" % self.server.port, "127.0.0.1:1", ""]:
            status, body = self.server.Get("/files/summary.json", host=host)
            self.assertEqual(status, 403, host)
            self.assertIn(b"is not served", body)

    def test_only_get(self):
        c = http.client.HTTPConnection(self.server.host, self.server.port, timeout=10)
        c.request("POST", "/api/info", body=b"x")
        self.assertEqual(c.getresponse().status, 405)
        c.close()


class BadInputTest(unittest.TestCase):
    def test_neither_run_nor_campaign(self):
        with tempfile.TemporaryDirectory() as d:
            r = Run(d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("is neither a run directory", r.stderr)

    def test_bad_flags(self):
        cases = [(["/no/such/dir"], "is not a directory"), ([], "give one of DIR, --live-replay RUN_DIR or --live"),
                 (["--live"], "--live needs --key-file FILE"),
                 (["--live", "--key-file", "/no/such.key"], "--key-file /no/such.key: no such file"),
                 ([DATA, "--port", "70000"], "--port must be an integer in [0, 65535]"),
                 ([DATA, "--rate-hz", "0"], "--rate-hz must be in (0, 1000]"),
                 ([DATA, "--frobnicate"], "unknown option '--frobnicate'"),
                 (["--live-replay", os.path.join(DATA, "campaign")], "is a campaign"),
                 ([os.path.join(DATA, "run"), "--host", "no.such.host.invalid"], "cannot listen")]
        for args, message in cases:
            r = Run(*args)
            self.assertEqual(r.returncode, 2, args)
            self.assertIn(message, r.stderr, args)
            self.assertEqual(r.stdout, "", args)

    def test_campaign_directory(self):
        s = Server(os.path.join(DATA, "campaign"))
        try:
            info = json.loads(s.Get("/api/info")[1])
            self.assertEqual(info["kind"], "campaign")
            c = json.loads(s.Get("/api/campaign")[1])
            self.assertEqual([r["index"] for r in c["runs"]], [1, 0])
            status, body = s.Get("/api/replay?run=runs/1")
            self.assertEqual(status, 200)
            self.assertTrue(json.loads(body)["summary"]["fell"])
            self.assertEqual(s.Get("/api/replay?run=runs")[0], 404)
        finally:
            s.Stop()


def WsConnect(server, key="dGhlIHNhbXBsZSBub25jZQ=="):
    sock = socket.create_connection((server.host, server.port), timeout=10)
    sock.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                  "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (server.port, key)).encode())
    f = sock.makefile("rb")
    head = b""
    while not head.endswith(b"\r\n\r\n"):
        head += f.read(1)
    return sock, f, head.decode()


def WsRead(f):
    """(opcode, payload) of one unmasked server frame, decoded here independently of tools/viewer/websocket.py."""
    b0, b1 = f.read(2)
    n = b1 & 0x7F
    if n == 126:
        n = struct.unpack("!H", f.read(2))[0]
    elif n == 127:
        n = struct.unpack("!Q", f.read(8))[0]
    assert not b1 & 0x80, "server frames are not masked"
    return b0 & 0x0F, f.read(n)


class LiveTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server("--live-replay", os.path.join(DATA, "run"))

    @classmethod
    def tearDownClass(cls):
        cls.server.Stop()

    def test_handshake_header_and_numbered_frames(self):
        sock, f, head = WsConnect(self.server)
        try:
            self.assertTrue(head.startswith("HTTP/1.1 101"), head)
            # RFC 6455 section 1.3: this key gives this accept value.
            self.assertIn("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=", head)
            op, payload = WsRead(f)
            self.assertEqual(op, 1)
            header = json.loads(payload)
            self.assertEqual(header["type"], "header")
            self.assertEqual(header["header"]["schema"], "strider-replay/1")
            self.assertEqual(header["header"]["footsteps"]["actual"], [])  # not known ahead on a live link
            frames, t_wall0 = [], time.monotonic()
            while len(frames) < 40:
                op, payload = WsRead(f)
                m = json.loads(payload)
                self.assertEqual(m["type"], "frame")
                frames.append(m)
            wall = time.monotonic() - t_wall0
            seqs = [m["seq"] for m in frames]
            self.assertEqual(seqs, list(range(seqs[0], seqs[0] + 40)))
            ts = [m["frame"]["t"] for m in frames]
            # 50 frames/s at real time: 39 intervals of 20 ms of log time each (or a loop back to the start).
            self.assertTrue(all(abs(b - a - 0.02) < 1e-6 or b < a for a, b in zip(ts, ts[1:])), ts)
            self.assertGreater(wall, 0.5, "40 frames at 50/s came in %.2f s: not paced" % wall)
            for key in ("base", "feet", "com", "com_ref", "fz", "obstacles", "mpc", "planner"):
                self.assertIn(key, frames[0]["frame"])
        finally:
            sock.close()

    def test_bad_handshake_and_unmasked_frames(self):
        sock = socket.create_connection((self.server.host, self.server.port), timeout=10)
        sock.sendall(b"GET /ws HTTP/1.1\r\nHost: localhost:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                     b"Sec-WebSocket-Key: short\r\nSec-WebSocket-Version: 13\r\n\r\n" % self.server.port)
        self.assertIn(b"400", sock.recv(200))
        sock.close()
        sock, f, head = WsConnect(self.server, base64.b64encode(b"0123456789abcdef").decode())
        try:
            self.assertTrue(head.startswith("HTTP/1.1 101"))
            sock.sendall(b"\x81\x05hello")  # unmasked text frame: a protocol error, the server closes the link
            deadline = time.monotonic() + 10
            closed = False
            while time.monotonic() < deadline:
                try:
                    op, payload = WsRead(f)
                except (ValueError, OSError):  # end of stream
                    closed = True
                    break
                if op == 8:
                    closed = True
                    break
            self.assertTrue(closed, "the server kept the link open after an unmasked client frame")
        finally:
            sock.close()


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
