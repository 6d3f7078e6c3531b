"""Write the reference cases of tests/test_reference_fmus.py: per folder a fixed model definition
(model.json), an input (input.csv) and the expected outputs (output.csv).

The expected outputs are computed here from docs/design.md's equations with numpy and scipy only, without
the aeroarma package or its units, so that they are an independent answer for the FMUs:

- structure, structure_zoh: M q'' + C q' + K q = f, exact discretization through scipy.linalg.expm of
  the augmented matrix, [[A, B], [0, 0]] dt (zero-order hold) or [[A, B, 0], [0, 0, I], [0, 0, 0]] dt
  (first-order hold: the force on the line through f(k-1) and f(k); the first step holds f(0));
- arma: the ARX recursion fhat(k) = sum A_i fhat(k-i) + sum B_i q(k-i), fa = rho (fhat + f0/rho_hat);
- piston: the closed form fa = rho a_inf (V S q - W qdot) of a flat plate in pitch and plunge, S and W
  integrated by hand (the FMU gets the plate's surface quadrature; this script checks that the
  quadrature integrates S and W exactly before it writes anything);
- controller: u(k) = C x + D y while on (enable and t >= switch_on_time), else 0;
  x(k+1) = A x + B y + E u(k);
- aeroelastic: the structure's discretization and the ARX recursion above, coupled in docs/design.md's
  order (fa(k) from q(k), then the structure's step under fa(k) + f_ext(k)), y = Y q.

Timing is the master's of docs/design.md: row k of input.csv is set at t_k = k dt, row k of output.csv is
read after it (direct feedthrough), then the unit steps to t_{k+1}.

Run from the repository root:  .venv/bin/python tests/reference/make_reference.py
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
from scipy.linalg import expm

HERE = Path(__file__).parent


# ---- writing ----------------------------------------------------------------------------------------

def _plain(value):
    """JSON-ready: arrays to nested lists of floats (json writes floats with repr: they round-trip)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.astype(float).tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def _dumps(value, indent: str = "") -> str:
    """JSON with objects indented and each array on one line."""
    if isinstance(value, dict):
        inner = indent + "  "
        items = [f"{inner}{json.dumps(k)}: {_dumps(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    return json.dumps(value)


def write_case(name: str, model: dict, dt: float, inputs: dict, outputs: dict) -> None:
    """inputs, outputs: variable name -> column (one value per row t_k = k dt)."""
    folder = HERE / name
    folder.mkdir(exist_ok=True)
    (folder / "model.json").write_text(_dumps(_plain(model)) + "\n")
    rows = len(next(iter(inputs.values())))
    time = dt * np.arange(rows)
    for file, columns in (("input.csv", inputs), ("output.csv", outputs)):
        with open(folder / file, "w", newline="") as f:
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(["time", *columns])
            for k in range(rows):
                writer.writerow([repr(float(time[k]))] + [repr(float(columns[c][k])) for c in columns])
    print(f"{name}: {rows} rows, inputs {', '.join(inputs)}; outputs {', '.join(outputs)}")


def columns(name: str, values: np.ndarray) -> dict:
    """name[1]..name[N] -> the columns of values (rows x N)."""
    return {f"{name}[{i + 1}]": values[:, i] for i in range(values.shape[1])}


# ---- structure ----------------------------------------------------------------------------------------

def structure_matrices(n: int, seed: int):
    """Coupled (non-diagonal) symmetric positive definite M and K, and a damping C, of n modes."""
    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.normal(size=(n, n)))[0]
    M = Q @ np.diag(rng.uniform(1.0, 3.0, n)) @ Q.T
    K = Q @ np.diag((2 * np.pi * rng.uniform(4.0, 20.0, n)) ** 2) @ Q.T
    C = 0.03 * (M + K / (2 * np.pi * 10.0) ** 2) * 2 * np.pi * 10.0
    return M, C, K


