"""The hostile-input campaign: bad case files, bad command lines, damaged FMUs, bad Dask addresses,
kill sequences, a full disk and signals, each run as a user would run it, and counted.

Every trial is a subprocess of `python -m aeroarma` (piston cases only: no CFD) with a time limit,
judged by what a user sees:

- clear: it ended (exit 0 where the input is fine, else 1 or 2) with one line on stderr that names
  what the trial expects (the file, the key, the value, the FMU);
- unclear: it ended with a message that names none of that, or more than one line;
- traceback: "Traceback" anywhere in its output (none is allowed without -v);
- crash: it died by a signal nobody sent;
- hang: it ran past its limit (killed);
- lost: a kill sequence or a sweep into its own run left no complete result (flutter.json with a
  finished run.json, in OUT or OUT/previous/);
- parity: `check` passed a case that the run then refused;
- slow check: `check` took more than 5 s;
- start-up: a signal sent before the interpreter reached aeroarma's first instruction (Python's own
  start-up, before any of the package runs: its default SIGINT traceback or SIGTERM death), counted
  apart.

    .venv/bin/python bench/bad_input_campaign.py [--groups case,cli,fmu,dask,kill,disk,signal]
                                                 [--kill-sequences 3] [--seed 0] [--json FILE]

It prints one line a trial that is not clear, then the counts by group and the targets (0 lost,
0 tracebacks, 0 hangs, check within 5 s, every Dask address within 10 s). Takes about 5 minutes.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
DEFAULT = MODELS / "typical_section"
FLAP = MODELS / "typical_section_flap"
CHECK_LIMIT = 5.0  # s: the target of `check` on any input
DASK_LIMIT = 10.0  # s: the target of any --scheduler address
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT / "master")}


@dataclass
class Outcome:
    group: str
    name: str
    verdict: str
    seconds: float
    code: int | None
    said: str = ""

    def line(self) -> str:
        return f"  {self.verdict:<9} {self.group:<6} {self.name:<44} {self.seconds:6.1f} s  exit {self.code}: {self.said[:160]}"


@dataclass
class Campaign:
    outcomes: list[Outcome] = field(default_factory=list)

    def add(self, outcome: Outcome) -> None:
        self.outcomes.append(outcome)
        if outcome.verdict not in ("clear", "start-up"):
            print(outcome.line(), flush=True)


def aeroarma(*args, timeout: float = 120.0, signal_after: tuple[float, int] | None = None):
    """Run the command; return (exit code or None on a hang, stdout, stderr, seconds)."""
    start = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "aeroarma", *map(str, args)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=ENV, start_new_session=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    if signal_after is not None:
        threading.Timer(signal_after[0], lambda: process.poll() is None and process.send_signal(signal_after[1])).start()
    try:
        out, err = process.communicate(timeout=timeout)
        code = process.returncode
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, err = process.communicate()
        code = None
    return code, out, err, time.perf_counter() - start


def judge(code, out: str, err: str, expect: tuple[str, ...], ok_codes=(1, 2), sent: int | None = None) -> str:
    if code is None:
        return "hang"
    if "Traceback" in out or "Traceback" in err:
        return "traceback"
    if code < 0 and -code != sent:
        return "crash"
    if code not in ok_codes:
        return "unclear"
    lines = [line for line in err.strip().splitlines() if line.strip()]
    if code != 0 and len(lines) != 1:
        return "unclear"
    text = (err if code != 0 else out).lower()
    return "clear" if all(token.lower() in text for token in expect) else "unclear"


def trial(campaign: Campaign, group: str, name: str, args, expect=(), ok_codes=(1, 2), timeout=120.0,
          signal_after=None) -> Outcome:
    code, out, err, seconds = aeroarma(*args, timeout=timeout, signal_after=signal_after)
    sent = signal_after[1] if signal_after else None
    verdict = judge(code, out, err, expect, ok_codes, sent)
    outcome = Outcome(group, name, verdict, seconds, code, (err.strip().splitlines() or [""])[-1])
    campaign.add(outcome)
    return outcome


# ---- bad case files ---------------------------------------------------------------------------------

def extending(folder: Path, base: Path, body: str, name: str) -> Path:
    case = folder / name
    case.mkdir(parents=True)
    (case / "case.toml").write_text(f'[case]\nextends = "{base}"\n\n{body}\n')
    return case


# (name, base, TOML changed, what the message must name, the command that runs the case)
CASES = [
    ("pitch below plunge", DEFAULT, "[typical_section]\npitch_frequency_hz = 5.0", ("pitch_frequency_hz",), "flutter"),
    ("pitch equal to plunge", DEFAULT, "[typical_section]\npitch_frequency_hz = 10.0", ("pitch_frequency_hz",), "flutter"),
    ("densities 1, 2, 3", DEFAULT, "[sweep]\ndensities = [1.0, 2.0, 3.0]", ("densities",), "flutter"),
    ("mass per span 1e-300", DEFAULT, "[typical_section]\nmass_per_span = 1e-300", ("mass_per_span",), "flutter"),
    ("amplitude 1e300", DEFAULT, "[training]\namplitude = [1e300, 1e300]", ("amplitude",), "flutter"),
    ("piston at Mach 0.8", DEFAULT, "[flow]\nmach = 0.8", ("mach",), "flutter"),
    ("tail 1e3 s", DEFAULT, "[training]\ntail_duration = 1e3", ("tail_duration",), "flutter"),
    ("tail 1e4 s", DEFAULT, "[training]\ntail_duration = 1e4", ("tail_duration",), "flutter"),
    ("tail 1e5 s", DEFAULT, "[training]\ntail_duration = 1e5", ("tail_duration",), "flutter"),
    ("dt 0", DEFAULT, "[time]\ndt = 0.0", ("dt",), "flutter"),
    ("dt negative", DEFAULT, "[time]\ndt = -1e-3", ("dt",), "flutter"),
    ("dt a string", DEFAULT, '[time]\ndt = "fast"', ("dt",), "flutter"),
    ("dt 1e300", DEFAULT, "[time]\ndt = 1e300", ("dt",), "flutter"),
    ("Mach 1e200", DEFAULT, "[flow]\nmach = 1e200", ("mach",), "flutter"),
    ("speed of sound negative", DEFAULT, "[flow]\nspeed_of_sound = -340.0", ("speed_of_sound",), "flutter"),
    ("densities empty", DEFAULT, "[sweep]\ndensities = []", ("densities",), "flutter"),
    ("densities nan", DEFAULT, "[sweep]\ndensities = [0.5, nan]", ("densities",), "flutter"),
    ("semichord 0", DEFAULT, "[typical_section]\nsemichord = 0.0", ("semichord",), "flutter"),
    ("r_alpha^2 negative", DEFAULT, "[typical_section]\nr_alpha_squared = -0.25", ("r_alpha_squared",), "flutter"),
    ("damping ratios short", DEFAULT, "[typical_section]\ndamping_ratios = [0.0]", ("damping_ratios",), "flutter"),
    ("na empty", DEFAULT, "[identification]\nna = []", ("na",), "flutter"),
    ("unknown key", DEFAULT, "[sweep]\ndensitys = [0.5]", ("densitys",), "flutter"),
    ("unknown model", DEFAULT, '[structure]\nmodel = "nope"', ("model",), "flutter"),
    ("impulse zero", DEFAULT, "[sweep]\nimpulse = [0.0, 0.0]", ("impulse",), "flutter"),
    ("sweep duration tiny", DEFAULT, "[sweep]\nduration = 0.01", ("duration",), "flutter"),
    ("actuator at 1e6 Hz", FLAP, "[actuator]\nfrequency_hz = 1e6", ("frequency_hz",), "ase"),
    ("actuator damping negative", FLAP, "[actuator]\ndamping_ratio = -0.7", ("damping_ratio",), "ase"),
]


def case_group(campaign: Campaign, work: Path) -> None:
    for index, (name, base, body, expect, command) in enumerate(CASES):
        case = extending(work / "cases", base, body, f"c{index}")
        checked = trial(campaign, "case", f"check: {name}", ["check", case], expect, ok_codes=(0, 1, 2),
                        timeout=60)
        if checked.seconds > CHECK_LIMIT:
            campaign.add(Outcome("case", f"check: {name}", "slow", checked.seconds, checked.code, checked.said))
        if checked.code == 0:  # check passed it: the run must then not refuse it
            ran = trial(campaign, "case", f"{command}: {name}", [command, case, "--out", work / f"run{index}"],
                        expect, ok_codes=(0,), timeout=300)
            if ran.code not in (0, None):
                campaign.add(Outcome("case", f"{command}: {name}", "parity", ran.seconds, ran.code, ran.said))
    bom = work / "cases" / "bom"
    bom.mkdir()
    (bom / "case.toml").write_bytes(b"\xef\xbb\xbf" + (DEFAULT / "case.toml").read_bytes())
    trial(campaign, "case", "check: UTF-8 byte-order mark", ["check", bom], (), ok_codes=(0, 2))
    loop = work / "cases" / "loop"
    loop.symlink_to(loop)
    trial(campaign, "case", "check: symlink loop", ["check", loop], ("loop",))


# ---- bad command lines --------------------------------------------------------------------------------

def cli_group(campaign: Campaign, work: Path, finished: Path) -> None:
    out = work / "cli_out"
    lines = [
        ("no command", [], ("command",)),
        ("flutter without --out", ["flutter", DEFAULT], ("--out",)),
        ("--out empty", ["flutter", DEFAULT, "--out", ""], ("--out",)),
        ("--out a file", ["flutter", DEFAULT, "--out", DEFAULT / "case.toml"], ("existing file",)),
        ("--out a source tree", ["flutter", DEFAULT, "--out", ROOT / "master"], ("not an aeroarma output folder",)),
        ("--dt 0", ["flutter", DEFAULT, "--out", out, "--dt", "0"], ("--dt",)),
        ("--dt nan", ["flutter", DEFAULT, "--out", out, "--dt", "nan"], ("--dt",)),
        ("--tm --no-tm", ["flutter", DEFAULT, "--out", out, "--tm", "--no-tm"], ("--tm",)),
        ("--hold xyz", ["flutter", DEFAULT, "--out", out, "--hold", "xyz"], ("--hold",)),
        ("case missing", ["check", work / "missing"], ("missing",)),
        ("case not TOML", ["check", ROOT / "README.md"], ("README.md",)),
        ("check -v", ["check", DEFAULT, "-v"], ("valid",)),
        ("sweep --densities -1:1:5", ["sweep", finished, "--densities", "-1:1:5"], ("densities",)),
        ("sweep --densities abc", ["sweep", finished, "--densities", "abc"], ("densities",)),
        ("sweep --densities 0.9:0.5:3", ["sweep", finished, "--densities", "0.9:0.5:3"], ("densities",)),
        ("sweep --duration 0.01", ["sweep", finished, "--densities", "0.5:0.9:3", "--duration", "0.01"],
         ("duration",)),
        ("sweep a case folder", ["sweep", DEFAULT, "--densities", "0.5:0.9:3"], ("run",)),
        ("sweep RUN --out RUN", ["sweep", finished, "--densities", "0.5:0.9:3", "--out", finished],
         ("run being swept",)),
        ("--workers 0", ["flutter", DEFAULT, "--out", out, "--workers", "0"], ("--workers",)),
        ("--workers 1000", ["flutter", DEFAULT, "--out", out, "--workers", "1000"], ("--workers",)),
        ("--threads-per-worker 0", ["flutter", DEFAULT, "--out", out, "--workers", "1", "--threads-per-worker", "0"],
         ("--threads-per-worker",)),
        ("boundary without [boundary]", ["boundary", DEFAULT, "--out", out], ("[boundary]",)),
        ("status of a case folder", ["status", DEFAULT], ("not an aeroarma output folder",)),
    ]
    for name, args, expect in lines:
        trial(campaign, "cli", name, args, expect, ok_codes=(0, 2) if name == "check -v" else (1, 2), timeout=60)


# ---- damaged FMUs ---------------------------------------------------------------------------------------

def rezip(fmu: Path, change) -> None:
    """Rewrite an FMU with `change(name, data)` applied to each member (None drops it)."""
    with zipfile.ZipFile(fmu) as source:
        members = [(info.filename, source.read(info)) for info in source.infolist()]
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as target:
        for name, data in members:
            data = change(name, data)
            if data is not None:
                target.writestr(name, data)


def flip_middle_byte(fmu: Path) -> None:
    data = bytearray(fmu.read_bytes())
    data[len(data) // 2] ^= 0xFF
    fmu.write_bytes(bytes(data))


DAMAGES = {
    "truncated shared library": lambda f: rezip(f, lambda n, d: d[: len(d) // 3] if n.endswith(".so") else d),
    "a flipped byte (CRC)": flip_middle_byte,
    "no modelDescription.xml": lambda f: rezip(f, lambda n, d: None if n == "modelDescription.xml" else d),
    "malformed modelDescription.xml": lambda f: rezip(f, lambda n, d: d[:-40] if n == "modelDescription.xml" else d),
    "no binary": lambda f: rezip(f, lambda n, d: None if n.endswith(".so") else d),
    "damaged resources": lambda f: rezip(f, lambda n, d: d[: len(d) // 2] if n.startswith("resources/") else d),
    "not a zip": lambda f: f.write_bytes(b"not an FMU"),
    "empty file": lambda f: f.write_bytes(b""),
}


def fmu_group(campaign: Campaign, work: Path, finished: Path) -> None:
    for index, (name, damage) in enumerate(DAMAGES.items()):
        run = work / f"damaged{index}"
        shutil.copytree(finished, run, ignore=shutil.ignore_patterns("sweeps", ".lock"))
        damage(run / "fmus" / "arma.fmu")
        outcome = trial(campaign, "fmu", f"sweep: arma.fmu {name}", ["sweep", run, "--densities", "0.5:0.9:3"],
                        ("arma.fmu",), timeout=60)
        manifests = list(run.glob("sweeps/*/run.json"))
        if any(json.loads(m.read_text()).get("status") == "running" for m in manifests):
            campaign.add(Outcome("fmu", f"sweep: arma.fmu {name}: run.json left running", "unclear",
                                 outcome.seconds, outcome.code, str(manifests)))


# ---- Dask addresses -------------------------------------------------------------------------------------

def serve(reply: bytes | None) -> tuple[socket.socket, int]:
    """A TCP server on 127.0.0.1 that accepts and sends `reply` (None: stays silent), for 30 s at most."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(30)

    def accept():
        held = []
        try:
            while True:
                conn, _ = server.accept()
                held.append(conn)
                if reply is not None:
                    conn.recv(65536)
                    conn.sendall(reply)
        except OSError:
            pass
        for conn in held:
            conn.close()
    threading.Thread(target=accept, daemon=True).start()
    return server, server.getsockname()[1]


