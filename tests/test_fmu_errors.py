"""Bad input: every case gives fmi2Error (or NULL from instantiate) with a message naming the problem."""

import ctypes
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract

from aeroarma.fmi.cosim import CoSimUnit, FmuError, make_callbacks, run_coupled
from conftest import random_arx, random_structure


@pytest.fixture
def arma_fmu(build):
    return build.arma(random_arx(3, 2, 2, seed=3), rho_hat=0.9)


@pytest.fixture
def unit(arma_fmu):
    with CoSimUnit(arma_fmu) as u:
        yield u


def status_and_message(unit, call):
    status = call()
    return status, unit.messages[-1][2] if unit.messages else ""


def test_nan_and_inf_inputs_are_refused(unit):
    for bad in (np.nan, np.inf, -np.inf):
        unit.reset()
        unit.initialize()
        with pytest.raises(FmuError, match=r"the value of 'q\[2\]' is not finite"):
            unit.set(**{"q[2]": bad})
        # the value was not stored, and the instance is in the error state (FMI 2.0, 2.1.3)
        assert unit.get("q[2]") == 0.0
        status, message = status_and_message(unit, lambda: unit.dll.fmi2DoStep(unit.component, 0.0, 1e-3, 1))
        assert status == 3 and "may not be called in state 'error'" in message
        state = ctypes.c_int()
        assert unit.dll.fmi2GetStatus(unit.component, 0, ctypes.byref(state)) == 0 and state.value == 3


def test_negative_density_is_refused(unit):
    with pytest.raises(FmuError, match=r"'rho' = -0.5 is outside its range \[0, inf\]"):
        unit.set(rho=-0.5)


def test_outputs_cannot_be_set(unit):
    with pytest.raises(FmuError, match=r"'fa\[1\]' is an output and cannot be set"):
        unit.set(**{"fa[1]": 1.0})


def test_unknown_value_reference(unit):
    unit.initialize()
    vr, value = (ctypes.c_uint32 * 1)(999), (ctypes.c_double * 1)()
    status, message = status_and_message(unit, lambda: unit.dll.fmi2GetReal(unit.component, vr, 1, value))
    assert status == 3 and "unknown value reference 999" in message


def test_null_arrays(unit):
    unit.initialize()
    status, message = status_and_message(unit, lambda: unit.dll.fmi2GetReal(unit.component, None, 2, None))
    assert status == 3 and "vr[] is NULL with nvr = 2" in message


def test_wrong_call_order(unit):
    status, message = status_and_message(unit, lambda: unit.dll.fmi2DoStep(unit.component, 0.0, 1e-3, 1))
    assert status == 3 and "fmi2DoStep may not be called in state 'instantiated'" in message
    unit.initialize()
    status, message = status_and_message(unit, lambda: unit.dll.fmi2EnterInitializationMode(unit.component))
    assert status == 3 and "may not be called in state 'step complete'" in message


def test_communication_point_and_step_size_checks(unit):
    unit.initialize()
    status, message = status_and_message(unit, lambda: unit.dll.fmi2DoStep(unit.component, 0.5, 1e-3, 1))
    assert status == 3 and "currentCommunicationPoint = 0.5 but the unit is at t = 0" in message
    unit.reset()
    unit.initialize()
    # the surrogate is tied to its identification step; round-off in the master's time is accepted
    assert unit.dll.fmi2DoStep(unit.component, 1e-19, 1e-3, 1) == 0
    status, message = status_and_message(unit, lambda: unit.dll.fmi2DoStep(unit.component, 1e-3, 2e-3, 1))
    assert status == 3 and "identified with dt = 0.001" in message


def test_fixed_parameter_after_initialization(build):
    M, C, K = random_structure(2)
    with CoSimUnit(build.structure(M, C, K)) as u:
        u.initialize()
        with pytest.raises(FmuError, match="parameter 'q0\\[1\\]' is fixed"):
            u.set(**{"q0[1]": 1.0})
        u.reset()
        with pytest.raises(FmuError, match="'hold' = 3 is outside its range"):
            u.set(hold=3)


def _edited(fmu: Path, tmp_path: Path, edit) -> Path:
    directory = Path(extract(str(fmu), unzipdir=str(tmp_path / "unzipped")))
    edit(directory / "resources" / "arma.dat")
    return directory


def test_missing_resource_file(arma_fmu, tmp_path):
    directory = _edited(arma_fmu, tmp_path, lambda path: path.unlink())
    with pytest.raises(FmuError, match="cannot open data file '.*arma.dat': No such file"):
        CoSimUnit(directory)


def test_truncated_resource_file(arma_fmu, tmp_path):
    def truncate(path):
        text = path.read_text()
        path.write_text(text[: text.index("\nB ") + 40])
    with pytest.raises(FmuError, match="is truncated: record 'B' has"):
        CoSimUnit(_edited(arma_fmu, tmp_path, truncate))


def test_malformed_coefficient(arma_fmu, tmp_path):
    def corrupt(path):
        lines = path.read_text().splitlines()
        i = lines.index(next(line for line in lines if line.startswith("A "))) + 1
        lines[i] = "1.0 oops " + lines[i].split(" ", 2)[-1]
        path.write_text("\n".join(lines) + "\n")
    with pytest.raises(FmuError, match="record 'A' value 2 is 'oops', not a finite number"):
        CoSimUnit(_edited(arma_fmu, tmp_path, corrupt))


def test_wrong_mode_count_in_data(arma_fmu, tmp_path):
    def wrong_n(path):
        path.write_text(path.read_text().replace("\nN 1\n3\n", "\nN 1\n2\n"))
    with pytest.raises(FmuError, match="record 'A' has 18 values, expected 8"):
        CoSimUnit(_edited(arma_fmu, tmp_path, wrong_n))


