"""The flutter point's uncertainty from the ARX parameters' covariance (issue 32, parts 2 and 3 on
piston theory; docs/flutter_uncertainty.md).

Piston theory through piston.fmu is deterministic: the training residual is rounding, and the interval
of a noise-free run is some 1e-13 wide. Measurement noise of known size added to the training forces
gives the variance a meaning: the interval then covers the noise-free surrogate's flutter density at
its nominal rate, shrinks with the signal's information (longer training, larger amplitude against
the same noise), and holds the exact flutter density where the time step's bias is below its
half-width (dt = 1e-4 s: -0.005%; at the case's 1e-3 s the bias is -0.58%, which no variance covers).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic import coupled
from aeroarma.aeroelastic.flutter import flutter_study
from aeroarma.aeroelastic.model import build_model
from aeroarma.aeroelastic.training import identify
from aeroarma.aeroelastic.uncertainty import Z95, arma_density_matrix, point_uncertainty
from aeroarma.case import load_case
from aeroarma.identification.arx import fit_arx
from aeroarma.identification.covariance import ArxCovariance, arx_covariance, read_training, theta_of

CASE = Path(__file__).parents[1] / "models" / "typical_section"
NOISE = 0.01  # of each force's standard deviation


def _case(folder: Path, dt: float = 1e-3, base_duration: float = 0.01, amplitude: float = 0.005):
    text = (CASE / "case.toml").read_text()
    for old, new in (("dt = 1.0e-3", f"dt = {dt!r}"), ("base_duration = 0.01", f"base_duration = {base_duration!r}"),
                     ("amplitude = [0.005, 0.005]", f"amplitude = [{amplitude!r}, {amplitude!r}]")):
        assert old in text
        text = text.replace(old, new)
    folder.mkdir(parents=True)
    (folder / "case.toml").write_text(text)
    return load_case(folder)


class Identified:
    """A piston-theory identification of the typical section: its training runs, structure, the
    noise-free ARMA flutter density and the exact one."""

    def __init__(self, folder: Path, **changes):
        case = _case(folder, **changes)
        self.model = build_model(case, folder / "out")
        self.ident = identify(self.model, folder / "out")
        self.runs = read_training(folder / "out" / "training.csv", self.ident["f0"], self.ident["training_density"])
        m = self.model
        self.structure = coupled.discretize_structure(m.M, m.C, m.K, m.dt, m.hold, m.force_input)
        self.grid = np.linspace(0.5, 1.0, 400)
        E, D = m.exact_aero
        self.exact = coupled.continuous_flutter(
            lambda r: coupled.continuous_matrix(m.M, m.C, m.K, E, D, r, m.force_input), self.grid).density
        self.na, self.nb = self.ident["chosen"]["na"], self.ident["chosen"]["nb"]
        self.noise_free = self.flutter(arx_covariance(self.runs, self.na, self.nb).with_centre(theta_of(self.ident["model"])))

    def noisy(self, seed: int, sigma=None):
        """The training forces with white noise (NOISE of each force's std, or sigma absolute) added."""
        rng = np.random.default_rng(seed)
        scale = NOISE * np.std(np.vstack([y for _, y in self.runs]), axis=0) if sigma is None else sigma
        return [(q, y + scale * rng.standard_normal(y.shape)) for q, y in self.runs]

    def flutter(self, covariance: ArxCovariance) -> float:
        matrix = arma_density_matrix(self.structure, covariance)
        return coupled.discrete_flutter(lambda r: matrix(r, covariance.theta), self.grid, self.model.dt, "arma").density

    def interval(self, runs, samples: int = 0, seed: int = 32):
        covariance = arx_covariance(runs, self.na, self.nb)
        density = self.flutter(covariance)
        return point_uncertainty(arma_density_matrix(self.structure, covariance), lambda p: self.model.dt, density,
                                 covariance, samples, seed)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return Identified(tmp_path_factory.mktemp("uncertainty") / "base")


def test_covariance_is_fit_arx_solution_and_its_spread_over_noise():
    """arx_covariance's estimate is fit_arx's bit for bit; over noise realizations the estimates'
    spread is the formula's (an ARX system with equation noise of known size)."""
    rng = np.random.default_rng(3)
    n, A, B = 400, np.array([[[0.5, 0.1], [-0.2, 0.3]]]), rng.standard_normal((2, 2, 1))
    u = rng.standard_normal((n, 1))
    sigma = np.array([0.05, 0.2])

    def run(seed):
        e = sigma * np.random.default_rng(seed).standard_normal((n, 2))
        y = np.zeros((n, 2))
        for k in range(n):
            y[k] = B[0] @ u[k] + (B[1] @ u[k - 1] + A[0] @ y[k - 1] if k else 0) + e[k]
        return [(u, y)]

    first = arx_covariance(run(0), 1, 2)
    fit = fit_arx(run(0), 1, 2)
    assert np.array_equal(first.theta, theta_of(fit.model))
    assert first.dof == n - 4 and np.allclose(np.sqrt(np.diag(first.residual_covariance)), sigma, rtol=0.1)
    estimates = np.array([arx_covariance(run(s), 1, 2).theta for s in range(300)])
    ratio = estimates.std(axis=0) / first.standard_errors
    assert np.all(np.abs(ratio - 1) < 0.2), ratio


def test_delta_method_on_a_toy_with_a_known_root():
    """G = r R(phi) (+ a stable root) with r = t0 + t1 rho, phi = t2 + t3 rho: rho_f = (1 - t0) / t1,
    f = phi(rho_f) / (2 pi dt); the delta method's gradients are those, and Monte Carlo agrees."""
    dt = 0.01
    theta = np.array([0.8, 0.25, 0.3, 0.05])

    def matrix(rho, t):
        r, phi = t[0] + t[1] * rho, t[2] + t[3] * rho
        G = np.zeros((3, 3))
        G[:2, :2] = r * np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        G[2, 2] = 0.5
        return G

    cov = np.diag([1e-4, 4e-5, 1e-4, 1e-5]) ** 1.0
    covariance = ArxCovariance(0, 1, 4, 1, theta, cov, np.eye(1), 100, 4, 0.0)
    rho_f = (1 - theta[0]) / theta[1]
    point = point_uncertainty(matrix, lambda p: dt, rho_f, covariance, samples=2000, seed=1)
    J = np.array([-1 / theta[1], -(1 - theta[0]) / theta[1] ** 2, 0, 0])
    Jf = (np.array([theta[3] * J[0], theta[3] * J[1], 1, rho_f])) / (2 * math.pi * dt)
    assert np.allclose(point.gradient, J, rtol=1e-6, atol=1e-9)
    assert np.allclose(point.frequency_gradient, Jf, rtol=1e-6, atol=1e-9)
    assert math.isclose(point.frequency_hz, (theta[2] + theta[3] * rho_f) / (2 * math.pi * dt), rel_tol=1e-12)
    assert math.isclose(point.sd, math.sqrt(J @ cov @ J), rel_tol=1e-6)
    delta, mc = np.diff(point.delta())[0], np.diff(point.monte_carlo())[0]
    assert abs(mc / delta - 1) < 0.1 and point.failures == 0


def test_gradient_is_the_resolved_root_s(base):
    """On the typical section, d rho_f along a direction of theta is the root found again there."""
    covariance = arx_covariance(base.noisy(1), base.na, base.nb)
    point = point_uncertainty(arma_density_matrix(base.structure, covariance), lambda p: base.model.dt,
                              base.flutter(covariance), covariance, samples=0)
    direction = covariance.principal_axes()[1][:, 0] * np.sqrt(covariance.principal_axes()[0][0])
    for eps in (1e-2,):
        up, down = (base.flutter(covariance.with_centre(covariance.theta + s * eps * direction)) for s in (1, -1))
        assert math.isclose((up - down) / (2 * eps), point.gradient @ direction, rel_tol=1e-3)


def test_noise_free_interval_is_rounding_wide_and_the_time_step_bias_is_outside(base):
    """Without noise the residual is rounding: the interval is ~1e-13 wide about the ARMA density, and
    the exact density lies 0.58% below (the time step's bias, not a variance)."""
    covariance = arx_covariance(base.runs, base.na, base.nb).with_centre(theta_of(base.ident["model"]))
    point = point_uncertainty(arma_density_matrix(base.structure, covariance), lambda p: base.model.dt,
                              base.noise_free, covariance, samples=50)
    lo, hi = point.delta()
    assert lo <= base.noise_free <= hi and (hi - lo) / base.noise_free < 1e-10
    assert not lo <= base.exact <= hi and -0.0060 < base.noise_free / base.exact - 1 < -0.0055


def test_interval_covers_the_noise_free_density_at_its_rate(base):
    """Over 40 noise realizations, the 95% delta interval holds the noise-free ARMA density in at least 34."""
    inside = 0
    for seed in range(40):
        lo, hi = base.interval(base.noisy(100 + seed)).delta()
        inside += lo <= base.noise_free <= hi
    assert inside >= 34, inside


def test_interval_shrinks_with_the_signal_s_information(base, tmp_path):
    """The same absolute noise: four times the base duration, or twice the amplitude, narrows the interval."""
    sigma = NOISE * np.std(np.vstack([y for _, y in base.runs]), axis=0)
    width = {}
    for name, changes in (("base", {}), ("longer", {"base_duration": 0.04}), ("larger", {"amplitude": 0.01})):
        identified = base if name == "base" else Identified(tmp_path / name, **changes)
        widths = [np.diff(identified.interval(identified.noisy(s, sigma)).delta())[0] for s in range(8)]
        width[name] = float(np.median(widths))
    assert width["longer"] < 0.7 * width["base"], width
    assert 0.4 < width["larger"] / width["base"] < 0.6, width


def test_interval_holds_the_exact_density_where_the_step_s_bias_is_small(tmp_path):
    """dt = 1e-4 s (the noise-free ARMA density -0.005% off the exact): the 95% interval of a noisy
    training holds the exact flutter density, and Monte Carlo's agrees with the delta method's to 20%."""
    fine = Identified(tmp_path / "fine", dt=1e-4)
    assert abs(fine.noise_free / fine.exact - 1) < 1e-4
    point = fine.interval(fine.noisy(7), samples=300)
    lo, hi = point.delta()
    assert lo <= fine.exact <= hi, (lo, fine.exact, hi)
    assert (hi - lo) / 2 > 10 * abs(fine.noise_free - fine.exact)
    mc = point.monte_carlo()
    assert mc[0] <= fine.exact <= mc[1]
    assert abs((mc[1] - mc[0]) / (hi - lo) - 1) < 0.2
    assert abs(np.diff(point.monte_carlo(True))[0] / np.diff(point.delta(True))[0] - 1) < 0.2


def test_flutter_json_carries_the_intervals(tmp_path):
    """flutter_study's result: flutter_density_interval and flutter_frequency_interval about the ARMA
    values (delta and Monte Carlo), the uncertainty's summary with the held-out part."""
    case = _case(tmp_path / "case")
    result = flutter_study(case, tmp_path / "out", tm=False).result
    entry, frequency = result["flutter_density_interval"], result["flutter_frequency_interval"]
    assert entry["value"] == result["flutter_density"]["arma"]
    assert frequency["value"] == pytest.approx(result["flutter_frequency_hz"]["arma"], rel=1e-9)
    for e in (entry, frequency):
        assert e["delta"][0] <= e["root"] <= e["delta"][1] and e["samples"] > 0 and e["failures"] == 0
        assert e["monte_carlo"][0] <= e["root"] <= e["monte_carlo"][1] and e["root"] == pytest.approx(e["value"], rel=1e-10)
        assert e["delta"][1] - e["delta"][0] == pytest.approx(2 * Z95 * e["sd"])
    summary = result["uncertainty"]
    assert summary["parameters"]["n_rows"] == 310 and summary["parameters"]["rank"] == 8
    assert {"held_out_nrmse", "in_sample_nrmse", "held_out_ratio", "covers"} <= set(summary)


def test_boundary_point_intervals_of_the_flutter_velocity(tmp_path):
    """A boundary point (the section at Mach 2, tests/test_boundary's [boundary]) with noise in its
    training.csv: the flutter density's and velocity's delta intervals agree with Monte Carlo to 20%,
    the flutter speed index's and frequency ratio's are the velocity's and its frequency's scaled."""
    import csv as csv_module
    from test_boundary import BOUNDARY
    from aeroarma.boundary.procedure import boundary_point, identify_point
    folder = tmp_path / "case"
    folder.mkdir()
    (folder / "case.toml").write_text((CASE / "case.toml").read_text() + BOUNDARY)
    case = load_case(folder)
    point_dir = tmp_path / "mach_2"
    identification = identify_point(case, 2.0, point_dir)
    path = point_dir / "training.csv"
    rows = list(csv_module.reader(path.open()))
    table = np.array(rows[1:], dtype=float)
    forces = table[:, 4:6]
    table[:, 4:6] = forces + NOISE * forces.std(axis=0) * np.random.default_rng(5).standard_normal(forces.shape)
    with path.open("w", newline="") as f:
        csv_module.writer(f).writerows([rows[0]] + [[f"{v:.12g}" for v in row] for row in table])
    point = boundary_point(case, 2.0, point_dir, identification, tm=False)
    for key in ("flutter_density_interval", "flutter_velocity_interval", "flutter_frequency_interval"):
        entry = point[key]
        width, mc = np.diff(entry["delta"])[0], np.diff(entry["monte_carlo"])[0]
        assert entry["delta"][0] < entry["root"] < entry["delta"][1] and abs(mc / width - 1) < 0.2, (key, entry)
    velocity, index = point["flutter_velocity_interval"], point["flutter_speed_index_interval"]
    assert velocity["value"] == point["flutter_velocity"] and 1e-4 < np.diff(velocity["delta"])[0] / velocity["value"] < 0.1
    assert np.allclose(np.array(index["delta"]) / np.array(velocity["delta"]), index["value"] / velocity["value"], rtol=1e-12)
    assert point["uncertainty"]["parameters"]["dof"] > 0
