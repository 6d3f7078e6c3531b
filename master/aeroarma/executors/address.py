"""The --scheduler address: parsed before anything connects, then probed within a bounded time.

dask.distributed's client, given an address, waits without a bound for the greeting of whatever
accepts the connection (a silent server or a web server hangs it) and sizes its first read from the
first 8 bytes it receives (a server that is not Dask makes it allocate exabytes). So the address is
parsed here first (scheme, host, port), and a plain socket asks it, within the connect timeout,
whether it speaks Dask's protocol, before dask.distributed is handed the address
(docs/decisions.md, "Dask addresses and worker counts").

What the probe relies on: a Dask scheduler, on accepting a connection, sends its handshake at once,
before it reads anything: one length-prefixed message (8 bytes of length, then a prelude of frame
count and frame lengths, then the frames) whose frame is a msgpack map of its compression, Python
version and pickle protocol, some 60 bytes in all.
"""

from __future__ import annotations

import ipaddress
import pickle
import re
import socket
import struct
import sys
import threading
import time
from typing import NamedTuple

from ..errors import ExecutorError

__all__ = ["SchedulerAddress", "parse_scheduler_address", "probe_scheduler"]

SCHEMES = ("tcp", "tls")
SCHEDULER_PORT, DASHBOARD_PORT = 8786, 8787  # Dask's defaults, named in the messages
EXAMPLE = f"tcp://HOST:PORT, e.g. tcp://10.0.0.5:{SCHEDULER_PORT}"
GREETING_LIMIT = 64 * 1024  # bytes: a scheduler's greeting is about 60; more is not a greeting
FRAMES_LIMIT = 16  # frames in a greeting (Dask sends 1)
HANDSHAKE_KEYS = {"compression", "python", "pickle-protocol"}
_HOSTNAME = re.compile(r"(?!-)[A-Za-z0-9_-]{1,63}(?<!-)")


