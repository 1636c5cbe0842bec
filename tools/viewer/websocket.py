# SPDX-License-Identifier: MIT
"""The server side of RFC 6455 WebSockets (the opening handshake and the framing) on Python's standard library.

Everything a client sends is untrusted: frames must be masked (RFC 6455 5.1), carry a known opcode, and stay under
a size limit; anything else is a ProtocolError and the connection is closed."""
import base64
import hashlib
import struct

GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"
OP_CONT, OP_TEXT, OP_BINARY, OP_CLOSE, OP_PING, OP_PONG = 0x0, 0x1, 0x2, 0x8, 0x9, 0xA
KNOWN_OPCODES = {OP_CONT, OP_TEXT, OP_BINARY, OP_CLOSE, OP_PING, OP_PONG}
MAX_CLIENT_PAYLOAD = 4096  # the viewer's clients send only control frames and short text


class ProtocolError(Exception):
    """A client frame or handshake that breaks RFC 6455 or the limits above."""


def AcceptKey(client_key):
    """Sec-WebSocket-Accept for a Sec-WebSocket-Key (RFC 6455 4.2.2)."""
    return base64.b64encode(hashlib.sha1((client_key + GUID).encode("ascii")).digest()).decode("ascii")


def CheckHandshake(headers):
    """The accept key for a valid upgrade request's headers; ProtocolError naming the header that is wrong."""
    if headers.get("Upgrade", "").lower() != "websocket":
        raise ProtocolError("Upgrade: websocket expected")
    if "upgrade" not in [t.strip().lower() for t in headers.get("Connection", "").split(",")]:
        raise ProtocolError("Connection: Upgrade expected")
    if headers.get("Sec-WebSocket-Version", "") != "13":
        raise ProtocolError("Sec-WebSocket-Version: 13 expected")
    key = headers.get("Sec-WebSocket-Key", "")
    try:
        if len(base64.b64decode(key, validate=True)) != 16:
            raise ValueError
    except ValueError:
        raise ProtocolError("Sec-WebSocket-Key must be 16 bytes in base64") from None
    return AcceptKey(key)


def EncodeFrame(opcode, payload):
    """One unmasked, final server frame."""
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x80 | opcode, n)
    elif n < 1 << 16:
        head = struct.pack("!BBH", 0x80 | opcode, 126, n)
    else:
        head = struct.pack("!BBQ", 0x80 | opcode, 127, n)
    return head + payload


def _read_exact(rfile, n):
    data = rfile.read(n)
    if data is None or len(data) != n:
        raise EOFError("connection closed")
    return data


def ReadFrame(rfile, max_payload=MAX_CLIENT_PAYLOAD):
    """(opcode, payload) of the next client frame; ProtocolError on an unmasked, oversized or unknown frame."""
    b0, b1 = _read_exact(rfile, 2)
    opcode, masked, n = b0 & 0x0F, b1 & 0x80, b1 & 0x7F
    if b0 & 0x70:
        raise ProtocolError("reserved bits set (no extension was negotiated)")
    if opcode not in KNOWN_OPCODES:
        raise ProtocolError("unknown opcode 0x%x" % opcode)
    if not masked:
        raise ProtocolError("client frames must be masked")
    if n == 126:
        n = struct.unpack("!H", _read_exact(rfile, 2))[0]
    elif n == 127:
        n = struct.unpack("!Q", _read_exact(rfile, 8))[0]
    if opcode >= OP_CLOSE and (n > 125 or not b0 & 0x80):
        raise ProtocolError("control frames must be final and at most 125 bytes")
    if n > max_payload:
        raise ProtocolError("frame of %d bytes is over the %d-byte limit" % (n, max_payload))
    mask = _read_exact(rfile, 4)
    data = _read_exact(rfile, n)
    return opcode, bytes(c ^ mask[i % 4] for i, c in enumerate(data))
