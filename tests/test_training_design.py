"""Training signals that move every mode at once (identification.simultaneous), the designed signal's
D-optimal blocks (identification.design) and its run (aeroelastic.designed), and their case checks."""

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic import designed
from aeroarma.aeroelastic.model import make_model
from aeroarma.case import load_case
from aeroarma.errors import CaseError
from aeroarma.identification.design import candidate_blocks, choose_block, information_gain
from aeroarma.identification.signals import configured_signals, training_signals
from aeroarma.identification.simultaneous import (multisine_signals, pulse_signals, simultaneous_signals,
                                                 simultaneous_steps, walsh_signals)

CASE = Path(__file__).parents[1] / "models" / "typical_section"


def edited_case(tmp_path, training: str) -> Path:
    """models/typical_section with its [training] section's body replaced."""
    folder = tmp_path / "case"
    shutil.copytree(CASE, folder)
    path = folder / "case.toml"
    text = path.read_text()
    start = text.index("[training]")
    end = text.index("[identification]")
    path.write_text(text[:start] + "[training]\n" + training + "\n\n" + text[end:])
    return folder


def test_walsh_inputs_are_orthogonal_two_level_and_without_offset():
    signals = walsh_signals(4, 3, np.array([1.0, 2.0, 0.5, 0.1]), periods=2, tail_steps=5)
    excited = signals[:-5]
    assert signals.shape == (2 * 8 * 3 + 5, 4) and not signals[-5:].any()
    gram = excited.T @ excited
    assert np.allclose(gram - np.diag(np.diag(gram)), 0.0, atol=1e-12)  # orthogonal over the periods
    assert np.allclose(excited.sum(axis=0), 0.0)  # Walsh function 0 (a static offset) is not used
    for column, amplitude in zip(excited.T, (1.0, 2.0, 0.5, 0.1)):
        assert set(np.abs(column)) == {amplitude}


def test_multisines_are_orthogonal_band_limited_on_disjoint_harmonics_at_their_peak():
    dt, period, band = 2.5e-4, 400, 100.0  # T = 0.1 s: harmonics every 10 Hz
    signals = multisine_signals(3, period, dt, band, np.array([1e-4, 2e-4, 3e-4]))
    gram = signals.T @ signals
    assert np.abs(gram - np.diag(np.diag(gram))).max() < 1e-12 * np.diag(gram).max()
    assert np.allclose(np.abs(signals).max(axis=0), [1e-4, 2e-4, 3e-4], rtol=0, atol=1e-18)
    spectrum = np.abs(np.fft.rfft(signals, axis=0))
    lines = [set(np.flatnonzero(spectrum[:, i] > 1e-9 * spectrum[:, i].max())) for i in range(3)]
    assert lines == [{1, 4, 7, 10}, {2, 5, 8}, {3, 6, 9}]  # k / T, dealt out in turn, up to 100 Hz
    with pytest.raises(ValueError, match="holds 2 harmonics of the period 0.1 s, fewer than the 3 modes"):
        multisine_signals(3, period, dt, 25.0, np.ones(3))


@pytest.mark.parametrize("width", [2, 3, 5, 10])
def test_pulses_are_apart_and_reach_their_amplitude(width):
    signals = pulse_signals(3, width, np.array([1.0, 2.0, 3.0]), tail_steps=4)
    assert signals.shape == (5 * width + 4, 3)
    active = [set(np.flatnonzero(signals[:, i])) for i in range(3)]
    assert not (active[0] & active[1]) and not (active[1] & active[2])
    assert np.allclose(signals.max(axis=0), [1.0, 2.0, 3.0], rtol=1e-15)
    assert len(active[0]) == width  # no sample of the pulse is a zero end


def test_the_uncorrelated_arrangement_draws_as_before():
    """The blocks' draws moved into signals.random_block: the signal is the one of db34a55 (its sha256,
    and the equality over patterns, mode counts and seeds checked against that commit's module)."""
    signal = training_signals(4, "3211", 5, [1e-4] * 4, "uncorrelated", tail_steps=10, seed=3)
    assert hashlib.sha256(signal.tobytes()).hexdigest() == (
        "e78dabf0d63c8d78f76ada79b3c843ef053442f3f15bdfc8620ce1614c14e26a")


