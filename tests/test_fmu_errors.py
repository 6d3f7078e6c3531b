"""Bad input: every case gives fmi2Error (or NULL from instantiate) with a message naming the problem."""

import ctypes
import re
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
        # layout (fmu_state.c StateHeader): magic, version, identifier[16], n_values, n_internal,
        # step_count, start_time, step_size, outputs_valid, needs_initialize, phase (offset 72), pad;
        # the values start at 80 with vr 0 = q[1]
        for offset, value, expected in ((72, b"\x00\x00\x00\x00", "corrupt state header"),
                                        (72, b"\x03\x00\x00\x00", "corrupt state header"),
                                        (80, b"\x00\x00\x00\x00\x00\x00\xf8\x7f", "corrupt state: 'q[1]' = nan")):
            blob = good[:offset] + value + good[offset + len(value):]
            status = u.dll.fmi2DeSerializeFMUstate(u.component, blob, len(blob), ctypes.byref(ctypes.c_void_p()))
            assert status == 3 and expected in u.messages[-1][2], u.messages[-1][2]


# ---- finite outputs and states (issue 14): a non-finite value is refused, never returned with fmi2OK ----

def _piston(build, **kwargs):
    from aeroarma.structure.typical_section import TypicalSection
    return build.piston(TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0), **kwargs)


def _refused(unit, call, pattern):
    """`call` returns fmi2Error and its message matches `pattern`; the instance is then in its error state."""
    before = len(unit.messages)
    status = call()
    errors = [text for s, _, text in unit.messages[before:] if s >= 3]
    assert status == 3 and errors, f"status {status}, messages {unit.messages[before:]}"
    assert re.search(pattern, errors[0]), errors[0]
    state = ctypes.c_int()
    assert unit.dll.fmi2GetStatus(unit.component, 0, ctypes.byref(state)) == 0 and state.value == 3
    return errors[0]


def _get_reals(unit, names):
    vr = (ctypes.c_uint32 * len(names))(*[unit.vr(n) for n in names])
    value = (ctypes.c_double * len(names))()
    return unit.dll.fmi2GetReal(unit.component, vr, len(names), value), list(value)


NON_FINITE = r"(-?nan|-?inf)"


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_structure_huge_force_is_refused_naming_the_state(build, hold):
    # reported: f = 1e308 gave q = NaN with fmi2OK; now a step whose state overflows is an error
    M, C, K = random_structure(2)
    with CoSimUnit(build.structure(M, C, K, 1e-3, hold)) as u:
        # foh: the slope of f(k) - f(k-1) = 2e308 overflows; zoh (bounded for any finite f): a state near
        # the largest double
        u.initialize(**({} if hold == "foh" else dict(q0=[1.7e308, -1.7e308], qdot0=[1.7e308, 1.7e308])))
        names = ["q[1]", "q[2]", "qdot[1]", "qdot[2]"]
        for k in range(2000):
            u.set(f=[1e308, -1e308] if k % 2 == 0 else [-1e308, 1e308])
            status = u.dll.fmi2DoStep(u.component, k * 1e-3, 1e-3, 1)
            if status != 0:
                break
            status, values = _get_reals(u, names)
            assert status == 0 and np.all(np.isfinite(values)), (k, values)  # never fmi2OK with a non-finite q
        else:
            pytest.fail("2000 steps of f = +-1e308 never overflowed")
        assert status == 3
        message = next(text for s, _, text in u.messages if s >= 3)
        assert re.search(rf"fmi2DoStep: state q(dot)?\[\d\] = {NON_FINITE} after the step from t = [0-9.e-]+ s by "
                         r"0.001 s: the unit's state is not finite", message), message
        # in the error state the outputs stay those of the last good communication point
        status, values = _get_reals(u, names)
        assert status == 0 and np.all(np.isfinite(values))


def test_structure_absurd_step_sizes_are_refused(build):
    M, C, K = random_structure(2)
    with CoSimUnit(build.structure(M, C, K)) as u:
        for h, pattern in ((1e300, r"^structure: fmi2DoStep at t = 0 s: communicationStepSize = 1e\+300 is too long: "
                                   r"the modes turn by \|A\| h = .* over it, past the precision of a double"),
                           (np.nan, r"fmi2DoStep: communicationStepSize = nan at t = 0 s must be positive and finite"),
                           (np.inf, r"communicationStepSize = inf at t = 0 s must be positive and finite"),
                           (-1e-3, r"communicationStepSize = -0.001 at t = 0 s must be positive and finite"),
                           (0.0, r"communicationStepSize = 0 at t = 0 s must be positive and finite")):
            u.reset()
            u.initialize()
            _refused(u, lambda: u.dll.fmi2DoStep(u.component, 0.0, h, 1), pattern)
        # a step below the resolution of the time, and one past the largest double
        u.reset()
        u.initialize(start_time=1.0)
        _refused(u, lambda: u.dll.fmi2DoStep(u.component, 1.0, 1e-300, 1),
                 r"communicationStepSize = 1e-300 at t = 1 s does not advance the time")
        u.reset()
        u.initialize(start_time=1.7e308)
        _refused(u, lambda: u.dll.fmi2DoStep(u.component, 1.7e308, 1e308, 1),
                 r"communicationStepSize = 1e\+308 at t = 1.7e\+308 s takes the time past the largest number")
        # after all this, a valid run still gives its numbers (the discretization is not kept from 1e300)
        u.reset()
        u.initialize(q0=[0.01, 0.0])
        assert u.dll.fmi2DoStep(u.component, 0.0, 1e-3, 1) == 0 and np.isfinite(u.get("q[1]"))


