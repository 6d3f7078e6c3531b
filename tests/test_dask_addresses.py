"""Dask addresses and worker counts (issue 35, item 3): a --scheduler address parsed before anything
connects; whatever answers at it (nothing, a silent server, a web server, random bytes, a server
that greets as Dask and then says nothing) a clear one-line error within 10 s and no traceback; a
real scheduler, plain and over TLS, still connected to; --workers bounded by the machine's cores,
memory and process limit, with the numbers, before anything starts.

Every server here listens on 127.0.0.1 only, in a thread of the test process."""

from __future__ import annotations

import http.server
import os
import random
import re
import resource
import shutil
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from aeroarma.errors import ExecutorError
from aeroarma.executors import make_executor
from aeroarma.executors.address import parse_scheduler_address, probe_scheduler
from aeroarma.executors.limits import Capacity, check_worker_count, exempt_from_task_limit, machine_capacity

distributed = pytest.importorskip("distributed", reason="the dask extra is part of the test install (Makefile)")

ROOT = Path(__file__).parents[1]
AEROARMA = ROOT / ".venv" / "bin" / "aeroarma"
BOUND = 10.0  # s: every address answered within this, in all


# servers on 127.0.0.1 ------------------------------------------------------------------------------

class Server:
    """A TCP listener on 127.0.0.1 whose `reply(connection)` runs for each connection, in a thread."""

    def __init__(self, reply):
        self.socket = socket.create_server(("127.0.0.1", 0))
        self.reply, self.connections = reply, []
        self.url = f"tcp://127.0.0.1:{self.socket.getsockname()[1]}"
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                connection, _ = self.socket.accept()
            except OSError:  # closed
                return
            self.connections.append(connection)  # kept open: silent servers stay silent, not closed
            threading.Thread(target=self._answer, args=(connection,), daemon=True).start()

    def _answer(self, connection):
        try:
            self.reply(connection)
        except OSError:
            pass

    def close(self):
        self.socket.close()
        for connection in self.connections:
            connection.close()


def _greeting() -> bytes:
    """A scheduler's handshake as Dask frames it: 8 bytes of length, frame count and lengths, msgpack."""
    import msgpack
    frame = msgpack.packb({"compression": None, "python": (3, 11, 7), "pickle-protocol": 5})
    body = struct.pack("<QQ", 1, len(frame)) + frame
    return struct.pack("<Q", len(body)) + body


def _close_at_once(connection):
    connection.close()


def _random_bytes(connection):
    connection.sendall(random.Random(35).randbytes(4096))


def _a_length_then_garbage(connection):
    connection.sendall(struct.pack("<Q", 40) + random.Random(35).randbytes(40))


REPLIES = {  # what the server does, and what the error says
    "silent": (lambda connection: None, "accepted the connection but did not answer within 5 s"),
    "closes at once": (_close_at_once, "answered but is not a Dask scheduler (it closed the connection"),
    "random bytes": (_random_bytes, "answered but is not a Dask scheduler (its first bytes"),
    "a length, then garbage": (_a_length_then_garbage, "answered but is not a Dask scheduler (its first message"),
    "greets, then silent": (lambda connection: connection.sendall(_greeting()),
                            "greeted as a Dask scheduler but did not register this client within 5 s"),
}


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # the test's output is the error's, not the server's log
        pass


@pytest.fixture
def web_server():
    """A tiny HTTP server on 127.0.0.1 (what a Dask dashboard's port is)."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _QuietHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"tcp://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.fixture(params=sorted(REPLIES))
def bad_server(request):
    """Each of the servers that are not Dask schedulers, with the error it must give."""
    reply, message = REPLIES[request.param]
    server = Server(reply)
    yield server.url, message
    server.close()


@pytest.fixture(scope="module")
def scheduler():
    """A real scheduler (no workers), on TCP."""
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp", dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


def _refused_in_time(address: str, match: str):
    start = time.monotonic()
    with pytest.raises(ExecutorError, match=re.escape(match)) as refused:
        make_executor(scheduler=address)
    elapsed = time.monotonic() - start
    assert elapsed < BOUND, f"{address}: {elapsed:.1f} s"
    assert "\n" not in str(refused.value)
    return elapsed, str(refused.value)


def _cli(*args, **kwargs):
    """aeroarma's command line, timed: (exit code, stderr, seconds)."""
    start = time.monotonic()
    result = subprocess.run([str(AEROARMA), *args], capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, OMP_NUM_THREADS="1"), **kwargs)
    return result.returncode, result.stderr, time.monotonic() - start