class SchedulerAddress(NamedTuple):
    """A parsed --scheduler address: scheme ("tcp" or "tls"), host (a name or an IP) and port."""

    scheme: str
    host: str
    port: int

    @property
    def url(self) -> str:
        """The address as Dask takes it (an IPv6 host in brackets)."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{self.scheme}://{host}:{self.port}"

    @property
    def where(self) -> str:
        return f"{self.host} port {self.port}"


def parse_scheduler_address(text: str) -> SchedulerAddress:
    """The scheme, host and port of a --scheduler address, or a clear error.

    An address without a scheme is tcp://, as Dask takes it.

    Parameters
    ----------
    text : str
        The address as given (surrounding spaces ignored).

    Returns
    -------
    SchedulerAddress

    Raises
    ------
    ExecutorError
        Naming the address and what is wrong with it: empty, a scheme other than tcp:// or tls://,
        a path, no host, no port, a port outside 1-65535, a host that is not a name or an IP.
    """
    stripped = text.strip()

    def refuse(what: str) -> ExecutorError:
        return ExecutorError(f"--scheduler {text!r}: {what}; give {EXAMPLE}")

    if not stripped:
        raise refuse("an empty address")
    scheme, found, rest = stripped.partition("://")
    if not found:
        scheme, rest = "tcp", stripped
    scheme = scheme.lower()
    if scheme not in SCHEMES:
        raise refuse(_wrong_scheme(scheme))
    if "/" in rest or "?" in rest or "#" in rest:
        raise refuse("a scheduler's address has no path")
    host, port = _split_host_port(rest, refuse)
    return SchedulerAddress(scheme, host, _port(port, refuse))


def _wrong_scheme(scheme: str) -> str:
    if scheme in ("http", "https"):
        # the likeliest mix-up: the dashboard's web address instead of the scheduler's
        return (f"{scheme}:// is a web address (a Dask dashboard's, port {DASHBOARD_PORT} by default), not a "
                f"scheduler's (tcp://, port {SCHEDULER_PORT} by default)")
    return f"the scheme {scheme + '://'!r} is not one aeroarma connects to (tcp:// or tls://)"


def _split_host_port(rest: str, refuse) -> tuple[str, str]:
    """HOST:PORT or [IPv6]:PORT, the host checked to be a name or an IP."""
    if rest.startswith("["):
        host, bracket, port = rest[1:].partition("]")
        if not bracket or not port.startswith(":"):
            raise refuse("an IPv6 host in brackets needs :PORT after them, e.g. tcp://[::1]:8786")
        port = port[1:]
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise refuse(f"{host!r} in brackets is not an IPv6 address") from None
        return host, port
    host, colon, port = rest.rpartition(":")
    if not colon:
        raise refuse(f"no port (a scheduler listens on port {SCHEDULER_PORT} by default)")
    if not host:
        raise refuse("no host")
    if ":" in host:
        raise refuse("an IPv6 host goes in brackets, e.g. tcp://[::1]:8786")
    if not _is_host(host):
        raise refuse(f"{host!r} is neither a host name nor an IP address")
    return host, port


def _is_host(host: str) -> bool:
    try:
        ipaddress.IPv4Address(host)
        return True
    except ValueError:
        pass
    labels = host[:-1].split(".") if host.endswith(".") else host.split(".")
    return len(host) <= 253 and all(_HOSTNAME.fullmatch(label) for label in labels)


def _port(text: str, refuse) -> int:
    if not text.isascii() or not text.isdigit():
        raise refuse(f"the port {text!r} is not a whole number" if text else "no port after the colon")
    port = int(text)
    if not 1 <= port <= 65535:
        raise refuse(f"the port {port} is outside 1-65535")
    return port


# the probe ----------------------------------------------------------------------------------------

def probe_scheduler(address: SchedulerAddress, timeout: float, ssl_context=None) -> None:
    """Return once a Dask scheduler has greeted at the address, within `timeout` seconds in all.

    Connects with a plain socket (TLS on it for tls://), sends a Dask client's greeting followed by
    an empty line (so that a web server answers it, as it does not answer a silent client) and reads
    what comes back: at most GREETING_LIMIT bytes, each read bounded by the time left.

    Parameters
    ----------
    address : SchedulerAddress
        The parsed address.
    timeout : float
        The time the whole probe may take [s].
    ssl_context : ssl.SSLContext, optional
        The TLS context of a tls:// address (Dask's configured certificates).

    Raises
    ------
    ExecutorError
        Naming the address: the host unknown, nothing listening, no answer to the connection, a
        server that accepted and said nothing, one that answered but is not a Dask scheduler.
    """
    deadline = time.monotonic() + timeout
    sock = _connect(address, deadline, timeout)
    try:
        if ssl_context is not None:
            sock = _tls(sock, address, ssl_context, deadline, timeout)
        _send(sock, _greeting() + b"\r\n\r\n", address, deadline, timeout)
        _check_greeting(_read_greeting(sock, address, deadline, timeout), address)
    finally:
        sock.close()


def _left(deadline: float) -> float:
    return max(deadline - time.monotonic(), 1e-3)


def _silent(address: SchedulerAddress, timeout: float, what: str = "answer") -> ExecutorError:
    return ExecutorError(f"--scheduler {address.url}: {address.where} accepted the connection but did not {what} "
                         f"within {timeout:g} s (a Dask scheduler greets at once)")


def _closed(address: SchedulerAddress, what: str) -> ExecutorError:
    """A server that ended the connection unasked: a TLS scheduler does so to a plain greeting."""
    hint = "; a TLS scheduler's address starts with tls://" if address.scheme == "tcp" else ""
    return _not_dask(address, what + hint)


def _not_dask(address: SchedulerAddress, what: str) -> ExecutorError:
    return ExecutorError(f"--scheduler {address.url}: {address.where} answered but is not a Dask scheduler ({what})")


def _connect(address: SchedulerAddress, deadline: float, timeout: float) -> socket.socket:
    """A socket connected to the address: the host resolved and each of its addresses tried in the time left."""
    failure = None
    for family, kind, proto, _, sockaddr in _resolve(address, deadline, timeout):
        sock = socket.socket(family, kind, proto)
        sock.settimeout(_left(deadline))
        try:
            sock.connect(sockaddr)
            return sock
        except OSError as error:
            sock.close()
            failure = error
            if time.monotonic() >= deadline:
                break
    if isinstance(failure, ConnectionRefusedError):
        raise ExecutorError(f"--scheduler {address.url}: nothing listens on {address.where} (connection refused)")
    if isinstance(failure, TimeoutError):
        raise ExecutorError(f"--scheduler {address.url}: no Dask scheduler answered within {timeout:g} s "
                            f"(the connection to {address.where} was not accepted: is the host up and the port open?)")
    raise ExecutorError(f"--scheduler {address.url}: no Dask scheduler answered within {timeout:g} s "
                        f"(connecting to {address.where}: {failure or 'the host has no address'})")


def _resolve(address: SchedulerAddress, deadline: float, timeout: float) -> list:
    """getaddrinfo of the host, in a thread: the system's resolver has no timeout of its own."""
    found: list = []

    def lookup():
        try:
            found.append(socket.getaddrinfo(address.host, address.port, type=socket.SOCK_STREAM))
        except OSError as error:
            found.append(error)

    thread = threading.Thread(target=lookup, name="aeroarma-resolve", daemon=True)
    thread.start()
    thread.join(_left(deadline))
    if not found:
        raise ExecutorError(f"--scheduler {address.url}: the host {address.host!r} was not resolved within "
                            f"{timeout:g} s")
    if isinstance(found[0], OSError):
        raise ExecutorError(f"--scheduler {address.url}: the host {address.host!r} is not known ({found[0]})")
    return found[0]


def _tls(sock: socket.socket, address: SchedulerAddress, context, deadline: float, timeout: float):
    """The socket wrapped in TLS, its handshake within the time left."""
    sock.settimeout(_left(deadline))
    try:
        return context.wrap_socket(sock, server_hostname=address.host)
    except TimeoutError:
        sock.close()
        raise _silent(address, timeout, "answer the TLS handshake") from None
    except OSError as error:  # ssl.SSLError among them: not TLS, or a certificate refused
        sock.close()
        raise ExecutorError(f"--scheduler {address.url}: the TLS handshake with {address.where} failed "
                            f"({error})") from None


def _greeting() -> bytes:
    """A Dask client's handshake message: what a scheduler reads first (its own is the same shape)."""
    import msgpack  # a dependency of dask.distributed, which is installed when this runs
    frame = msgpack.packb({"compression": None, "python": tuple(sys.version_info[:3]),
                           "pickle-protocol": pickle.HIGHEST_PROTOCOL})
    body = struct.pack("<QQ", 1, len(frame)) + frame
    return struct.pack("<Q", len(body)) + body


def _send(sock, data: bytes, address: SchedulerAddress, deadline: float, timeout: float) -> None:
    sock.settimeout(_left(deadline))
    try:
        sock.sendall(data)
    except TimeoutError:
        raise _silent(address, timeout, "read what was sent") from None
    except OSError:
        pass  # a server that closed at once: what it sent before, if anything, is read next


def _read(sock, count: int, address: SchedulerAddress, deadline: float, timeout: float, got: bytes = b"") -> bytes:
    """Exactly `count` bytes more than `got`, within the time left; fewer if the server closes."""
    while len(got) < count:
        sock.settimeout(_left(deadline))
        try:
            chunk = sock.recv(min(count - len(got), 65536))
        except TimeoutError:
            if got:
                raise _not_dask(address, f"it sent {len(got)} bytes, then nothing for {timeout:g} s: "
                                         f"{got[:16]!r}") from None
            raise _silent(address, timeout) from None
        except OSError as error:  # reset by the peer
            if got:
                return got
            raise _closed(address, f"it closed the connection without a word ({error})") from None
        if not chunk:
            return got
        got += chunk
    return got


def _read_greeting(sock, address: SchedulerAddress, deadline: float, timeout: float) -> bytes:
    """The first message the server sends, its length checked before it is read."""
    head = _read(sock, 8, address, deadline, timeout)
    if _is_web(head):
        raise _not_dask(address, f"it answered as a web server does: a Dask dashboard's port is "
                                 f"{DASHBOARD_PORT} by default, a scheduler's {SCHEDULER_PORT}")
    if len(head) < 8:
        raise _closed(address, f"it closed the connection after {len(head)} bytes: {head!r}" if head else
                      "it closed the connection without a word")
    (length,) = struct.unpack("<Q", head)
    if not 16 <= length <= GREETING_LIMIT:
        raise _not_dask(address, f"its first bytes {head!r} are no Dask message's length")
    body = _read(sock, length, address, deadline, timeout)
    if len(body) < length:
        raise _not_dask(address, f"it closed the connection inside its first message ({len(body)} of {length} bytes)")
    return body


def _is_web(head: bytes) -> bool:
    """An HTTP status line, or an HTML page without one (an HTTP/0.9 reply: what a web server
    sends back to a request line without a version, as a Dask greeting reads to it)."""
    return head.startswith(b"HTTP/") or head.lstrip().lower().startswith((b"<!doc", b"<html", b"<?xml"))


def _check_greeting(body: bytes, address: SchedulerAddress) -> None:
    """The frames of a greeting: their count and lengths add up, and one is Dask's handshake map."""
    import msgpack
    (count,) = struct.unpack_from("<Q", body)
    if not 1 <= count <= FRAMES_LIMIT or len(body) < 8 * (1 + count):
        raise _not_dask(address, f"its first message has no Dask frames: {body[:16]!r}")
    lengths = struct.unpack_from(f"<{count}Q", body, 8)
    start = 8 * (1 + count)
    if start + sum(lengths) != len(body):
        raise _not_dask(address, f"its first message's frames do not add up: {body[:16]!r}")
    for length in lengths:
        try:
            content = msgpack.unpackb(body[start:start + length], raw=False)
        except Exception:  # whatever the decoder makes of bytes that are not msgpack
            content = None
        if isinstance(content, dict) and HANDSHAKE_KEYS & set(map(str, content)):
            return
        start += length
    raise _not_dask(address, f"its first message is not Dask's handshake: {body[:24]!r}")