@pytest.mark.parametrize("config", [
    {"pattern": "walsh", "base_duration": 0.003, "periods": 2, "tail_duration": 0.005},
    {"pattern": "multisine", "base_duration": 0.1, "periods": 3, "band_hz": 60.0, "tail_duration": 0.0},
    {"pattern": "pulses", "base_duration": 0.001, "tail_duration": 0.004},
])
@pytest.mark.parametrize("n_modes", [1, 3, 4])
def test_simultaneous_lengths_are_counted_as_the_signals_are_built(config, n_modes):
    built = simultaneous_signals(config, n_modes, 1e-3, np.ones(n_modes))
    assert simultaneous_steps(config, n_modes, 1e-3) == len(built)


def test_multistep_patterns_are_built_as_before():
    config = {"pattern": "3211", "base_duration": 0.01, "amplitude": [0.005, 0.005], "arrangement": "staggered",
              "tail_duration": 0.1, "seed": 0}
    built = configured_signals(config, 2, 1e-3)[0]
    assert np.array_equal(built, training_signals(2, "3211", 10, [0.005, 0.005], "staggered", tail_steps=100))


def test_the_d_optimal_block_adds_the_most_information():
    rng = np.random.default_rng(3)
    blocks = candidate_blocks(2, (3, 2, 1, 1), 2, np.array([1.0, 1.0]), 6, rng)
    assert len(blocks) == 7 and not blocks[-1].any()  # the last candidate lets the response ring
    q, y = np.zeros((0, 2)), np.zeros((0, 2))
    chosen, score = choose_block(q, y, blocks, None, 1, 3)
    assert chosen != len(blocks) - 1  # zeros carry no information from rest
    assert score == max(information_gain(q, y, b, None, 1, 3) for b in blocks) > -np.inf


def test_a_designed_run_on_piston_theory_is_short_and_gives_the_staggered_surrogate(tmp_path):
    """Noise-free piston theory: the first evaluation's interval is rounding-wide, so the run stops at one
    block (70 steps, against the staggered 3211's 310), and its surrogate's flutter density is the
    staggered one's to 1e-9."""
    from aeroarma.aeroelastic.flutter import flutter_study
    folder = edited_case(tmp_path, 'pattern = "designed"\nbase_duration = 0.01\namplitude = [0.005, 0.005]\n'
                                   'max_duration = 0.5')
    study = flutter_study(load_case(folder), tmp_path / "run")
    assert study.result["steps"]["identification"] == 70
    assert abs(study.result["flutter_density"]["arma"] / 0.8237230638042 - 1) < 1e-9
    assert study.result["relative_error"]["arma"] == pytest.approx(-0.00584, abs=5e-5)  # the step's bias


def noisy_piston(model, sigma: float, seed: int):
    """A stand-in for run_driven: piston theory's forces at rho_hat plus white noise of sigma [N]."""
    E, D = model.exact_aero
    rng = np.random.default_rng(seed)
    rho = model.case["flow"]["training_density"]

    def run(aero, q, qdot, dt, start_time=0.0, progress=None, checkpoint=None):
        return rho * (q @ E.T + qdot @ D.T) + sigma * rng.standard_normal(q.shape)
    return run


@pytest.mark.parametrize("bound, blocks", [(0.005, 1), (0.003, 3)])
def test_the_designed_run_stops_at_the_first_block_that_meets_the_bound(monkeypatch, bound, blocks):
    """With noise in the forces, the interval narrows block by block; the run stops at the first block
    whose half-width is within the bound (a tighter bound: more blocks)."""
    model = make_model(load_case(CASE))
    monkeypatch.setattr(designed, "run_driven", noisy_piston(model, 5.0, seed=5))
    monkeypatch.setattr(designed, "progress_bar", lambda label, unit: None)
    config = dict(model.case["training"], pattern="designed", block_pattern="3211", candidates=4,
                  interval_bound=bound, max_duration=1.0)
    q, fa, design = designed.designed_run(model, None, config, model.case["flow"]["training_density"], np.zeros(2))
    widths = [row["half_width"] for row in design]
    assert len(design) == blocks and len(q) == 70 * blocks
    assert widths[-1] <= bound and all(w > bound for w in widths[:-1])
    assert abs(design[-1]["flutter_density"] / 0.8237230638042 - 1) < 3 * widths[-1]


def test_a_max_duration_shorter_than_a_block_runs_the_cut_block(monkeypatch):
    model = make_model(load_case(CASE))
    monkeypatch.setattr(designed, "run_driven", noisy_piston(model, 5.0, seed=5))
    monkeypatch.setattr(designed, "progress_bar", lambda label, unit: None)
    config = dict(model.case["training"], pattern="designed", block_pattern="3211", candidates=4, base_duration=0.02,
                  interval_bound=0.5, max_duration=0.06)
    q, _, design = designed.designed_run(model, None, config, model.case["flow"]["training_density"], np.zeros(2))
    assert len(q) == 60 and [row["steps"] for row in design] == [60] and "half_width" in design[0]


