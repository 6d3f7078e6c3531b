"""An FMI 2.0 call fuzzer for the aeroarma units, shared by tests/test_fmi_fuzz.py (a fast part in the
suite) and bench/fmi_fuzz.py (a long campaign).

A call sequence is a list of operations (tuples, drawn by Hypothesis from ``operations()``): setup,
enter and exit initialization, set and get of any variable with special values (NaN, inf, 1e308,
denormals), doStep with odd step sizes and communication points, reset, terminate, FMU states (get,
set, free, serialize and deserialize with a flipped byte, a state of another unit in memory and
serialized), debug logging. ``Target.run`` plays one sequence on a fresh instance through the
library's own FMI functions (ctypes, as fmpy loads them) and checks, after every call:

- the call returned (no crash) a valid status, and a status of fmi2Discard or worse logged an error;
- fmi2GetReal returning fmi2OK gave only finite values;
- a deserialized blob with any byte altered, and a state of another unit (in memory or serialized), are
  refused with fmi2Error; an unaltered blob of this instance is accepted;
- at the end, every Real variable either comes back finite with fmi2OK or is refused.

A violation raises ``FuzzFailure`` naming the call, with the sequence so far.
"""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

from hypothesis import strategies as st

from aeroarma.fmi.cosim import CoSimUnit

__all__ = ["SPECIAL_VALUES", "FuzzFailure", "Stats", "Target", "operations", "sequences"]

NAN, INF = math.nan, math.inf
# values a master may send by mistake or by overflow: huge, tiny, denormal, non-finite
SPECIAL_VALUES = (0.0, -0.0, 1.0, -1.0, 1e-3, 0.5, 2.0, 100.0, 1e154, 1e200, 1e300, 1e308, -1e308,
                  1.7976931348623157e308, 2.2250738585072014e-308, 1e-310, 5e-324, -5e-324, 1e-300, NAN, -NAN,
                  INF, -INF)
INTEGER_VALUES = (0, 1, 2, 3, -1, 2**31 - 1, -2**31)
START_TIMES = (0.0, 0.0, 0.0, 1.0, -1.0, 1e-3, 1e300, 1e308, NAN, INF)
# step sizes as multiples of the unit's dt, or absolute
STEP_FACTORS = (1.0, 1.0, 1.0, 1.0, 1.0 + 1e-12, 1.0 - 1e-10, 2.0, 0.5, 1e3, 0.0, -1.0)
STEP_ABSOLUTE = (NAN, INF, -INF, 1e300, 1e308, 5e-324, 1e-300, 1e-12, 1e-3)

fmi2OK, fmi2Error = 0, 3
LAST_SUCCESSFUL_TIME = 2  # fmi2StatusKind


class FuzzFailure(AssertionError):
    """An invariant broken by a call sequence."""


# what a campaign counts: sequences, FMI calls, steps taken (fmi2DoStep returning fmi2OK), values set
# (non-finite or huge among them), calls refused with fmi2Error, byte-flipped and foreign states
# refused, and failures (invariant violations)
COUNTS = ("sequences", "calls", "steps", "values_set", "odd_values_set", "refused", "flipped_states",
          "foreign_states", "failures")