def test_wrong_mode_count_between_units(build, arma_fmu):
    M, C, K = random_structure(2)
    with CoSimUnit(build.structure(M, C, K)) as s, CoSimUnit(arma_fmu) as a:
        s.initialize()
        a.initialize()
        with pytest.raises(ValueError, match="has 2 modes but arma has 3"):
            run_coupled(s, a, 10, 1e-3)


def test_guid_mismatch_and_uri_forms(arma_fmu, tmp_path):
    directory = Path(extract(str(arma_fmu), unzipdir=str(tmp_path / "u v")))  # a space: percent-encoded
    lib = ctypes.CDLL(str(directory / "binaries" / "linux64" / "arma.so"))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    messages = []
    callbacks = make_callbacks(lambda env, name, status, category, text: messages.append(text.decode()))
    from fmpy import read_model_description
    guid = read_model_description(str(directory)).guid.encode()
    path = (directory / "resources").as_posix().replace(" ", "%20")
    for uri in (f"file:{path}", f"file://{path}", f"file:///{path.lstrip('/')}/", f"file://{'/' + path}"):
        c = lib.fmi2Instantiate(b"x", 1, guid, uri.encode(), ctypes.byref(callbacks), 0, 0)
        assert c, f"{uri}: {messages[-1:]}"
        lib.fmi2FreeInstance(c)
    assert not lib.fmi2Instantiate(b"x", 1, b"{not-the-guid}", f"file:{path}".encode(), ctypes.byref(callbacks), 0, 0)
    assert "GUID mismatch" in messages[-1]
    assert not lib.fmi2Instantiate(b"x", 0, guid, f"file:{path}".encode(), ctypes.byref(callbacks), 0, 0)
    assert "supports only fmi2CoSimulation" in messages[-1]


def test_cli_names_the_bad_key(tmp_path):
    case = tmp_path / "bad"
    shutil.copytree(Path(__file__).parents[1] / "models" / "typical_section", case)
    text = (case / "case.toml").read_text()
    for edit, expected in ((("mach = 2.0", "mahc = 2.0"), "[flow] unknown key 'mahc' (did you mean 'mach'?)"),
                           (("mach = 2.0", "mach = -2.0"), "[flow] mach = -2.0 must be finite and > 0"),
                           (("dt = 1.0e-3", 'dt = "small"'), "[time] dt = 'small' must be a number"),
                           (("hold = \"foh\"", "hold = \"cubic\""), "[time] hold = 'cubic' must be one of"),
                           (("amplitude = [0.005, 0.005]", "amplitude = [0.005]"),
                            "[training] amplitude has 1 entries, the case has 2 modes")):
        (case / "case.toml").write_text(text.replace(*edit))
        run = subprocess.run([sys.executable, "-m", "aeroarma", "check", str(case)], capture_output=True, text=True)
        assert run.returncode == 2 and expected in run.stderr, run.stderr
    (case / "case.toml").write_text("[flow\nmach = 2")
    run = subprocess.run([sys.executable, "-m", "aeroarma", "check", str(case)], capture_output=True, text=True)
    assert run.returncode == 2 and "not valid TOML" in run.stderr


def test_stop_time_is_enforced(unit):
    unit.check(unit.dll.fmi2SetupExperiment(unit.component, 0, 0.0, 0.0, 1, 2e-3), "fmi2SetupExperiment")
    unit.check(unit.dll.fmi2EnterInitializationMode(unit.component), "enter")
    unit.check(unit.dll.fmi2ExitInitializationMode(unit.component), "exit")
    assert unit.dll.fmi2DoStep(unit.component, 0.0, 1e-3, 1) == 0
    assert unit.dll.fmi2DoStep(unit.component, 1e-3, 1e-3, 1) == 0
    status, message = status_and_message(unit, lambda: unit.dll.fmi2DoStep(unit.component, 2e-3, 1e-3, 1))
    assert status == 3 and "passes the stopTime 0.002" in message


def test_final_values_after_terminate(build):
    # FMI 2.0: after fmi2Terminate "the final values of all variables can be inquired"
    m, w = 2.0, 2 * np.pi * 5.0
    with CoSimUnit(build.structure(np.diag([m]), np.zeros((1, 1)), np.diag([m * w**2]), 1e-3)) as u:
        u.initialize(q0=[1.0])
        for k in range(10):
            u.check(u.dll.fmi2DoStep(u.component, k * 1e-3, 1e-3, 1), "fmi2DoStep")
        u.check(u.dll.fmi2Terminate(u.component), "fmi2Terminate")
        u.initialized = False  # terminated by hand
        assert abs(u.get("q[1]") - np.cos(w * 10e-3)) < 1e-12


def test_corrupt_serialized_state_is_refused(arma_fmu):
    from test_fmu_state import get_state, serialize
    with CoSimUnit(arma_fmu) as u:
        u.initialize()
        good = serialize(u, get_state(u))
        # layout (fmi2_cosim.c StateHeader): magic, version, identifier[16], n_values, n_internal,
        # step_count, start_time, step_size, outputs_valid, needs_initialize, phase (offset 72), pad;
        # the values start at 80 with vr 0 = q[1]
        for offset, value, expected in ((72, b"\x00\x00\x00\x00", "corrupt state header"),
                                        (72, b"\x03\x00\x00\x00", "corrupt state header"),
                                        (80, b"\x00\x00\x00\x00\x00\x00\xf8\x7f", "corrupt state: 'q[1]' = nan")):
            blob = good[:offset] + value + good[offset + len(value):]
            status = u.dll.fmi2DeSerializeFMUstate(u.component, blob, len(blob), ctypes.byref(ctypes.c_void_p()))
            assert status == 3 and expected in u.messages[-1][2], u.messages[-1][2]