def test_arma_huge_input_is_refused_naming_the_output(build, arma_fmu):
    # reported: q = 1e308 gave fa = NaN with fmi2OK
    with CoSimUnit(arma_fmu) as u:
        u.initialize()
        u.set(q=[1e308, 1e308, 1e308])
        message = _refused(u, lambda: _get_reals(u, ["fa[1]", "fa[2]", "fa[3]"])[0],
                           rf"^fmi2GetReal: fa\[\d\] = {NON_FINITE} at t = 0 s: the output is not finite")
        assert "overflow" in message


def test_piston_huge_inputs_and_parameter_are_refused(build):
    # reported: q = qdot = 1e308 gave -inf, a_inf = 1e200 gave -inf, both with fmi2OK
    with CoSimUnit(_piston(build)) as u:
        u.initialize()
        u.dll.fmi2DoStep(u.component, 0.0, 1e-3, 1)
        u.set(q=[1e308, 1e308], qdot=[1e308, 1e308])
        _refused(u, lambda: _get_reals(u, ["fa[1]", "fa[2]"])[0],
                 rf"^fmi2GetReal: fa\[\d\] = {NON_FINITE} at t = 0.001 s: the output is not finite")
        u.reset()
        u.check(u.dll.fmi2SetupExperiment(u.component, 0, 0.0, 0.0, 0, 0.0), "setup")
        u.set(a_inf=1e200)
        u.check(u.dll.fmi2EnterInitializationMode(u.component), "enter")
        _refused(u, lambda: u.dll.fmi2ExitInitializationMode(u.component),
                 rf"^fmi2ExitInitializationMode: fa\[\d\] = {NON_FINITE} at t = 0 s: the output is not finite")


def test_controller_huge_measurement_is_refused(tmp_path):
    from aeroarma.ase.controller import controller_fmu
    with CoSimUnit(controller_fmu(0.5 * np.eye(2), np.ones((2, 3)), np.ones((1, 2)), np.ones((1, 3)), 1e-3,
                                  tmp_path, "test")) as u:
        u.initialize()
        u.set(y=[1e308, 1e308, 1e308])
        _refused(u, lambda: _get_reals(u, ["u[1]"])[0], rf"^fmi2GetReal: u\[1\] = {NON_FINITE} at t = 0 s")
        # the state too: with the output unread, the step that overflows x is refused, naming it
        u.reset()
        u.initialize()
        u.set(y=[1e308, 1e308, 0.0])
        assert u.dll.fmi2DoStep(u.component, 0.0, 1e-3, 1) == 3
        assert re.search(rf"^fmi2DoStep: (u\[1\]|state x\[\d\]) = {NON_FINITE}", u.first_error), u.first_error


@pytest.mark.parametrize("kind", ["structure", "arma", "piston"])
def test_non_finite_inputs_are_refused_at_the_set(build, arma_fmu, kind):
    fmu = {"structure": lambda: build.structure(*random_structure(2)), "arma": lambda: arma_fmu,
           "piston": lambda: _piston(build)}[kind]()
    name = "f[1]" if kind == "structure" else "q[1]"
    with CoSimUnit(fmu) as u:
        for bad in (np.nan, np.inf, -np.inf):
            u.reset()
            u.initialize()
            assert u.dll.fmi2DoStep(u.component, 0.0, 1e-3, 1) == 0
            vr, value = (ctypes.c_uint32 * 1)(u.vr(name)), (ctypes.c_double * 1)(bad)
            _refused(u, lambda: u.dll.fmi2SetReal(u.component, vr, 1, value),
                     rf"^fmi2SetReal: the value of '{re.escape(name)}' is not finite \({NON_FINITE}\) at "
                     r"t = 0.001 s")
            assert u.get(name) == 0.0  # not stored


@pytest.mark.parametrize("kind", ["arma", "controller"])
def test_initialization_is_logged_once(build, arma_fmu, tmp_path, kind):
    # arma and controller logged their "N = 2, na = 1, ..." line twice: exitInitializationMode
    # initialized the unit, then computing the outputs initialized it again
    from aeroarma.ase.controller import controller_fmu
    fmu = arma_fmu if kind == "arma" else controller_fmu(np.eye(1) * 0.5, np.ones((1, 2)), np.ones((1, 1)),
                                                         np.ones((1, 2)), 1e-3, tmp_path, "test")
    with CoSimUnit(fmu, logging_on=True) as u:
        u.initialize()
        lines = [text for _, _, text in u.messages if text.startswith(f"{kind}: ")]
        assert len(lines) == 1, lines
        # an output asked for in initialization mode still initializes first, once
        u.reset()
        u.check(u.dll.fmi2SetupExperiment(u.component, 0, 0.0, 0.0, 0, 0.0), "setup")
        u.check(u.dll.fmi2EnterInitializationMode(u.component), "enter")
        u.get("fa[1]" if kind == "arma" else "u[1]")
        u.check(u.dll.fmi2ExitInitializationMode(u.component), "exit")
        lines = [text for _, _, text in u.messages if text.startswith(f"{kind}: ")]
        assert len(lines) == 2, lines  # once more, at the get; exit has nothing new to initialize
