"""A unit's outputs after a point of its run, three ways: run on, run again after a rollback to a
state taken there (fmi2GetFMUstate / fmi2SetFMUstate), and run in a fresh instance from that state
serialized (fmi2SerializeFMUstate): for the tests that all three are the same bits."""

from __future__ import annotations

from aeroarma.fmi.cosim import CoSimUnit, run_driven


def replayed_outputs(fmu, q, qdot, dt: float, split: int, rho: float):
    """(ahead, again, elsewhere): fa over steps split.. of the driven run, each way."""
    with CoSimUnit(fmu, "first") as unit, CoSimUnit(fmu, "second") as fresh:
        unit.initialize(rho=rho)
        run_driven(unit, q[:split], qdot[:split], dt)
        state = unit.slave.getFMUstate()
        serialized = unit.slave.serializeFMUstate(state)
        ahead = run_driven(unit, q[split:], qdot[split:], dt, start_time=split * dt)
        unit.slave.setFMUstate(state)
        unit.slave.freeFMUstate(state)
        again = run_driven(unit, q[split:], qdot[split:], dt, start_time=split * dt)
        fresh.initialize(rho=rho)
        restored = fresh.slave.deSerializeFMUstate(serialized)
        fresh.slave.setFMUstate(restored)
        fresh.slave.freeFMUstate(restored)
        elsewhere = run_driven(fresh, q[split:], qdot[split:], dt, start_time=split * dt)
    return ahead, again, elsewhere