# s: a command's whole run; its own start (imports: 1.5-3 s on this machine) comes on top of BOUND
COMMAND_BOUND = 2 * BOUND


def _one_clear_line(stderr: str, fragment: str):
    assert "Traceback" not in stderr, stderr
    assert len(stderr.splitlines()) == 1, stderr
    assert stderr.startswith("aeroarma: error: ") and fragment in stderr, stderr


# what answers at the address -----------------------------------------------------------------------

@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")  # a Client.__del__'s traceback
def test_a_server_that_is_not_dask_is_a_clear_error_within_seconds(bad_server):
    address, message = bad_server
    elapsed, _ = _refused_in_time(address, message)
    if "within 5 s" in message:  # the timeout is the one stated, not a guess of when to stop
        assert elapsed >= 4.9


def test_a_web_server_is_named_as_one(web_server):
    _, text = _refused_in_time(web_server, "answered but is not a Dask scheduler (it answered as a web server")
    assert "a Dask dashboard's port is 8787 by default, a scheduler's 8786" in text


def test_nothing_listening_is_named_at_once():
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]  # a port that was free a moment ago and is closed now
    elapsed, _ = _refused_in_time(f"tcp://127.0.0.1:{port}", f"nothing listens on 127.0.0.1 port {port} "
                                                            "(connection refused)")
    assert elapsed < 2


def test_an_unknown_host_is_named():
    _refused_in_time("tcp://no-such-host.invalid:8786", "the host 'no-such-host.invalid' is not known")


@pytest.mark.parametrize("reply", sorted(set(REPLIES) - {"closes at once", "a length, then garbage"}))
def test_the_command_line_prints_one_line_and_exits_2(reply, tmp_path):
    """The servers that used to hang the run, make it allocate or leave Dask's teardown traceback."""
    server = Server(REPLIES[reply][0])
    try:
        code, stderr, elapsed = _cli("flutter", str(ROOT / "models/typical_section"), "--out", str(tmp_path / "out"),
                                     "--scheduler", server.url)
    finally:
        server.close()
    assert code == 2 and elapsed < COMMAND_BOUND, stderr
    _one_clear_line(stderr, REPLIES[reply][1])
    assert not (tmp_path / "out").exists()


def test_the_command_line_names_a_web_server(web_server, tmp_path):
    code, stderr, elapsed = _cli("flutter", str(ROOT / "models/typical_section"), "--out", str(tmp_path / "out"),
                           "--scheduler", web_server)
    assert code == 2 and elapsed < COMMAND_BOUND
    _one_clear_line(stderr, "answered but is not a Dask scheduler (it answered as a web server")


def test_a_real_scheduler_passes_the_probe_and_is_connected_to(scheduler):
    start = time.monotonic()
    probe_scheduler(parse_scheduler_address(scheduler), 5.0)
    assert time.monotonic() - start < 1
    executor = make_executor(scheduler=scheduler)
    try:
        assert executor.address == scheduler
        assert executor.client.scheduler_info()["address"] == scheduler
    finally:
        executor.close()


# malformed addresses -------------------------------------------------------------------------------