def dask_group(campaign: Campaign, work: Path) -> None:
    servers = {"silent TCP server": serve(None),
               "HTTP server": serve(b"HTTP/1.0 200 OK\r\nContent-Length: 2\r\n\r\nok"),
               "random bytes": serve(bytes(random.Random(0).getrandbits(8) for _ in range(4096)))}
    with socket.socket() as closed:
        closed.bind(("127.0.0.1", 0))
        free_port = closed.getsockname()[1]
    addresses = {"garbage": "garbage", "empty": "", "http://": "http://127.0.0.1:1", "no port": "tcp://127.0.0.1",
                 "port 99999": "tcp://127.0.0.1:99999", "nobody listening": f"tcp://127.0.0.1:{free_port}"}
    addresses.update({name: f"tcp://127.0.0.1:{port}" for name, (_, port) in servers.items()})
    for name, address in addresses.items():
        outcome = trial(campaign, "dask", f"--scheduler {name}", ["flutter", DEFAULT, "--out", work / "dask_out",
                                                                  "--scheduler", address], ("--scheduler",), timeout=60)
        if outcome.seconds > DASK_LIMIT:
            campaign.add(Outcome("dask", f"--scheduler {name}", "slow", outcome.seconds, outcome.code, outcome.said))
    for server, _ in servers.values():
        server.close()


