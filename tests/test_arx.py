"""Tests of aeroarma.identification.arx: least-squares ARX fit, its state space, and the order search."""

import numpy as np
import pytest

from aeroarma.identification import arx
from aeroarma.identification.arx import (ArxModel, OrderCandidate, RankDeficientWarning, fit_arx, nrmse,
                          search_orders)
from aeroarma.identification.signals import training_signals


def random_stable_model(na, nb, n_in, n_out, seed, radius=0.9):
    """Random ARX whose output poles lie inside |z| = radius."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((na, n_out, n_out))
    B = rng.standard_normal((nb, n_out, n_in))
    if na:
        rho = ArxModel(A, B[:1]).spectral_radius  # nb = 1: the poles of the A part alone
        # Scaling A_i by c**i scales every root of det(z^na I - sum A_i z^(na-i)) by c.
        A = A * (radius / rho) ** np.arange(1, na + 1)[:, None, None]
    return ArxModel(A, B)


def direct_recursion(model, u):
    """y(k) = sum A_i y(k-i) + sum B_i u(k-i), term by term, from rest."""
    y = np.zeros((len(u), model.n_out))
    for k in range(len(u)):
        for i in range(1, model.na + 1):
            if k - i >= 0:
                y[k] += model.A[i - 1] @ y[k - i]
        for i in range(model.nb):
            if k - i >= 0:
                y[k] += model.B[i] @ u[k - i]
    return y


def simulate_state_space(G, H, C, D, u):
    x = np.zeros(G.shape[0])
    y = np.zeros((len(u), C.shape[0]))
    for k, uk in enumerate(u):
        y[k] = C @ x + D @ uk
        x = G @ x + H @ uk
    return y


def coefficient_error(fitted, true):
    """max |coefficient error| / max |coefficient|, over A and B together."""
    error = max(np.abs(fitted.A - true.A).max(initial=0), np.abs(fitted.B - true.B).max())
    return error / max(np.abs(true.A).max(initial=0), np.abs(true.B).max())


@pytest.mark.parametrize("input_kind", ["white_noise", "multistep"])
def test_fit_recovers_known_3x3_model(input_kind):
    true = random_stable_model(na=3, nb=3, n_in=3, n_out=3, seed=1)
    if input_kind == "white_noise":
        u = np.random.default_rng(2).standard_normal((600, 3))
    else:
        u = training_signals(3, "3211", 3, (1.0, 0.5, 2.0), tail_steps=40)
    y = direct_recursion(true, u)
    fit = fit_arx([(u, y)], 3, 3)
    # Measured: 1.7e-15 (white noise, condition 41), 2.0e-15 (staggered 3211, condition 79).
    assert coefficient_error(fit.model, true) < 1e-8
    assert fit.rank == fit.n_params == 18 and fit.n_rows == len(u)
    assert np.all(fit.residual_rms < 1e-12)


def test_fit_recovers_fir_model_from_several_runs():
    true = random_stable_model(na=0, nb=4, n_in=2, n_out=3, seed=3)
    rng = np.random.default_rng(4)
    runs = [(u, direct_recursion(true, u)) for u in (rng.standard_normal((n, 2)) for n in (30, 50))]
    fit = fit_arx(runs, 0, 4)
    assert fit.model.A.shape == (0, 3, 3) and fit.n_rows == 80
    assert coefficient_error(fit.model, true) < 1e-8  # measured 1.1e-15


def test_fit_is_independent_of_channel_units():
    # Forces ~1e4 and displacements ~1e-3, as in SI aeroelastic data.
    true = random_stable_model(na=2, nb=2, n_in=2, n_out=2, seed=5)
    u = 1e-3 * np.random.default_rng(6).standard_normal((300, 2))
    y = 1e7 * direct_recursion(true, u)
    fit = fit_arx([(u, y)], 2, 2)
    np.testing.assert_allclose(fit.model.A, true.A, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fit.model.B, 1e7 * true.B, rtol=1e-10)


def test_single_channel_runs_may_be_one_dimensional():
    true = ArxModel(A=[[[0.5]], [[-0.2]]], B=[[[1.0]], [[0.3]]])
    u = np.random.default_rng(7).standard_normal(100)
    y = true.simulate(u)[:, 0]
    fit = fit_arx([(u, y)], 2, 2)
    np.testing.assert_allclose(fit.model.A.ravel(), [0.5, -0.2], atol=1e-12)
    np.testing.assert_allclose(fit.model.B.ravel(), [1.0, 0.3], atol=1e-12)


@pytest.mark.parametrize("na, nb", [(0, 1), (0, 3), (2, 1), (3, 3)])
def test_state_space_matches_simulate_and_recursion(na, nb):
    model = random_stable_model(na, nb, n_in=2, n_out=3, seed=10 * na + nb)
    G, H, C, D = model.state_space()
    n = 3 * na + 2 * (nb - 1)
    assert model.n_states == n
    assert (G.shape, H.shape, C.shape, D.shape) == ((n, n), (n, 2), (3, n), (3, 2))
    u = np.random.default_rng(8).standard_normal((80, 2))
    reference = direct_recursion(model, u)
    assert np.max(np.abs(simulate_state_space(G, H, C, D, u) - reference)) < 1e-12
    assert np.max(np.abs(model.simulate(u) - reference)) < 1e-12


def test_state_space_blocks():
    model = random_stable_model(2, 3, n_in=1, n_out=2, seed=9)
    G, H, C, D = model.state_space()
    A1, A2 = model.A
    B0, B1, B2 = model.B
    np.testing.assert_array_equal(C, np.hstack([A1, A2, B1, B2]))
    np.testing.assert_array_equal(D, B0)
    np.testing.assert_array_equal(G[:2], C)
    np.testing.assert_array_equal(G[2:4], np.hstack([np.eye(2), np.zeros((2, 4))]))  # y(k-1)
    np.testing.assert_array_equal(G[4], np.zeros(6))  # u(k-1) comes from H
    np.testing.assert_array_equal(G[5], [0, 0, 0, 0, 1, 0])  # u(k-2) <- u(k-1)
    np.testing.assert_array_equal(H.ravel(), np.concatenate([B0.ravel(), [0, 0, 1, 0]]))


def test_model_repr_and_shape_checks():
    model = random_stable_model(2, 2, n_in=1, n_out=2, seed=11)
    assert repr(model).startswith("ArxModel(na=2, nb=2, n_in=1, n_out=2, n_states=5")
    with pytest.raises(ValueError, match="A must have shape"):
        ArxModel(np.zeros((1, 2, 3)), np.zeros((1, 2, 1)))
    with pytest.raises(ValueError, match="B must have shape"):
        ArxModel(np.zeros((0, 2, 2)), np.zeros((0, 2, 1)))
    with pytest.raises(ValueError, match="n_in=1"):
        model.simulate(np.zeros((5, 2)))


def test_nrmse_definition():
    t = np.linspace(0, 1, 101)
    reference = np.column_stack([np.sin(2 * np.pi * t), 1 + t])
    assert nrmse(reference, reference) == 0.0
    assert nrmse(np.zeros_like(reference), reference) == pytest.approx(1.0)
    assert nrmse(1.1 * reference, reference) == pytest.approx(0.1)
    assert nrmse(1e5 * 1.1 * reference, 1e5 * reference) == pytest.approx(0.1)  # unit-free
    # Not mean-removed: an error of 0.01 on a reference of constant level 1 is 1%.
    assert nrmse(np.full(10, 1.01), np.ones(10)) == pytest.approx(0.01)
    with pytest.raises(ValueError, match="identically zero"):
        nrmse(np.ones(4), np.zeros(4))
    with pytest.raises(ValueError, match="shape"):
        nrmse(np.ones(4), np.ones(5))
    with pytest.raises(ValueError, match="predicted contains NaN"):
        nrmse(np.array([1.0, np.nan]), np.ones(2))


def two_by_two_data(seed=12):
    true = random_stable_model(na=2, nb=2, n_in=2, n_out=2, seed=seed)
    u_train = np.random.default_rng(seed).standard_normal((400, 2))
    u_eval = training_signals(2, "753211", 2, (1.0, -0.5), arrangement="uncorrelated", seed=3,
                              tail_steps=30)
    return true, [(u_train, true.simulate(u_train))], [(u_eval, true.simulate(u_eval))]


def test_search_orders_finds_the_true_order_first():
    true, training, evaluation = two_by_two_data()
    ranked = search_orders(training, evaluation, na_values=range(4), nb_values=range(1, 4))
    assert len(ranked) == 12
    best = ranked[0]
    assert (best.na, best.nb) == (2, 2) and best.stable
    assert best.evaluation_nrmse < 1e-8  # measured 1.1e-15
    assert coefficient_error(best.fit.model, true) < 1e-8
    assert repr(best).startswith("OrderCandidate(na=2, nb=2, n_states=6, evaluation_nrmse=")
    # Too small orders cannot reproduce the evaluation run.
    too_small = [c for c in ranked if c.na < 2 or c.nb < 2]
    assert min(c.evaluation_nrmse for c in too_small) > 1e-3
    # Orders that contain the true one also predict it (some are rank deficient).
    containing = [c for c in ranked if c.na >= 2 and c.nb >= 2]
    assert all(c.evaluation_nrmse < 1e-8 for c in containing)
    assert any(c.fit.rank < c.fit.n_params for c in containing)


def test_ranking_prefers_stable_then_error_then_fewer_states():
    _, training, _ = two_by_two_data()
    fits = {(na, nb): fit_arx(training, na, nb) for na, nb in [(1, 1), (2, 2), (3, 2)]}

    def candidate(order, error, stable=True):
        return OrderCandidate(*order, fits[order], error, stable)

    ranked = arx._ranked([candidate((3, 2), 1e-12), candidate((2, 2), 5e-10),
                          candidate((1, 1), 1e-15, stable=False), candidate((1, 1), 0.2)])
    assert [(c.na, c.nb, c.stable) for c in ranked] == [(2, 2, True), (3, 2, True),
                                                        (1, 1, True), (1, 1, False)]


def test_rank_deficient_fit_warns():
    _, training, _ = two_by_two_data()
    with pytest.warns(RankDeficientWarning, match="rank deficient"):
        fit = fit_arx(training, 3, 3)
    assert fit.rank < fit.n_params == 12
    assert "rank=" in repr(fit) and "condition_number=" in repr(fit)


@pytest.mark.parametrize("runs, na, nb, message", [
    ([(np.zeros((10, 1)), np.zeros((9, 1)))], 1, 1, "10 samples but y has 9"),
    ([(np.ones((10, 1)), np.ones((10, 1)))], -1, 1, "na must be an integer >= 0, got -1"),
    ([(np.ones((10, 1)), np.ones((10, 1)))], 1, 0, "nb must be an integer >= 1, got 0"),
    ([(np.ones((10, 1)), np.ones((10, 1)))], 1.5, 1, "na must be an integer"),
    ([(np.array([1.0, np.nan]), np.ones(2))], 1, 1, r"runs\[0\] u contains NaN"),
    ([(np.ones((4, 2)), np.ones((4, 2)))], 2, 2, "too few samples: 4 rows for 8 unknowns"),
    ([(np.ones((9, 1)), np.ones((9, 1))), (np.ones((9, 2)), np.ones((9, 1)))], 1, 1,
     r"runs\[1\] has 2 inputs"),
    ((np.ones((10, 1)), np.ones((10, 1))), 1, 1, r"wrap one run as \[\(u, y\)\]"),
    ([], 1, 1, "non-empty list"),
])
def test_fit_rejects_bad_inputs(runs, na, nb, message):
    with pytest.raises(ValueError, match=message):
        fit_arx(runs, na, nb)


def test_search_rejects_mismatched_runs():
    _, training, evaluation = two_by_two_data()
    with pytest.raises(ValueError, match="evaluation_runs have"):
        search_orders(training, [(u[:, :1], y) for u, y in evaluation], [1], [1])
    with pytest.raises(ValueError, match="non-empty"):
        search_orders(training, evaluation, [], [1])