@pytest.mark.parametrize("address, what", [
    ("garbage", "no port"),
    ("", "an empty address"),
    ("   ", "an empty address"),
    ("http://127.0.0.1:1", "http:// is a web address (a Dask dashboard's, port 8787 by default)"),
    ("https://dask.example.org:8787", "https:// is a web address"),
    ("ucx://127.0.0.1:8786", "the scheme 'ucx://' is not one aeroarma connects to (tcp:// or tls://)"),
    ("tcp://127.0.0.1", "no port (a scheduler listens on port 8786 by default)"),
    ("tcp://127.0.0.1:", "no port after the colon"),
    ("tcp://:8786", "no host"),
    ("tcp://127.0.0.1:port", "the port 'port' is not a whole number"),
    ("tcp://127.0.0.1:0", "the port 0 is outside 1-65535"),
    ("tcp://127.0.0.1:65536", "the port 65536 is outside 1-65535"),
    ("tcp://127.0.0.1:-1", "the port '-1' is not a whole number"),
    ("tcp://127.0.0.1:8786/status", "a scheduler's address has no path"),
    ("tcp://::1:8786", "an IPv6 host goes in brackets"),
    ("tcp://[::g]:8786", "'::g' in brackets is not an IPv6 address"),
    ("tcp://[::1]8786", "an IPv6 host in brackets needs :PORT after them"),
    ("tcp://bad host:8786", "'bad host' is neither a host name nor an IP address"),
    ("tcp://-dash.example:8786", "is neither a host name nor an IP address"),
])
def test_a_malformed_address_is_refused_at_once_naming_it(address, what):
    start = time.monotonic()
    with pytest.raises(ExecutorError) as refused:
        make_executor(scheduler=address)
    assert time.monotonic() - start < 0.5
    text = str(refused.value)
    assert text.startswith(f"--scheduler {address!r}: ") and what in text, text
    assert text.endswith("; give tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786")


@pytest.mark.parametrize("address, parsed", [
    ("tcp://10.0.0.5:8786", ("tcp", "10.0.0.5", 8786)),
    ("10.0.0.5:8786", ("tcp", "10.0.0.5", 8786)),  # Dask's default scheme
    (" TCP://scheduler.example.org:1 ", ("tcp", "scheduler.example.org", 1)),
    ("tls://node_7:65535", ("tls", "node_7", 65535)),
    ("tcp://[::1]:8786", ("tcp", "::1", 8786)),
])
def test_a_well_formed_address_is_parsed(address, parsed):
    assert tuple(parse_scheduler_address(address)) == parsed


def test_the_command_line_refuses_garbage_with_one_line_and_exit_2(tmp_path):
    code, stderr, elapsed = _cli("flutter", str(ROOT / "models/typical_section"), "--out", str(tmp_path / "out"),
                                 "--scheduler", "garbage")
    assert code == 2 and elapsed < COMMAND_BOUND
    _one_clear_line(stderr, "--scheduler 'garbage': no port")
    assert not (tmp_path / "out").exists()


# TLS ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def certificate(tmp_path_factory):
    """A self-signed certificate for 127.0.0.1 (the cluster's own CA, as Dask's TLS expects)."""
    if shutil.which("openssl") is None:
        pytest.skip("openssl makes the test's certificate")
    folder = tmp_path_factory.mktemp("tls")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=localhost",
                    "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", str(folder / "key.pem"),
                    "-out", str(folder / "cert.pem")], check=True, capture_output=True)
    return str(folder / "cert.pem"), str(folder / "key.pem")


def test_a_tls_scheduler_is_connected_to_with_the_configured_certificates(certificate):
    import dask
    cert, key = certificate
    security = distributed.Security(tls_ca_file=cert, tls_scheduler_cert=cert, tls_scheduler_key=key,
                                    tls_client_cert=cert, tls_client_key=key, require_encryption=True)
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tls", security=security,
                                  dashboard_address=":0") as cluster:
        address = cluster.scheduler_address
        _refused_in_time(address, f"--scheduler {address}: a tls:// scheduler needs this client's certificates")
        _refused_in_time(address.replace("tls://", "tcp://"), "a TLS scheduler's address starts with tls://")
        with dask.config.set({"distributed.comm.tls.ca-file": cert, "distributed.comm.tls.client.cert": cert,
                              "distributed.comm.tls.client.key": key}):
            executor = make_executor(scheduler=address)
            executor.close()
            silent = Server(REPLIES["silent"][0])
            try:
                _refused_in_time(silent.url.replace("tcp://", "tls://"),
                                 "accepted the connection but did not answer the TLS handshake within 5 s")
            finally:
                silent.close()


# worker counts -------------------------------------------------------------------------------------

MACHINE = Capacity(cores=2, memory=24 * 10**9, task_limit=60, tasks=20)


