"""Tests of aeroarma.identification.signals: multistep training inputs and BDF2 velocities."""

import numpy as np
import pytest

from aeroarma.identification.signals import (MULTISTEP_PATTERNS, bdf2_velocity, multistep, per_mode_signals,
                              training_signals)


def runs_of(signal):
    """(value, length) of each run of equal consecutive samples."""
    edges = np.flatnonzero(np.diff(signal)) + 1
    starts = np.concatenate([[0], edges])
    lengths = np.diff(np.concatenate([starts, [signal.size]]))
    return [(signal[s], n) for s, n in zip(starts, lengths)]


def max_cross_correlation(signals, max_lag):
    """Largest |sum_k a(k) b(k+lag)| / (|a| |b|) over column pairs and |lag| <= max_lag."""
    worst = 0.0
    n_modes = signals.shape[1]
    for i in range(n_modes):
        for j in range(i + 1, n_modes):
            a, b = signals[:, i], signals[:, j]
            c = np.correlate(a, b, "full") / np.sqrt((a @ a) * (b @ b))
            zero = a.size - 1
            worst = max(worst, np.abs(c[zero - max_lag:zero + max_lag + 1]).max())
    return worst


@pytest.mark.parametrize("name", ["3211", "753211"])
def test_multistep_durations_and_alternating_signs(name):
    base = 4
    signal = multistep(name, base, amplitude=0.5)
    steps = runs_of(signal)
    assert [n for _, n in steps] == [d * base for d in MULTISTEP_PATTERNS[name]]
    assert [v for v, _ in steps] == [0.5 * (-1) ** j for j in range(len(steps))]


def test_variable_amplitude_753211_with_start_and_padding():
    relative = (1.0, 0.8, 0.6, 0.5, 0.4, 0.3)
    signal = multistep("753211", 2, amplitude=2.0, n_steps=60, start=5, amplitudes=relative)
    assert signal.shape == (60,)
    assert np.all(signal[:5] == 0) and np.all(signal[5 + 19 * 2:] == 0)
    steps = runs_of(signal[5:5 + 38])
    assert [n for _, n in steps] == [14, 10, 6, 4, 2, 2]
    np.testing.assert_allclose([v for v, _ in steps],
                               [2.0 * r * (-1) ** j for j, r in enumerate(relative)],
                               rtol=0, atol=0)


def test_explicit_pattern_tuple():
    assert runs_of(multistep((2, 1), 3)) == [(1.0, 6), (-1.0, 3)]


@pytest.mark.parametrize("kwargs, word", [
    (dict(pattern="321", base_steps=2), "pattern"),
    (dict(pattern=(3, 0), base_steps=2), "pattern"),
    (dict(pattern="3211", base_steps=0), "base_steps"),
    (dict(pattern="3211", base_steps=2, n_steps=10), "n_steps=10"),
    (dict(pattern="3211", base_steps=2, start=-1), "start"),
    (dict(pattern="3211", base_steps=2, amplitude=np.nan), "amplitude"),
    (dict(pattern="3211", base_steps=2, amplitudes=(1, 2)), "amplitudes"),
])
def test_multistep_rejects_bad_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        multistep(**kwargs)


def test_staggered_modes_do_not_overlap():
    base, pattern_steps = 3, 7 * 3
    signals = training_signals(3, "3211", base, amplitude=(1.0, 2.0, 3.0), tail_steps=10)
    assert signals.shape == (3 * pattern_steps + 2 * pattern_steps + 10, 3)
    active = signals != 0
    assert not np.any(active.sum(axis=1) > 1)
    first = [np.flatnonzero(active[:, i])[0] for i in range(3)]
    last = [np.flatnonzero(active[:, i])[-1] for i in range(3)]
    assert first == [0, 2 * pattern_steps, 4 * pattern_steps]
    assert all(first[i + 1] - last[i] - 1 == pattern_steps for i in range(2))  # default gap
    assert [np.abs(signals[:, i]).max() for i in range(3)] == [1.0, 2.0, 3.0]
    assert np.all(signals[-10:] == 0)
    gapless = training_signals(2, "3211", base, 1.0, gap_steps=0)
    assert gapless.shape == (2 * pattern_steps, 2) and not np.any(np.all(gapless != 0, axis=1))


