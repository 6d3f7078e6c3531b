"""Matrix pencil identification against analytic damped responses."""

import re

import numpy as np
import pytest

from aeroarma.identification.damping import ModalEstimate, continuous_damping, dominant_modes, matrix_pencil

pytestmark = pytest.mark.filterwarnings("error")  # the estimator must run silently

DT = 1e-3
TIME = np.arange(2000) * DT  # 2 s
FREQ_HZ = np.array([10.0, 23.0])  # undamped natural frequencies
ZETA = np.array([0.02, 0.05])
PHASE = np.array([0.3, -1.1])
AMPLITUDES = np.array([[1.0, 0.8],  # channel 0: mode 1, mode 2
                       [0.5, 1.2]])  # channel 1


def damped_cosines(amplitude, freq_hz=FREQ_HZ, zeta=ZETA, phase=PHASE, t=TIME):
    """sum_j a_j exp(-zeta_j w_j t) cos(w_j sqrt(1 - zeta_j^2) t + phi_j)."""
    w = 2 * np.pi * np.asarray(freq_hz)[:, None]
    zeta = np.asarray(zeta)[:, None]
    wd = w * np.sqrt(1 - zeta**2)
    terms = np.exp(-zeta * w * t) * np.cos(wd * t + np.asarray(phase)[:, None])
    return np.asarray(amplitude) @ terms


def two_channel_response():
    return np.column_stack([damped_cosines(a) for a in AMPLITUDES])


# The identified frequency is |Im s| / (2 pi): the damped frequency.
DAMPED_FREQ_HZ = FREQ_HZ * np.sqrt(1 - ZETA**2)


def relative_errors(estimate):
    return (np.abs(estimate.frequency_hz / DAMPED_FREQ_HZ - 1),
            np.abs(estimate.damping_ratio / ZETA - 1))


def test_clean_two_modes_two_channels():
    estimate = matrix_pencil(two_channel_response(), DT)  # order from the singular values
    assert len(estimate) == 2
    freq_err, zeta_err = relative_errors(estimate)
    assert freq_err.max() <= 1e-6
    assert zeta_err.max() <= 1e-6
    # amplitude: norm over channels of each mode's cosine amplitude
    np.testing.assert_allclose(estimate.amplitude, np.linalg.norm(AMPLITUDES, axis=0), rtol=1e-6)
    np.testing.assert_allclose(np.abs(estimate.poles),
                               np.exp(-ZETA * 2 * np.pi * FREQ_HZ * DT), rtol=1e-9)


def test_single_channel_matches_multichannel():
    estimate = matrix_pencil(damped_cosines(AMPLITUDES[0]), DT, order=4)
    freq_err, zeta_err = relative_errors(estimate)
    assert max(freq_err.max(), zeta_err.max()) <= 1e-6
    np.testing.assert_allclose(estimate.amplitude, AMPLITUDES[0], rtol=1e-6)


@pytest.mark.parametrize("seed", range(5))
def test_noise_40db(seed):
    clean = two_channel_response()
    rng = np.random.default_rng(seed)
    noise_std = np.sqrt(np.mean(clean**2, axis=0) / 1e4)  # signal power / noise power = 1e4
    noisy = clean + noise_std * rng.standard_normal(clean.shape)
    freq_err, zeta_err = relative_errors(matrix_pencil(noisy, DT, order=4))
    assert freq_err.max() <= 0.02
    assert zeta_err.max() <= 0.02


def test_noise_automatic_order_then_dominant_modes():
    clean = two_channel_response()
    rng = np.random.default_rng(7)
    noisy = clean + 1e-2 * np.sqrt(np.mean(clean**2)) * rng.standard_normal(clean.shape)
    estimate = dominant_modes(matrix_pencil(noisy, DT), 2)
    freq_err, zeta_err = relative_errors(estimate)
    assert max(freq_err.max(), zeta_err.max()) <= 0.02


def test_growing_mode_has_negative_damping():
    zeta = np.array([-0.01, 0.03])
    y = damped_cosines([1.0, 0.5], zeta=zeta)
    estimate = matrix_pencil(y, DT, order=4)
    assert estimate.damping_ratio[0] < 0 < estimate.damping_ratio[1]
    np.testing.assert_allclose(estimate.damping_ratio, zeta, rtol=1e-6)


def test_real_pole_is_a_zero_frequency_mode():
    lag = 0.7 * np.exp(-40.0 * TIME)  # an aerodynamic lag state, s = -40
    y = damped_cosines([1.0, 0.0]) + lag
    estimate = matrix_pencil(y, DT, order=3)
    assert len(estimate) == 2
    np.testing.assert_allclose(estimate.frequency_hz, [0.0, DAMPED_FREQ_HZ[0]], atol=1e-9)
    np.testing.assert_allclose(estimate.damping_ratio, [1.0, ZETA[0]], rtol=1e-6)
    np.testing.assert_allclose(estimate.amplitude, [0.7, 1.0], rtol=1e-6)


