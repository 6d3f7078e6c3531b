"""The identification without a second run: k-fold over contiguous segments of the training
response (identification.arx), its folds and their check, and the [identification] keys f0,
evaluation and folds."""

from pathlib import Path

import numpy as np
import pytest

from aeroarma.case import load_case
from aeroarma.errors import CaseError
from aeroarma.identification.arx import (ArxModel, contiguous_folds, cross_validated_orders, excitation_outside,
                                         fewest_folds, fit_arx, held_out_prediction, search_orders)
from aeroarma.identification.signals import training_signals

CASE = Path(__file__).parents[1] / "models" / "typical_section"


def second_order(radius=0.9, frequency=0.15, gain=1.0):
    """A single-input single-output ARX of order (2, 2): a lightly damped resonance."""
    a1, a2 = 2 * radius * np.cos(2 * np.pi * frequency), -radius**2
    return ArxModel(np.array([[[a1]], [[a2]]]), gain * np.array([[[1.0]], [[0.5]]]))


def multistep_input(seed, steps=600):
    """Steps of random lengths and signs, as the multisteps: every segment excites the system."""
    rng = np.random.default_rng(seed)
    lengths = rng.integers(1, 12, size=steps)
    return np.repeat(rng.choice((-1.0, 1.0), size=steps), lengths)[:steps, None]


def test_contiguous_folds_cover_every_sample_once_in_near_equal_blocks():
    folds = contiguous_folds([7, 10, 3], 4)
    covered = {r: np.zeros(n, int) for r, n in enumerate([7, 10, 3])}
    for fold in folds:
        for r, a, b in fold:
            covered[r][a:b] += 1
    assert all(np.all(c == 1) for c in covered.values())
    sizes = [sum(b - a for _, a, b in fold) for fold in folds]
    assert sizes == [5, 5, 5, 5]
    assert folds[1] == [(0, 5, 7), (1, 0, 3)]  # a block across the end of a run is two segments
    with pytest.raises(ValueError, match="k = 21 folds of 20 samples"):
        contiguous_folds([7, 10, 3], 21)


def test_a_segment_simulated_from_its_measured_history_continues_the_run():
    model = second_order()
    u = multistep_input(1, 200)
    y = model.simulate(u)
    np.testing.assert_allclose(model.simulate(u[120:], u[:120], y[:120]), y[120:], rtol=0, atol=1e-12)
    # without the history it starts from rest: not the run's continuation
    assert np.abs(model.simulate(u[120:]) - y[120:]).max() > 1e-3


def test_kfold_recovers_a_known_arx_order_from_noise_free_data_to_round_off():
    true = second_order()
    u = multistep_input(2)
    runs = [(u, true.simulate(u))]
    ranked = cross_validated_orders(runs, contiguous_folds([len(u)], 10), [1, 2, 3], [1, 2, 3])
    best = ranked[0]
    assert (best.na, best.nb) == (2, 2) and best.stable
    assert best.evaluation_nrmse < 1e-12  # the held-out segments predicted to round-off
    np.testing.assert_allclose(best.fit.model.A, true.A, atol=1e-10)  # the final fit is on all the data
    too_small = [c for c in ranked if c.na < 2 or c.nb < 2]
    assert min(c.evaluation_nrmse for c in too_small) > 1e-2


def test_held_out_segments_are_predicted_by_fits_that_did_not_see_them():
    true = second_order()
    u = multistep_input(3, 300)
    clean = true.simulate(u)
    y = clean.copy()
    y[150:160] += 5.0  # corrupt one fold's samples: the other folds' fits use them and go wrong
    predicted = held_out_prediction([(u, y)], 2, 2, contiguous_folds([300], 30))[0]
    # the fit without the fold (and without the rows after it whose regressors reach into it) is
    # the true system, so it predicts the clean continuation from the clean history before it
    np.testing.assert_allclose(predicted[150:160], clean[150:160], rtol=0, atol=1e-9)
    assert np.abs(predicted[:150] - y[:150]).max() > 1e-2