def discretization(M, C, K, dt, hold):
    """G, H, R of x_s(k+1) = G x_s(k) + H f(k) + R (f(k) - f(k-1)) / dt (R = 0 with the zero-order hold)."""
    n = len(M)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, n)), Minv])
    if hold == "zoh":
        E = expm(np.block([[A, B], [np.zeros((n, 3 * n))]]) * dt)
        G, H, R = E[:2 * n, :2 * n], E[:2 * n, 2 * n:], np.zeros((2 * n, n))
    else:
        Z = np.zeros((4 * n, 4 * n))
        Z[:2 * n, :2 * n], Z[:2 * n, 2 * n:3 * n], Z[2 * n:3 * n, 3 * n:] = A, B, np.eye(n)
        E = expm(Z * dt)
        G, H, R = E[:2 * n, :2 * n], E[:2 * n, 2 * n:3 * n], E[:2 * n, 3 * n:]
    return G, H, R


def structure_response(M, C, K, dt, hold, x0, f):
    """x_s(k) = [q; qdot] at t_k for the force rows f(k) (docs/design.md, "Equations")."""
    n = len(M)
    G, H, R = discretization(M, C, K, dt, hold)
    x = np.empty((len(f), 2 * n))
    x[0] = x0
    for k in range(len(f) - 1):
        slope = (f[k] - f[k - 1]) / dt if k > 0 else np.zeros(n)  # no history at the first step
        x[k + 1] = G @ x[k] + H @ f[k] + R @ slope
    return x


def make_structure(name: str, hold: str) -> None:
    n, dt, steps = 3, 1e-3, 400
    M, C, K = structure_matrices(n, seed=11)
    q0, qdot0 = np.array([0.01, -0.004, 0.002]), np.array([0.0, 0.3, -0.1])
    t = dt * np.arange(steps + 1)
    f = np.c_[20.0 * np.sin(2 * np.pi * 7.0 * t), 35.0 * (t > 0.1) - 10.0 * t,
              15.0 * np.cos(2 * np.pi * 13.0 * t) * np.exp(-3.0 * t)]
    x = structure_response(M, C, K, dt, hold, np.r_[q0, qdot0], f)
    model = dict(unit="structure", description=f"3 coupled damped modes, hold {hold}, from an initial state under a force",
                 step_size=dt, data=dict(M=M, C=C, K=K, hold=hold), parameters=dict(q0=q0, qdot0=qdot0))
    write_case(name, model, dt, columns("f", f), {**columns("q", x[:, :n]), **columns("qdot", x[:, n:])})


# ---- arma ---------------------------------------------------------------------------------------------

def make_arma() -> None:
    n, na, nb, dt, steps = 2, 2, 3, 1e-3, 300
    rng = np.random.default_rng(7)
    # stable: sum of the norms of the A_i below 1
    A = np.array([w * a / np.linalg.norm(a, 2) for w, a in zip((0.5, 0.3), rng.normal(size=(na, n, n)))])
    B = 50.0 * rng.normal(size=(nb, n, n))
    f0, rho_hat, rho = np.array([12.0, -3.5]), 0.9, 0.7
    t = dt * np.arange(steps)
    q = np.c_[0.01 * np.sin(2 * np.pi * 9.0 * t), 0.004 * np.sin(2 * np.pi * 23.0 * t + 0.5) + 0.002 * (t > 0.05)]
    qdot = np.c_[0.01 * 2 * np.pi * 9.0 * np.cos(2 * np.pi * 9.0 * t),
                 0.004 * 2 * np.pi * 23.0 * np.cos(2 * np.pi * 23.0 * t + 0.5)]  # unused by the surrogate
    fhat = np.zeros((steps, n))
    for k in range(steps):
        fhat[k] = sum(A[i] @ fhat[k - 1 - i] for i in range(na) if k - 1 - i >= 0)
        fhat[k] += sum(B[i] @ q[k - i] for i in range(nb) if k - i >= 0)
    fa = rho * (fhat + f0 / rho_hat)
    model = dict(unit="arma", description=f"ARX na={na}, nb={nb} of 2 coordinates, identified at rho_hat = {rho_hat}, "
                 f"run at rho = {rho}", step_size=dt,
                 data=dict(n=n, A=A, B=B, f0=f0, rho_hat=rho_hat), parameters=dict(rho=rho))
    write_case("arma", model, dt, {**columns("q", q), **columns("qdot", qdot)}, columns("fa", fa))


# ---- aeroelastic ---------------------------------------------------------------------------------------