@pytest.mark.parametrize("workers, threads, capacity, message", [
    (9, 1, MACHINE._replace(task_limit=None), "--workers 9: more workers than this machine holds: at most 8 by its 2 cores (4 worker "
                    "threads a core); give --workers 8 or fewer"),
    (3, 3, MACHINE, "--workers 3 --threads-per-worker 3: more workers than this machine holds: at most 2 by its 2 "
                    "cores (4 worker threads a core, 3 threads a worker); give --workers 2 or fewer"),
    (8, 1, MACHINE, "--workers 8: more workers than this machine holds: at most 7 by the process limit (ulimit -u "
                    "60, 20 threads already running as this user, 4 threads a worker and 10 for the cluster); "
                    "give --workers 7 or fewer"),
    (6, 1, Capacity(64, 10**9, None, None), "at most 5 by its memory (1.0 GB available, about 200 MB a worker); "
                                            "give --workers 5 or fewer"),
    (1, 9, MACHINE, "at most 0 by its 2 cores (4 worker threads a core, 9 threads a worker); give fewer "
                    "--threads-per-worker"),
    (1, 1, Capacity(2, 10**8, None, None), "at most 0 by its memory (0.1 GB available, about 200 MB a worker); "
                                           "run without --workers"),
])
def test_a_worker_count_over_the_machine_s_bounds_is_refused_with_the_numbers(workers, threads, capacity, message):
    with pytest.raises(ExecutorError, match=re.escape(message)):
        check_worker_count(workers, threads, capacity)


def test_a_worker_count_within_the_bounds_passes():
    check_worker_count(8, 1, MACHINE._replace(task_limit=None))
    check_worker_count(7, 1, MACHINE)
    check_worker_count(2, 4, MACHINE)


def test_the_machine_s_capacity_is_read():
    capacity = machine_capacity()
    assert capacity.cores >= 1
    if sys.platform == "linux":
        assert capacity.memory > 0 and capacity.tasks >= 1  # this process's threads at least


def test_a_thousand_workers_are_refused_before_anything_starts():
    start = time.monotonic()
    with pytest.raises(ExecutorError, match=r"^--workers 1000: more workers than this machine holds: at most \d+ by "
                                            r"its \d+ cores"):
        make_executor(workers=1000)
    assert time.monotonic() - start < 1


def test_the_command_line_refuses_a_thousand_workers_with_one_line_and_exit_2(tmp_path):
    code, stderr, elapsed = _cli("flutter", str(ROOT / "models/typical_section"), "--out", str(tmp_path / "out"),
                                 "--workers", "1000")
    assert code == 2 and elapsed < COMMAND_BOUND, stderr
    _one_clear_line(stderr, "--workers 1000: more workers than this machine holds: at most ")
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(sys.platform != "linux", reason="the threads of the user's processes are read from /proc")
def test_the_process_limit_is_read_where_linux_holds_this_user_to_it():
    soft, hard = resource.getrlimit(resource.RLIMIT_NPROC)
    lowered = machine_capacity().tasks + 1000  # well above what runs: nothing here is refused a thread
    if hard != resource.RLIM_INFINITY:
        lowered = min(lowered, hard)
    resource.setrlimit(resource.RLIMIT_NPROC, (lowered, hard))
    try:
        capacity = machine_capacity()
    finally:
        resource.setrlimit(resource.RLIMIT_NPROC, (soft, hard))
    assert capacity.task_limit == (None if exempt_from_task_limit() else lowered)


@pytest.mark.skipif(sys.platform != "linux", reason="the threads of the user's processes are read from /proc")
@pytest.mark.skipif(exempt_from_task_limit(), reason="Linux does not hold root to RLIMIT_NPROC")
def test_the_command_line_refuses_workers_over_the_process_limit(tmp_path):
    """Under a process limit a few tasks above what the user runs, --workers 8 is refused with the
    limit's numbers (it used to start, fail and print hundreds of tracebacks)."""
    soft = machine_capacity().tasks + 5
    hard = resource.getrlimit(resource.RLIMIT_NPROC)[1]
    if hard != resource.RLIM_INFINITY and hard < soft:
        pytest.skip(f"the hard process limit {hard} is below what the test sets")

    def limit():
        resource.setrlimit(resource.RLIMIT_NPROC, (soft, hard))
    code, stderr, _ = _cli("flutter", str(ROOT / "models/typical_section"), "--out", str(tmp_path / "out"),
                           "--workers", "8", preexec_fn=limit)
    assert code == 2, stderr
    _one_clear_line(stderr, "--workers 8: more workers than this machine holds: ")
    assert "by the process limit (ulimit -u " in stderr
    assert not (tmp_path / "out").exists()