def test_negative_real_pole_is_one_nyquist_mode():
    estimate = matrix_pencil((-0.9) ** np.arange(50), DT, order=1)
    assert len(estimate) == 1
    np.testing.assert_allclose(estimate.poles, [-0.9], rtol=1e-12)
    np.testing.assert_allclose(estimate.frequency_hz, [0.5 / DT], rtol=1e-12)
    assert 0 < estimate.damping_ratio[0] < 1
    np.testing.assert_allclose(estimate.amplitude, [1.0], rtol=1e-12)


def test_pole_at_zero_gets_damping_one():
    impulse = np.zeros(30)
    impulse[0] = 2.0  # y[k] = 2 * 0**k
    estimate = matrix_pencil(impulse, DT)
    assert len(estimate) == 1 and estimate.poles[0] == 0
    assert estimate.damping_ratio[0] == 1.0 and estimate.frequency_hz[0] == 0.0
    np.testing.assert_allclose(estimate.amplitude, [2.0])


def test_continuous_damping_recovers_known_s():
    frequency = np.array([0.0, 3.0, 10.0, 47.0, 120.0])
    zeta = np.array([1.0, 0.0, 0.02, -0.05, 0.3])
    w = 2 * np.pi * frequency / np.sqrt(1 - np.minimum(zeta, 0.99) ** 2)
    s = np.where(frequency == 0, -25.0, -zeta * w + 1j * 2 * np.pi * frequency)
    z = np.exp(s * DT)
    got_freq, got_zeta = continuous_damping(np.concatenate([z, z.conj()]), DT)
    np.testing.assert_allclose(got_freq, np.tile(frequency, 2), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got_zeta, np.tile(zeta, 2), rtol=1e-12, atol=1e-12)


def test_continuous_damping_edge_poles():
    frequency, zeta = continuous_damping([0.0, 1e-320, 1.0, -1.0], DT)
    np.testing.assert_array_equal(zeta, [1.0, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(frequency, [0.0, 0.0, 0.0, 0.5 / DT])


def test_dominant_modes_picks_largest_and_sorts_by_frequency():
    y = damped_cosines([0.01, 1.0, 0.5], freq_hz=[5.0, 30.0, 12.0], zeta=[0.01, 0.02, 0.03],
                       phase=[0.0, 0.4, 1.0])
    estimate = matrix_pencil(y, DT)
    assert len(estimate) == 3
    top = dominant_modes(estimate, 2)
    np.testing.assert_allclose(top.frequency_hz, [12.0, 30.0], rtol=1e-3)
    np.testing.assert_allclose(top.amplitude, [0.5, 1.0], rtol=1e-6)
    assert isinstance(top, ModalEstimate) and top.dt == DT


def test_repr_is_a_table():
    text = repr(matrix_pencil(two_channel_response(), DT))
    assert "2 modes" in text and "frequency [Hz]" in text and "damping ratio" in text
    assert len(text.splitlines()) == 4


def test_estimate_arrays_are_read_only():
    estimate = matrix_pencil(two_channel_response(), DT)
    with pytest.raises(ValueError):
        estimate.damping_ratio[0] = 0.0


GOOD = damped_cosines(AMPLITUDES[0])


@pytest.mark.parametrize("kwargs, message", [
    (dict(y=np.r_[GOOD[:-1], np.nan], dt=DT), "non-finite"),
    (dict(y=np.r_[GOOD[:-1], np.inf], dt=DT), "non-finite"),
    (dict(y=GOOD, dt=0.0), "dt=0.0"),
    (dict(y=GOOD, dt=-DT), "dt=-0.001"),
    (dict(y=GOOD, dt=np.nan), "dt=nan"),
    (dict(y=GOOD[:1], dt=DT), "too few samples"),
    (dict(y=GOOD[:5], dt=DT, order=4), "too few samples for order=4"),
    (dict(y=GOOD[:20], dt=DT, pencil=20), "too few samples: pencil=20"),
    (dict(y=GOOD, dt=DT, order=0), "order=0"),
    (dict(y=GOOD, dt=DT, order=2.5), "order=2.5"),
    (dict(y=GOOD, dt=DT, pencil=0), "pencil=0"),
    (dict(y=GOOD, dt=DT, rtol=1.5), "rtol=1.5"),
    (dict(y=damped_cosines([1.0, 0.0]), dt=DT, order=4), "order=4 exceeds the available rank 2"),
    (dict(y=np.zeros(100), dt=DT), "identically zero"),
    (dict(y=GOOD + 0j, dt=DT), "must be real"),
    (dict(y=np.ones((10, 2, 2)), dt=DT), "shape"),
])
def test_bad_input_raises(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        matrix_pencil(**kwargs)


def test_bad_count_and_dt_elsewhere():
    estimate = matrix_pencil(two_channel_response(), DT)
    with pytest.raises(ValueError, match="count=3 exceeds the 2 modes"):
        dominant_modes(estimate, 3)
    with pytest.raises(ValueError, match="count=0"):
        dominant_modes(estimate, 0)
    with pytest.raises(ValueError, match="dt=0.0"):
        continuous_damping([0.5], 0.0)