def make_aeroelastic() -> None:
    """The structure of make_structure and an ARX surrogate coupled in docs/design.md's order: at t_k
    fhat(k) from the history and q(k), fa(k) = rho (fhat(k) + f0 / rho_hat), the structure stepped under
    f(k) = fa(k) + f_ext(k) (first-order hold), y(k) = Y q(k)."""
    n, na, nb, dt, steps = 3, 2, 3, 1e-3, 400
    M, C, K = structure_matrices(n, seed=11)
    rng = np.random.default_rng(17)
    A = np.array([w * a / np.linalg.norm(a, 2) for w, a in zip((0.4, 0.2), rng.normal(size=(na, n, n)))])
    B = 40.0 * rng.normal(size=(nb, n, n))
    f0, rho_hat, rho = np.array([3.0, -1.5, 0.5]), 0.9, 0.6
    Y = np.array([[-1.0, 0.3, 0.0], [0.0, 1.0, -0.25]])  # two physical outputs
    names = ["p.deflection", "p.twist"]
    q0, qdot0 = np.array([0.01, -0.004, 0.002]), np.array([0.0, 0.3, -0.1])
    t = dt * np.arange(steps)
    f_ext = np.c_[20.0 * np.sin(2 * np.pi * 7.0 * t), 35.0 * (t > 0.1), -15.0 * (t < 0.02)]
    G, H, R = discretization(M, C, K, dt, "foh")
    x, fhat, fa = np.empty((steps, 2 * n)), np.zeros((steps, n)), np.empty((steps, n))
    x[0] = np.r_[q0, qdot0]
    for k in range(steps):
        q = x[:, :n]
        fhat[k] = sum(A[i] @ fhat[k - 1 - i] for i in range(na) if k - 1 - i >= 0)
        fhat[k] += sum(B[i] @ q[k - i] for i in range(nb) if k - i >= 0)
        fa[k] = rho * (fhat[k] + f0 / rho_hat)
        if k + 1 < steps:
            f, f_before = fa[k] + f_ext[k], (fa[k - 1] + f_ext[k - 1] if k > 0 else None)
            slope = (f - f_before) / dt if k > 0 else np.zeros(n)  # no history at the first step
            x[k + 1] = G @ x[k] + H @ f + R @ slope
    y = x[:, :n] @ Y.T
    model = dict(unit="aeroelastic", description=f"3 coupled damped modes (hold foh) and an ARX na={na}, nb={nb} "
                 f"identified at rho_hat = {rho_hat}, coupled at rho = {rho}, under an external force",
                 step_size=dt, data=dict(M=M, C=C, K=K, hold="foh", A=A, B=B, f0=f0, rho_hat=rho_hat,
                                          output_names=names, output_matrix=Y),
                 parameters=dict(q0=q0, qdot0=qdot0, rho=rho))
    write_case("aeroelastic", model, dt, columns("f_ext", f_ext),
               {**columns("q", x[:, :n]), **columns("qdot", x[:, n:]), **columns("fa", fa),
                **{name: y[:, i] for i, name in enumerate(names)}})


# ---- piston -------------------------------------------------------------------------------------------

def plate_surface(b: float, a: float, panels: int) -> dict:
    """Both faces of a flat plate of chord 2b, 2 Gauss points per panel; q = [h, alpha], h the plunge
    (down) of the elastic axis at x = a b, alpha the pitch (nose up): the plate moves down by
    h + (x - a b) alpha, a displacement -w z; its slope turns the face's normal (0, 0, face) by (face w', 0, 0)."""
    edges = np.linspace(-b, b, panels + 1)
    centres, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    x = (centres[:, None] + half[:, None] * np.array([-1.0, 1.0]) / np.sqrt(3.0)).ravel()
    w = np.repeat(half, 2)
    area, normal, phi, dnormal = [], [], [], []
    for face in (1.0, -1.0):
        for xp, wp in zip(x, w):
            area.append(wp)
            normal.append([0.0, 0.0, face])
            phi.append([[0.0, 0.0, -1.0], [0.0, 0.0, -(xp - a * b)]])
            dnormal.append([[0.0, 0.0, 0.0], [face, 0.0, 0.0]])
    return dict(area=np.array(area), normal=np.array(normal), phi=np.array(phi), dnormal=np.array(dnormal))