# ---- kill sequences, sweep into its run, full disk, signals ------------------------------------------------

def complete_result(out: Path) -> bool:
    """Whether OUT or OUT/previous/ holds a complete flutter result: flutter.json whole, run.json finished."""
    for folder in (out, out / "previous"):
        try:
            finished = json.loads((folder / "run.json").read_text()).get("status") == "finished"
            whole = "flutter_density" in json.loads((folder / "flutter.json").read_text())
        except (OSError, ValueError):
            continue
        if finished and whole:
            return True
    return False


def kill_group(campaign: Campaign, work: Path, sequences: int, rng: random.Random) -> None:
    for sequence in range(sequences):
        out = work / f"kills{sequence}"
        first = trial(campaign, "kill", f"sequence {sequence}: the complete run", ["flutter", DEFAULT, "--out", out],
                      ("results in",), ok_codes=(0,), timeout=300)
        if first.code != 0:
            continue
        for step in range(4):
            kind = rng.choice(["sigkill", "sigkill", "sigterm", "sweep-into-run"])
            if kind == "sweep-into-run":
                trial(campaign, "kill", f"sequence {sequence}.{step}: sweep RUN --out RUN",
                      ["sweep", out, "--densities", "0.5:0.9:3", "--out", out], ("run being swept",), timeout=60)
            else:
                signum = signal.SIGKILL if kind == "sigkill" else signal.SIGTERM
                delay = rng.uniform(0.5, 10.0)
                code, _, err, seconds = aeroarma("flutter", DEFAULT, "--out", out, timeout=300,
                                                 signal_after=(delay, signum))
                ok = code in (0, -signal.SIGKILL, 143) and "Traceback" not in err
                campaign.add(Outcome("kill", f"sequence {sequence}.{step}: {kind} after {delay:.1f} s",
                                     "clear" if ok else "unclear", seconds, code, err.strip()[-160:]))
            if not complete_result(out):
                campaign.add(Outcome("kill", f"sequence {sequence}.{step}: after {kind}", "lost", 0.0, None,
                                     "no complete flutter result in OUT or OUT/previous/"))
        # the next run clears what the kills left
        trial(campaign, "kill", f"sequence {sequence}: the run after", ["flutter", DEFAULT, "--out", out],
              ("results in",), ok_codes=(0,), timeout=300)
        left = [p.name for p in out.rglob("*.partial*")]
        if left:
            campaign.add(Outcome("kill", f"sequence {sequence}: partial files left", "unclear", 0.0, None, str(left)))