def test_kfold_error_with_unmodelled_dynamics_is_close_to_a_separate_run_s():
    # a fast resonance the candidate orders cannot hold, with a lag: low orders fit only the rest
    slow, fast = second_order(0.95, 0.03), second_order(0.8, 0.3, gain=0.3)
    u_train, u_eval = multistep_input(4, 1200), multistep_input(5, 1200)
    simulate = lambda u: slow.simulate(u) + fast.simulate(np.roll(u, 3, axis=0) * (np.arange(len(u)) >= 3)[:, None])  # noqa: E731
    training, evaluation = [(u_train, simulate(u_train))], [(u_eval, simulate(u_eval))]
    orders = ([1, 2], [1, 2, 3])
    kfold = cross_validated_orders(training, contiguous_folds([1200], 10), *orders)[0]
    separate = search_orders(training, evaluation, *orders)[0]
    assert (kfold.na, kfold.nb) == (separate.na, separate.nb)
    assert 0.005 < separate.evaluation_nrmse < 0.5  # the unmodelled part is visible
    assert abs(kfold.evaluation_nrmse - separate.evaluation_nrmse) < 0.25 * separate.evaluation_nrmse


def test_staggered_multisteps_need_enough_folds_to_keep_each_mode_in_every_fit():
    q = training_signals(2, "3211", 10, [0.005, 0.005], "staggered", tail_steps=100)  # the typical sections'
    assert excitation_outside([q], contiguous_folds([len(q)], 4)).min() == 0.0  # fold 1 holds mode 1's multistep
    assert fewest_folds([q], 0.5, 2) == 9 and fewest_folds([q], 0.5, 10) == 10  # 9 keeps exactly half
    uncorrelated = training_signals(2, "3211", 10, [0.005, 0.005], "uncorrelated", tail_steps=100)
    assert fewest_folds([uncorrelated], 0.5, 2) < 10
    # with the fold of mode 1's multistep left out the fit cannot know mode 1
    true = ArxModel(np.zeros((1, 2, 2)), np.array([np.eye(2), 0.5 * np.eye(2)]))
    runs = [(q, true.simulate(q))]
    assert fit_arx(runs, 1, 2).rank == 6
    rows = np.ones(len(q), bool)
    rows[:78] = False
    with pytest.warns(Warning, match="rank deficient"):
        assert fit_arx(runs, 1, 2, rows=[rows]).rank < 6


def case_text(**identification):
    text = (CASE / "case.toml").read_text()
    lines = "".join(f"{k} = {v}\n" for k, v in identification.items())
    return text.replace("max_nrmse = 0.01\n", "max_nrmse = 0.01\n" + lines)


@pytest.mark.parametrize("key, value, message", [
    ("f0", '"flat"', r"\[identification\] f0 = 'flat' must be one of 'steady', 'clamped'"),
    ("evaluation", '"tail"', r"\[identification\] evaluation = 'tail' must be one of 'kfold', 'separate'"),
    ("folds", "1", r"\[identification\] folds = 1 must be in \[2, 1000\]"),
    ("folds", "true", r"\[identification\] folds = True must be an integer"),
    ("folds", "4", r"\[identification\] folds = 4: fold 1 holds 100% of coordinate 1's training excitation"),
    ("folds", "300", r"\[identification\] folds = 300 is more than half the 310 training samples"),
    ("evaluation", '"separate"', r"\[evaluation\] required key 'base_duration' is missing"),
])
def test_bad_identification_keys_are_refused_naming_the_key_and_value(tmp_path, key, value, message):
    (tmp_path / "case.toml").write_text(case_text(**{key: value}))
    with pytest.raises(CaseError, match=message):
        load_case(tmp_path)


def test_identification_keys_default_to_steady_f0_and_kfold_and_an_unused_evaluation_warns(tmp_path):
    case = load_case(CASE)
    assert {k: case["identification"][k] for k in ("f0", "evaluation", "folds")} == \
        {"f0": "steady", "evaluation": "kfold", "folds": None}
    assert case["evaluation"] is None and case.warnings == ()
    evaluation = '\n[evaluation]\nbase_duration = 0.006\namplitude = [0.004, 0.004]\n'
    (tmp_path / "case.toml").write_text(case_text() + evaluation)
    assert any("[evaluation] is not used" in w for w in load_case(tmp_path).warnings)
    (tmp_path / "case.toml").write_text(case_text(evaluation='"separate"', f0='"clamped"') + evaluation)
    case = load_case(tmp_path)
    assert case["evaluation"]["pattern"] == "753211" and case.warnings == ()