def test_the_designed_run_ends_at_max_duration_when_the_bound_is_not_met(monkeypatch, caplog):
    model = make_model(load_case(CASE))
    monkeypatch.setattr(designed, "run_driven", noisy_piston(model, 5.0, seed=5))
    monkeypatch.setattr(designed, "progress_bar", lambda label, unit: None)
    config = dict(model.case["training"], pattern="designed", block_pattern="3211", candidates=4,
                  interval_bound=1e-6, max_duration=0.15)
    q, _, design = designed.designed_run(model, None, config, model.case["flow"]["training_density"], np.zeros(2))
    assert len(q) == 150 and [row["steps"] for row in design] == [70, 140, 150]  # the last block cut to fit
    assert "max_duration = 0.15 s reached" in caplog.text


@pytest.mark.parametrize("training, message", [
    ('pattern = "designed"\nbase_duration = 0.01\namplitude = [0.005, 0.005]',
     'pattern = "designed" needs max_duration'),
    ('pattern = "designed"\nbase_duration = 0.01\namplitude = [0.005, 0.005]\nmax_duration = 0.01',
     "max_duration = 0.01 s holds 10 samples at [time] dt = 0.001 s, fewer than twice the 12 unknowns"),
    ('pattern = "multisine"\nbase_duration = 0.1\namplitude = [0.005, 0.005]', 'needs band_hz'),
    ('pattern = "multisine"\nbase_duration = 0.1\nband_hz = 15\namplitude = [0.005, 0.005]',
     "band_hz = 15 Hz holds 1 harmonics of the period 0.1 s, fewer than the 2 modes"),
    ('pattern = "walsh"\nbase_duration = 0.001\namplitude = [0.005, 0.005]',
     "gives 4 samples at [time] dt = 0.001 s, fewer than twice the 12 unknowns"),
])
def test_signals_that_cannot_be_run_are_refused_with_their_numbers(tmp_path, training, message):
    with pytest.raises(CaseError, match="case.toml") as error:
        load_case(edited_case(tmp_path, training))
    assert message in str(error.value)


def test_folds_the_designed_run_cannot_have_are_refused(tmp_path):
    folder = edited_case(tmp_path, 'pattern = "designed"\nbase_duration = 0.01\namplitude = [0.005, 0.005]\n'
                                   'max_duration = 0.5')
    path = folder / "case.toml"
    path.write_text(path.read_text().replace("max_nrmse = 0.01", "max_nrmse = 0.01\nfolds = 13"))
    with pytest.raises(CaseError, match="folds = 13 is more than half the 24 samples"):
        load_case(folder)


def test_keys_a_pattern_does_not_read_are_warned(tmp_path):
    folder = edited_case(tmp_path, 'pattern = "walsh"\nbase_duration = 0.01\namplitude = [0.005, 0.005]\n'
                                   'arrangement = "uncorrelated"\ntail_duration = 0.05')
    warnings = load_case(folder).warnings
    assert any("[training] arrangement = 'uncorrelated' is not used by pattern = 'walsh'" in w for w in warnings)
    assert not any("tail_duration" in w for w in warnings)


def test_a_designed_held_out_run_is_refused(tmp_path):
    folder = edited_case(tmp_path, 'pattern = "3211"\nbase_duration = 0.01\namplitude = [0.005, 0.005]')
    path = folder / "case.toml"
    path.write_text(path.read_text().replace("max_nrmse = 0.01", 'max_nrmse = 0.01\nevaluation = "separate"') +
                    '\n[evaluation]\npattern = "designed"\nbase_duration = 0.01\namplitude = [0.005, 0.005]\n'
                    'max_duration = 0.5\n')
    with pytest.raises(CaseError, match=r'\[evaluation\] pattern = "designed"'):
        load_case(folder)


def test_given_folds_are_held_to_the_excitation_rule_as_the_run_grows():
    """A designed run's [identification] folds are judged on the signal so far: while a fold would leave
    a fit without one input's excitation the count is not usable (None), and it is once that input is
    excited throughout."""
    rng = np.random.default_rng(0)
    q = rng.standard_normal((400, 2))
    q[100:, 1] = 0.0  # the second input moves only in the first quarter: 4 folds leave one fit without it
    assert designed.design_folds(q, {"folds": 4}) is None
    q[100:, 1] = rng.standard_normal(300)
    assert designed.design_folds(q, {"folds": 4}) == 4
    assert designed.design_folds(q[:6], {"folds": 4}) is None  # more folds than half the samples