def test_uncorrelated_modes_have_small_cross_correlation():
    pattern_steps = 7 * 5
    short = training_signals(3, "3211", 5, 1.0, arrangement="uncorrelated", seed=0)
    long = training_signals(3, "3211", 5, 1.0, arrangement="uncorrelated", seed=0, n_blocks=100)
    # Default: as long as the staggered run (5 blocks); measured 0.31 at |lag| <= one pattern.
    assert short.shape == (5 * pattern_steps, 3)
    assert max_cross_correlation(short, pattern_steps) < 0.35
    # 100 blocks: measured 0.113 over |lag| <= 35 and 0.057 at lag 0.
    assert long.shape == (100 * pattern_steps, 3)
    assert max_cross_correlation(long, pattern_steps) < 0.12
    assert max_cross_correlation(long, 0) < 0.06
    # Steps of amplitude 1 that change only at whole base units (5 samples).
    assert np.all(np.abs(long) == 1.0)
    assert np.all(long.reshape(-1, 5, 3) == long[::5][:, None, :])
    # Seeded: same seed, same signals; other seed, other signals.
    again = training_signals(3, "3211", 5, 1.0, "uncorrelated", seed=0)
    np.testing.assert_array_equal(short, again)
    assert not np.array_equal(short, training_signals(3, "3211", 5, 1.0, "uncorrelated", seed=1))


def test_per_mode_arrangement_points_to_per_mode_signals():
    with pytest.raises(ValueError, match="per_mode_signals"):
        training_signals(3, "3211", 2, 1.0, arrangement="per_mode")
    with pytest.raises(ValueError, match="arrangement"):
        training_signals(3, "3211", 2, 1.0, arrangement="diagonal")
    with pytest.raises(ValueError, match="amplitude"):
        training_signals(3, "3211", 2, (1.0, 2.0))


def test_per_mode_signals_excite_one_column_each():
    runs = per_mode_signals(3, "753211", 2, (0.1, 0.2, 0.3), tail_steps=7)
    assert len(runs) == 3
    for i, run in enumerate(runs):
        assert run.shape == (19 * 2 + 7, 3)
        others = np.delete(run, i, axis=1)
        assert np.all(others == 0)
        np.testing.assert_array_equal(run[:, i], multistep("753211", 2, (0.1, 0.2, 0.3)[i],
                                                           n_steps=45))


def test_bdf2_velocity_is_exact_on_a_quadratic():
    dt = 0.01
    t = dt * np.arange(200)
    q = 0.3 + 2.0 * t - 4.0 * t ** 2
    qdot = bdf2_velocity(q, dt)
    assert np.max(np.abs(qdot[2:] - (2.0 - 8.0 * t[2:]))) < 1e-12
    # Zero history before the first sample: the run starts from rest.
    np.testing.assert_allclose(qdot[:2], [3 * q[0] / (2 * dt), (3 * q[1] - 4 * q[0]) / (2 * dt)],
                               rtol=1e-15)


def test_bdf2_velocity_on_several_modes():
    dt = 0.01
    t = dt * np.arange(50)
    q = np.column_stack([t ** 2, -3 * t, np.ones_like(t)])
    qdot = bdf2_velocity(q, dt)
    assert qdot.shape == q.shape
    exact = np.column_stack([2 * t, -3 * np.ones_like(t), np.zeros_like(t)])
    assert np.max(np.abs(qdot[2:] - exact[2:])) < 1e-12
    np.testing.assert_array_equal(qdot[:, 0], bdf2_velocity(q[:, 0], dt))
    with pytest.raises(ValueError, match="dt"):
        bdf2_velocity(q, 0.0)
    with pytest.raises(ValueError, match="shape"):
        bdf2_velocity(np.zeros((2, 2, 2)), dt)