def make_piston() -> None:
    b, a, mach, a_inf, dt, steps = 0.5, -0.2, 2.0, 340.29, 1e-3, 200
    rho_data, rho = 0.9, 0.6
    V = mach * a_inf
    # first-order piston theory of the plate, integrated by hand: fa = rho a_inf (V S q - W qdot)
    S = np.array([[0.0, -4 * b], [0.0, 4 * a * b**2]])
    W = np.array([[4 * b, -4 * a * b**2], [-4 * a * b**2, 4 * b**3 * (1 + 3 * a**2) / 3]])
    surface = plate_surface(b, a, panels=4)
    # the FMU's data must be the same plate: its quadrature integrates S and W exactly
    shape = np.einsum("pc,pkc->pk", surface["normal"], surface["phi"])
    turn = np.einsum("c,pkc->pk", [1.0, 0.0, 0.0], surface["dnormal"])
    assert np.allclose(shape.T @ (surface["area"][:, None] * turn), S, rtol=0, atol=1e-14)
    assert np.allclose(shape.T @ (surface["area"][:, None] * shape), W, rtol=0, atol=1e-14)
    t = dt * np.arange(steps)
    q = np.c_[0.002 * np.sin(2 * np.pi * 11.0 * t), 0.01 * np.sin(2 * np.pi * 17.0 * t) * (1 - np.exp(-20 * t))]
    qdot = np.c_[0.002 * 2 * np.pi * 11.0 * np.cos(2 * np.pi * 11.0 * t), 0.3 * np.cos(2 * np.pi * 5.0 * t)]
    fa = rho * a_inf * (V * q @ S.T - qdot @ W.T)
    coordinates = [["h", "m", "m/s", "N/m", "plunge of the elastic axis, positive down"],
                   ["alpha", "rad", "rad/s", "N.m/m", "pitch about the elastic axis, positive nose up"]]
    model = dict(unit="piston", description=f"flat plate b = {b} m, elastic axis a = {a}, Mach {mach}, "
                 f"run at rho = {rho} (data {rho_data})", step_size=dt, coordinates=coordinates,
                 data=dict(n=2, surface=surface, mach=mach, a_inf=a_inf, rho=rho_data), parameters=dict(rho=rho))
    write_case("piston", model, dt, {**columns("q", q), **columns("qdot", qdot)}, columns("fa", fa))


# ---- controller ---------------------------------------------------------------------------------------

def make_controller() -> None:
    nx, ny, nu, dt, steps, switch_on = 3, 2, 2, 1e-3, 200, 0.05
    rng = np.random.default_rng(0)
    A = rng.normal(size=(nx, nx))
    A *= 0.8 / max(abs(np.linalg.eigvals(A)))
    B, C, D = (rng.normal(size=s) for s in ((nx, ny), (nu, nx), (nu, ny)))
    E = 0.1 * rng.normal(size=(nx, nu))
    # stable both off (A) and on (A + E C), so the run stays of order one
    assert max(abs(np.linalg.eigvals(A + E @ C))) < 0.95
    t = dt * np.arange(steps)
    y = np.c_[np.sin(2 * np.pi * 8.0 * t), 0.5 * np.cos(2 * np.pi * 3.0 * t) + 0.2]
    enable = np.where((t >= 0.12) & (t < 0.15), 0.0, 1.0)
    x, u = np.zeros(nx), np.zeros((steps, nu))
    for k in range(steps):
        on = enable[k] != 0 and k * dt >= switch_on - 1e-3 * dt  # the unit's tolerance on its time
        u[k] = C @ x + D @ y[k] if on else 0.0
        x = A @ x + B @ y[k] + E @ u[k]
    model = dict(unit="controller", description=f"{nx} states, {ny} measurements, {nu} commands, "
                 f"on from t = {switch_on} s, disabled over [0.12, 0.15) s", step_size=dt,
                 data=dict(A=A, B=B, C=C, D=D, E=E), parameters=dict(switch_on_time=switch_on))
    write_case("controller", model, dt, {**columns("y", y), "enable": enable}, columns("u", u))


if __name__ == "__main__":
    make_structure("structure", "foh")
    make_structure("structure_zoh", "zoh")
    make_arma()
    make_aeroelastic()
    make_piston()
    make_controller()