class Stats:
    """The counts of a campaign (COUNTS, read and incremented as attributes) and its failing examples."""

    def __init__(self):
        object.__setattr__(self, "counts", dict.fromkeys(COUNTS, 0))
        object.__setattr__(self, "examples", [])

    def __getattr__(self, name):
        try:
            return self.__dict__["counts"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        if name not in self.counts:
            raise AttributeError(f"Stats counts {', '.join(COUNTS)}, not {name!r}")
        self.counts[name] = value

    def add(self, other: "Stats") -> None:
        for name in COUNTS:
            self.counts[name] += other.counts[name]
        self.examples.extend(other.examples)

    def __repr__(self) -> str:
        return "Stats(" + ", ".join(f"{name}={value}" for name, value in self.counts.items()) + ")"


def _values():
    return st.one_of(st.sampled_from(SPECIAL_VALUES), st.floats(allow_nan=True, allow_infinity=True),
                     st.floats(-10.0, 10.0))


def operations():
    """One operation of a call sequence (indices are taken modulo the unit's counts)."""
    index = st.integers(0, 1 << 16)
    return st.one_of(
        st.tuples(st.just("setup"), st.sampled_from(START_TIMES), st.booleans()),
        st.just(("enter",)),
        st.just(("exit",)),
        st.tuples(st.just("set"), index, _values()),
        st.tuples(st.just("set_integer"), index, st.sampled_from(INTEGER_VALUES)),
        st.tuples(st.just("set_inputs"), _values()),
        st.just(("get",)),
        st.tuples(st.just("step"), st.one_of(st.sampled_from(STEP_FACTORS).map(lambda f: ("dt", f)),
                                             st.sampled_from(STEP_ABSOLUTE).map(lambda h: ("abs", h))),
                  st.sampled_from(("now", "now", "now", "now", "off", "nan"))),
        st.tuples(st.just("steps"), st.integers(1, 50)),
        st.just(("reset",)),
        st.just(("terminate",)),
        st.tuples(st.just("get_state"), st.integers(0, 2)),
        st.tuples(st.just("set_state"), st.integers(0, 2)),
        st.tuples(st.just("free_state"), st.integers(0, 2)),
        st.tuples(st.just("roundtrip"), st.integers(0, 2), index, st.integers(0, 255)),
        st.just(("foreign",)),
        st.tuples(st.just("logging"), st.booleans()),
    )


def sequences(max_size: int = 40):
    """A call sequence: mostly a valid start (setup, enter, exit), then anything."""
    start = st.sampled_from([[("setup", 0.0, False), ("enter",), ("exit",)], [("setup", 0.0, False), ("enter",)], []])
    return st.tuples(start, st.lists(operations(), min_size=min(8, max_size), max_size=max_size)).map(
        lambda t: t[0] + t[1])


def _odd(value: float) -> bool:
    return not math.isfinite(value) or abs(value) > 1e150 or (value != 0.0 and abs(value) < 2.2250738585072014e-308)


class Target:
    """One unit (an extracted FMU folder) to fuzz, with a state of another unit (``foreign``: a
    CoSimUnit, initialized, kept alive by the caller) for the cross-unit checks."""

    def __init__(self, directory: Path, foreign: CoSimUnit):
        self.directory = Path(directory)
        self.foreign = foreign
        self.foreign_state = ctypes.c_void_p()
        foreign.check(foreign.dll.fmi2GetFMUstate(foreign.component, ctypes.byref(self.foreign_state)), "get")
        size = ctypes.c_size_t()
        foreign.check(foreign.dll.fmi2SerializedFMUstateSize(foreign.component, self.foreign_state,
                                                             ctypes.byref(size)), "size")
        buffer = (ctypes.c_char * size.value)()
        foreign.check(foreign.dll.fmi2SerializeFMUstate(foreign.component, self.foreign_state, buffer, size), "ser")
        self.foreign_blob = bytes(buffer)
        probe = CoSimUnit(self.directory, "probe")
        try:
            self.dt = probe.step_size
            self.variables = [(v.valueReference, v.name, v.type, v.causality) for v in probe.model.modelVariables]
        finally:
            probe.free()
        self.reals = [v for v in self.variables if v[2] == "Real"]
        self.integers = [v for v in self.variables if v[2] in ("Integer", "Enumeration")]
        self.inputs = [v for v in self.reals if v[3] == "input"]

    def close(self) -> None:
        if self.foreign.component is not None and self.foreign_state:
            self.foreign.dll.fmi2FreeFMUstate(self.foreign.component, ctypes.byref(self.foreign_state))

    # ---- one sequence -------------------------------------------------------------------------------
    def run(self, ops, stats: Stats | None = None) -> Stats:
        stats = stats if stats is not None else Stats()
        stats.sequences += 1
        unit = CoSimUnit(self.directory, "fuzz")
        dll, c = unit.dll, unit.component
        states: list[ctypes.c_void_p | None] = [None, None, None]
        done: list = []

        def fail(text: str):
            raise FuzzFailure(f"{self.directory.name}: {text}\n  after {done}\n  messages: {unit.messages[-3:]}")

        def call(name: str, function, *args) -> int:
            before = len(unit.messages)
            status = function(*args)
            stats.calls += 1
            if status not in (0, 1, 2, 3, 4, 5):
                fail(f"{name} returned {status}, not an fmi2Status")
            if status >= 2:
                stats.refused += 1
                if not any(s >= 2 for s, _, _ in unit.messages[before:]):
                    fail(f"{name} returned {status} without logging an error")
            return status

        def now() -> float:
            t = ctypes.c_double()
            before = len(unit.messages)
            status = dll.fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, ctypes.byref(t))
            del unit.messages[before:]  # a refused status query (before initialization) is no finding
            return t.value if status == fmi2OK else 0.0

        def get_all(name: str) -> None:
            for vr, var, _, _ in self.reals:
                value = (ctypes.c_double * 1)()
                status = call(f"{name}({var})", dll.fmi2GetReal, c, (ctypes.c_uint32 * 1)(vr), 1, value)
                if status == fmi2OK and not math.isfinite(value[0]):
                    fail(f"fmi2GetReal({var}) returned fmi2OK with {value[0]}")

        def set_real(vr: int, value: float) -> int:
            stats.values_set += 1
            stats.odd_values_set += _odd(value)
            return call("fmi2SetReal", dll.fmi2SetReal, c, (ctypes.c_uint32 * 1)(vr), 1, (ctypes.c_double * 1)(value))

        def step(h: float, point: float) -> int:
            status = call(f"fmi2DoStep({point}, {h})", dll.fmi2DoStep, c, point, h, 1)
            stats.steps += status == fmi2OK
            return status

        def blob_of(slot: int) -> bytes | None:
            state = states[slot] if states[slot] is not None else ctypes.c_void_p()
            if states[slot] is None and call("fmi2GetFMUstate", dll.fmi2GetFMUstate, c, ctypes.byref(state)) != 0:
                return None
            try:
                size = ctypes.c_size_t()
                if call("fmi2SerializedFMUstateSize", dll.fmi2SerializedFMUstateSize, c, state, ctypes.byref(size)):
                    return None
                buffer = (ctypes.c_char * size.value)()
                if call("fmi2SerializeFMUstate", dll.fmi2SerializeFMUstate, c, state, buffer, size):
                    return None
                return bytes(buffer)
            finally:
                if states[slot] is None:
                    call("fmi2FreeFMUstate", dll.fmi2FreeFMUstate, c, ctypes.byref(state))

        def deserialize(blob: bytes, expect_ok: bool, what: str) -> None:
            restored = ctypes.c_void_p()
            buffer = (ctypes.c_char * len(blob)).from_buffer_copy(blob)
            status = call(f"fmi2DeSerializeFMUstate({what})", dll.fmi2DeSerializeFMUstate, c, buffer, len(blob),
                          ctypes.byref(restored))
            if expect_ok and status != fmi2OK:
                fail(f"an unaltered state of this instance was refused: {unit.messages[-1:]}")
            if not expect_ok and status == fmi2OK:
                dll.fmi2FreeFMUstate(c, ctypes.byref(restored))
                fail(f"fmi2DeSerializeFMUstate accepted {what}")
            if status == fmi2OK:
                call("fmi2SetFMUstate", dll.fmi2SetFMUstate, c, restored)
                call("fmi2FreeFMUstate", dll.fmi2FreeFMUstate, c, ctypes.byref(restored))

        try:
            for op in ops:
                done.append(op)
                kind = op[0]
                if kind == "setup":
                    call("fmi2SetupExperiment", dll.fmi2SetupExperiment, c, 0, 0.0, op[1], op[2], op[1] + 1.0)
                elif kind == "enter":
                    call("fmi2EnterInitializationMode", dll.fmi2EnterInitializationMode, c)
                elif kind == "exit":
                    call("fmi2ExitInitializationMode", dll.fmi2ExitInitializationMode, c)
                elif kind == "set":
                    set_real(self.reals[op[1] % len(self.reals)][0], op[2])
                elif kind == "set_integer" and self.integers:
                    vr = self.integers[op[1] % len(self.integers)][0]
                    call("fmi2SetInteger", dll.fmi2SetInteger, c, (ctypes.c_uint32 * 1)(vr), 1,
                         (ctypes.c_int * 1)(op[2]))
                elif kind == "set_inputs" and self.inputs:
                    n = len(self.inputs)
                    stats.values_set += n
                    stats.odd_values_set += n * _odd(op[1])
                    call("fmi2SetReal", dll.fmi2SetReal, c, (ctypes.c_uint32 * n)(*[v[0] for v in self.inputs]), n,
                         (ctypes.c_double * n)(*[op[1]] * n))
                elif kind == "get":
                    get_all("fmi2GetReal")
                elif kind == "step":
                    (how, x), where = op[1], op[2]
                    h = x * self.dt if how == "dt" else x
                    t = now()
                    point = t if where == "now" else (t + 0.5 * self.dt if where == "off" else NAN)
                    step(h, point)
                elif kind == "steps":  # a valid run: read the outputs, step
                    for _ in range(op[1]):
                        get_all("fmi2GetReal")
                        if step(self.dt, now()) != fmi2OK:
                            break
                elif kind == "reset":
                    call("fmi2Reset", dll.fmi2Reset, c)
                elif kind == "terminate":
                    call("fmi2Terminate", dll.fmi2Terminate, c)
                elif kind == "get_state":
                    slot = op[1]
                    state = states[slot] if states[slot] is not None else ctypes.c_void_p()
                    if call("fmi2GetFMUstate", dll.fmi2GetFMUstate, c, ctypes.byref(state)) == fmi2OK:
                        states[slot] = state
                elif kind == "set_state" and states[op[1]] is not None:
                    call("fmi2SetFMUstate", dll.fmi2SetFMUstate, c, states[op[1]])
                elif kind == "free_state" and states[op[1]] is not None:
                    if call("fmi2FreeFMUstate", dll.fmi2FreeFMUstate, c, ctypes.byref(states[op[1]])) == fmi2OK:
                        states[op[1]] = None
                elif kind == "roundtrip":
                    blob = blob_of(op[1])
                    if blob is None:
                        continue
                    position, mask = op[2] % len(blob), op[3]
                    if mask:
                        stats.flipped_states += 1
                        altered = bytearray(blob)
                        altered[position] ^= mask
                        deserialize(bytes(altered), False, f"byte {position} ^ 0x{mask:02x}")
                    else:
                        deserialize(blob, True, "unaltered")
                elif kind == "foreign":
                    stats.foreign_states += 2
                    if call("fmi2SetFMUstate(foreign)", dll.fmi2SetFMUstate, c, self.foreign_state) == fmi2OK:
                        fail("fmi2SetFMUstate accepted the in-memory state of another unit")
                    deserialize(self.foreign_blob, False, "a serialized state of another unit")
                elif kind == "logging":
                    call("fmi2SetDebugLogging", dll.fmi2SetDebugLogging, c, op[1], 0, None)
            done.append(("final get",))
            get_all("fmi2GetReal")
        except FuzzFailure:
            stats.failures += 1
            raise
        finally:
            for state in states:
                if state is not None:
                    dll.fmi2FreeFMUstate(c, ctypes.byref(state))
            unit.free()
        return stats
