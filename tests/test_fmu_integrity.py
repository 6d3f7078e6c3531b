"""Damaged FMU files refused before they are loaded (issue 35, item 2): each copy of a finished run's
arma.fmu damaged one way gives a message naming the file and the defect, in process and through
`aeroarma sweep` (one line, no traceback, no bus error, the run folder untouched)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import extract

from aeroarma.aero.arma import read_arma
from aeroarma.boundary.study import _finished
from aeroarma.errors import FmuError
from aeroarma.fmi.cosim import CoSimUnit
from aeroarma.fmi.integrity import check_fmu, elf_defect
from aeroarma.fmi.native import unit_library
from test_resweep import finished  # noqa: F401  (the module's finished default-case run)

LIBRARY = "binaries/linux64/arma.so"
DATA = "resources/arma.dat"


@pytest.fixture(scope="module")
def arma(finished):  # noqa: F811
    """The finished run's arma.fmu."""
    return finished[0] / "run" / "fmus" / "arma.fmu"


def rezipped(source: Path, target: Path, edit) -> Path:
    """A copy of an FMU with each member passed through edit(name, bytes) (None drops it), zipped
    again: every CRC-32 correct, whatever the content."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as new:
        for info in old.infolist():
            data = edit(info.filename, old.read(info))
            if data is not None:
                new.writestr(info.filename, data)
    return target


def member_edit(member: str, change):
    """An edit for `rezipped` that changes one member (change(bytes) -> bytes or None)."""
    return lambda name, data: change(data) if name == member else data


def text_edit(change):
    """An edit of the data file's text."""
    return member_edit(DATA, lambda data: change(data.decode()).encode())