def disk_group(campaign: Campaign, work: Path) -> None:
    disk = work / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        print(f"  disk: not run (cannot mount a 1 MB tmpfs: {mounted.stderr.decode().strip()})")
        return
    try:
        outcome = trial(campaign, "disk", "flutter on a 1 MB disk", ["flutter", DEFAULT, "--out", disk / "out"],
                        ("No space left on device", str(disk / "out")), timeout=300)
        try:
            status = json.loads((disk / "out" / "run.json").read_text()).get("status")
        except (OSError, ValueError) as error:
            status = f"unreadable ({error})"
        if status != "failed":
            campaign.add(Outcome("disk", "run.json after a full disk", "unclear", 0.0, outcome.code, f"status {status}"))
    finally:
        subprocess.run(["umount", str(disk)], check=False)


def handlers_installed(pid: int) -> bool:
    """Whether process `pid` catches SIGTERM (its SigCgt mask): aeroarma's first instruction installs it."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    except OSError:
        pass
    return False


def signal_group(campaign: Campaign, work: Path) -> None:
    """SIGINT and SIGTERM at delays from the start; one sent before the interpreter has reached
    aeroarma's first instruction (its own start-up, some 40-60 ms) is counted apart, as Python's."""
    for delay in (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0):
        for signum, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
            name = signal.Signals(signum).name
            out = work / f"sig{delay}{name}"
            start = time.perf_counter()
            process = subprocess.Popen([sys.executable, "-m", "aeroarma", "flutter", str(DEFAULT), "--out", str(out)],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
            time.sleep(delay)
            ours = handlers_installed(process.pid)
            process.send_signal(signum)
            try:
                stdout, stderr = process.communicate(timeout=120)
                got = process.returncode
            except subprocess.TimeoutExpired:
                process.kill()
                stdout, stderr = process.communicate()
                got = None
            seconds = time.perf_counter() - start
            if not ours:
                print(f"  (the {name} after {delay} s came before aeroarma's first instruction: exit {got}, Python's own)")
                campaign.add(Outcome("signal", f"{name} after {delay} s (interpreter start-up)", "start-up", seconds,
                                     got, (stderr.strip().splitlines() or [""])[-1]))
                continue
            verdict = judge(got, stdout, stderr, (f"interrupted by {name}",), (code,), signum)
            campaign.add(Outcome("signal", f"{name} after {delay} s", verdict, seconds, got,
                                 (stderr.strip().splitlines() or [""])[-1]))


# ---- the report ------------------------------------------------------------------------------------------------

VERDICTS = ("clear", "unclear", "traceback", "crash", "hang", "lost", "parity", "slow", "start-up")


def report(campaign: Campaign) -> dict:
    groups = sorted({o.group for o in campaign.outcomes})
    counts = {g: {v: sum(o.group == g and o.verdict == v for o in campaign.outcomes) for v in VERDICTS}
              for g in groups}
    total = {v: sum(c[v] for c in counts.values()) for v in VERDICTS}
    print(f"\n{'group':<8}" + "".join(f"{v:>10}" for v in VERDICTS))
    for g in groups:
        print(f"{g:<8}" + "".join(f"{counts[g][v]:>10}" for v in VERDICTS))
    print(f"{'total':<8}" + "".join(f"{total[v]:>10}" for v in VERDICTS))
    checks = [o.seconds for o in campaign.outcomes if o.name.startswith("check:")]
    dasks = [o.seconds for o in campaign.outcomes if o.group == "dask" and o.verdict != "slow"]
    print(f"\ntargets: lost {total['lost']} (0), tracebacks {total['traceback']} (0), hangs {total['hang']} (0), "
          f"check parity failures {total['parity']} (0); slowest check {max(checks, default=0):.1f} s "
          f"(<= {CHECK_LIMIT:g}); slowest Dask address {max(dasks, default=0):.1f} s (<= {DASK_LIMIT:g})")
    return {"counts": counts, "total": total, "trials": [o.__dict__ for o in campaign.outcomes]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--groups", default="case,cli,fmu,dask,kill,disk,signal")
    parser.add_argument("--kill-sequences", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="write the counts and every trial to this file")
    args = parser.parse_args()
    groups = args.groups.split(",")
    campaign = Campaign()
    with tempfile.TemporaryDirectory(prefix="campaign-") as folder:
        work = Path(folder)
        finished = work / "finished"
        if {"cli", "fmu"} & set(groups):
            code, _, err, _ = aeroarma("flutter", DEFAULT, "--out", finished, timeout=300)
            if code != 0:
                sys.exit(f"the default case did not run: {err}")
        for group in groups:
            print(f"{group} ...", flush=True)
            if group == "case":
                case_group(campaign, work)
            elif group == "cli":
                cli_group(campaign, work, finished)
            elif group == "fmu":
                fmu_group(campaign, work, finished)
            elif group == "dask":
                dask_group(campaign, work)
            elif group == "kill":
                kill_group(campaign, work, args.kill_sequences, random.Random(args.seed))
            elif group == "disk":
                disk_group(campaign, work)
            elif group == "signal":
                signal_group(campaign, work)
            else:
                sys.exit(f"--groups: unknown group {group!r}")
    content = report(campaign)
    if args.json:
        args.json.write_text(json.dumps(content, indent=1))


if __name__ == "__main__":
    main()