def flipped(source: Path, target: Path, member: str) -> Path:
    """A copy with one byte of `member`'s compressed data flipped, not zipped again (its CRC fails)."""
    raw = bytearray(source.read_bytes())
    with zipfile.ZipFile(source) as archive:
        info = archive.getinfo(member)
    # the local header: 30 bytes, then the name and the extra field, whose lengths it holds
    name_length = int.from_bytes(raw[info.header_offset + 26:info.header_offset + 28], "little")
    extra_length = int.from_bytes(raw[info.header_offset + 28:info.header_offset + 30], "little")
    raw[info.header_offset + 30 + name_length + extra_length + info.compress_size // 2] ^= 0x5A
    target.write_bytes(bytes(raw))
    return target


def written(target: Path, data: bytes) -> Path:
    target.write_bytes(data)
    return target


DAMAGES = {  # name -> (the damaged copy from (arma.fmu, target), the defect the message must name)
    "truncated library": (lambda fmu, to: rezipped(fmu, to, member_edit(LIBRARY, lambda d: d[:len(d) // 2])),
                          rf"{LIBRARY} is not a whole shared library for this machine: truncated: its segment \d+ "
                          r"\(PT_LOAD\) ends at byte \d+, but the file has \d+ bytes"),
    "library's tail cut": (lambda fmu, to: rezipped(fmu, to, member_edit(LIBRARY, lambda d: d[:-64])),
                           r"truncated: its section-header table ends at byte \d+, but the file has \d+ bytes"),
    "flipped byte": (lambda fmu, to: flipped(fmu, to, LIBRARY), rf"{LIBRARY} inside it is damaged"),
    "no modelDescription.xml": (lambda fmu, to: rezipped(fmu, to, member_edit("modelDescription.xml", lambda d: None)),
                                "has no modelDescription.xml"),
    "malformed XML": (lambda fmu, to: rezipped(fmu, to, member_edit("modelDescription.xml", lambda d: d[:-40])),
                      r"modelDescription.xml is not well-formed XML: .*line \d+"),
    "invalid XML": (lambda fmu, to: rezipped(fmu, to, member_edit("modelDescription.xml", lambda d: d.replace(
        b'causality="input"', b'causality="sideways"', 1))),
        r"modelDescription.xml is not a valid FMI model description: .*'sideways'"),
    "no binary": (lambda fmu, to: rezipped(fmu, to, member_edit(LIBRARY, lambda d: None)),
                  rf"has no {LIBRARY}: no binary for this platform \(linux64\)"),
    "not a library": (lambda fmu, to: rezipped(fmu, to, member_edit(LIBRARY, lambda d: b"#!/bin/sh\n" * 20)),
                      "not an ELF file"),
    "not a zip": (lambda fmu, to: written(to, b"PK but not really a zip"), r"not a zip archive, as an FMU must be"),
}

RESOURCE_DAMAGES = {  # the data file edited (zipped again): the record and what is wrong with it
    "A's size": (lambda t: re.sub(r"\nA 4\n(\S+ \S+ \S+) \S+\n", r"\nA 3\n\1\n", t),
                 r"record 'A' has 3 values, but it needs na x N x N = 1 x 2 x 2 = 4 values"),
    "N": (lambda t: t.replace("\nN 1\n2\n", "\nN 1\n3\n"),
          r"record 'N' is 3, but modelDescription.xml declares 2 forces fa\[i\]"),
    "truncated": (lambda t: t[:t.index("\nB ") + 30], r"is truncated: record 'B' \(line \d+\) has \d+ of its 12 values"),
    "NaN": (lambda t: t.replace("\nf0 2\n", "\nf0 2\nnan ", 1), r"record 'f0' value 1 is 'nan', not a finite number"),
    "no B": (lambda t: re.sub(r"\nB 12\n([^\n]*\n){2}", "\n", t), "has no record 'B'"),
    "count": (lambda t: t.replace("\ndt 1\n", "\ndt one\n"), r"record 'dt' \(line \d+\) needs a non-negative value count"),
    "order": (lambda t: t.replace("\nna 1\n1\n", "\nna 1\n1.5\n"), r"record 'na' must be one integer in \[0, 1000\]"),
    "rho_hat": (lambda t: re.sub(r"\nrho_hat 1\n\S+\n", "\nrho_hat 1\n-1\n", t), r"record 'rho_hat' is -1; it must be > 0"),
    "GUID": (lambda t: t.replace("{", "{0", 1), "its GUID .* is not the one of modelDescription.xml"),
    "header": (lambda t: "\n" + t.split("\n", 1)[1], r"the first line must be 'aeroarma-data 1 <identifier> <guid>'"),
}


def test_the_run_s_fmus_and_the_installed_libraries_pass(finished):  # noqa: F811
    for fmu in sorted((finished[0] / "run" / "fmus").glob("*.fmu")):
        assert check_fmu(fmu).coSimulation.modelIdentifier == fmu.stem
    for name in ("arma", "structure", "cfd"):
        assert elf_defect(unit_library(name).read_bytes()) is None
    arx, f0, rho_hat, dt = read_arma(finished[0] / "run" / "fmus" / "arma.fmu")
    assert arx.n_out == 2 and f0.shape == (2,) and rho_hat > 0 and dt == finished[1]["dt"]


@pytest.mark.parametrize("damage", DAMAGES)
def test_a_damaged_fmu_is_refused_naming_its_path_and_the_defect(arma, tmp_path, damage):
    make, defect = DAMAGES[damage]
    fmu = make(arma, tmp_path / "arma.fmu")
    with pytest.raises(FmuError, match=re.escape(str(fmu)) + ": .*" + defect) as refused:
        check_fmu(fmu)
    assert "\n" not in str(refused.value)
    with pytest.raises(FmuError, match=defect):  # the place every load goes through, before fmpy extracts
        CoSimUnit(fmu)


@pytest.mark.parametrize("damage", RESOURCE_DAMAGES)
def test_a_damaged_coefficient_file_is_refused_naming_the_record(arma, tmp_path, damage):
    change, defect = RESOURCE_DAMAGES[damage]
    fmu = rezipped(arma, tmp_path / "arma.fmu", text_edit(change))
    with pytest.raises(FmuError, match=re.escape(f"{fmu}: {DATA}") + ".*" + defect):
        read_arma(fmu)


def test_an_extracted_fmu_with_a_truncated_library_is_refused(arma, tmp_path):
    folder = Path(extract(str(arma), unzipdir=str(tmp_path / "arma")))
    library = folder / LIBRARY
    library.write_bytes(library.read_bytes()[:50_000])
    with pytest.raises(FmuError, match=re.escape(f"{folder}: {LIBRARY}") + " is not a whole shared library.*truncated"):
        CoSimUnit(folder)
    (folder / "modelDescription.xml").unlink()
    with pytest.raises(FmuError, match="has no modelDescription.xml"):
        CoSimUnit(folder)


def test_a_library_for_another_machine_or_class_is_named():
    library = unit_library("arma").read_bytes()
    assert "not this machine's AArch64" in elf_defect(library, machine="aarch64")
    assert "not a shared object" in elf_defect(library[:16] + (2).to_bytes(2, "little") + library[18:])
    assert "32-bit library" in elf_defect(library[:4] + b"\x01" + library[5:])
    assert "shorter than its 64-byte ELF header" in elf_defect(library[:40])


def test_a_kept_boundary_point_with_a_damaged_arma_fmu_is_identified_again(arma, tmp_path):
    folder = tmp_path / "mach_0.9"
    (folder / "fmus").mkdir(parents=True)
    (folder / "point.json").write_text(json.dumps({"fingerprint": "f", "point": {"mach": 0.9}}))
    shutil.copy(arma, folder / "fmus" / "arma.fmu")
    assert _finished(folder, "f") == {"mach": 0.9}
    DAMAGES["truncated library"][0](arma, folder / "fmus" / "arma.fmu")
    assert _finished(folder, "f") is None


def _cli() -> list[str]:
    """The installed command (.venv/bin/aeroarma beside this interpreter), or the module."""
    script = Path(sys.executable).parent / "aeroarma"
    return [str(script)] if script.exists() else [sys.executable, "-m", "aeroarma"]


@pytest.mark.parametrize("damage, defect", [
    ("truncated library", DAMAGES["truncated library"][1]), ("flipped byte", DAMAGES["flipped byte"][1]),
    ("no modelDescription.xml", DAMAGES["no modelDescription.xml"][1]), ("A's size", RESOURCE_DAMAGES["A's size"][1])])
def test_sweep_of_a_run_with_a_damaged_arma_fmu_answers_one_line(finished, tmp_path, damage, defect):  # noqa: F811
    root, _ = finished
    run = tmp_path / "run"
    shutil.copytree(root / "run", run, ignore=shutil.ignore_patterns(".lock", "sweeps", "previous"))
    fmu = run / "fmus" / "arma.fmu"
    intact = tmp_path / "intact.fmu"
    shutil.move(fmu, intact)
    if damage in DAMAGES:
        DAMAGES[damage][0](intact, fmu)
    else:
        rezipped(intact, fmu, text_edit(RESOURCE_DAMAGES[damage][0]))
    manifest = (run / "run.json").read_text()
    result = subprocess.run(_cli() + ["sweep", str(run), "--densities", "0.7:0.9:3"], capture_output=True, text=True,
                            timeout=120, env=dict(os.environ, OMP_NUM_THREADS="1"))
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr  # a damaged input named (exit 2), not a signal (SIGBUS: -7)
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert re.match(r"aeroarma: error: " + re.escape(str(fmu)) + ": .*" + defect, lines[0]), lines[0]
    # refused before the sweep's folder was opened: nothing written, the run as it was
    assert not (run / "sweeps").exists() and (run / "run.json").read_text() == manifest
