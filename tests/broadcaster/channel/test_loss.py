import math

import numpy as np
import pytest

from broadcaster.channel import ChannelModel


def test_loss_rate_matches_probability():
    ch = ChannelModel(loss=0.3, seed=11)
    lost = sum(ch.arrival_s(1, 2, seq, 0.0) is None for seq in range(20000))
    assert abs(lost / 20000 - 0.3) < 0.015


def test_latency_is_fixed_plus_uniform_jitter():
    ch = ChannelModel(latency_s=0.2, latency_jitter_s=0.1, seed=2)
    delays = np.array([ch.arrival_s(7, 9, seq, 10.0) - 10.0 for seq in range(5000)])
    assert delays.min() >= 0.2 and delays.max() <= 0.3
    assert abs(delays.mean() - 0.25) < 0.005


def test_same_seed_same_outcome_independent_of_order():
    ch = ChannelModel(loss=0.5, latency_jitter_s=0.3, seed=5)
    forward = [ch.arrival_s(1, 2, seq, 1.0) for seq in range(200)]
    backward = [ch.arrival_s(1, 2, seq, 1.0) for seq in reversed(range(200))][::-1]
    assert forward == backward
    other_seed = ChannelModel(loss=0.5, latency_jitter_s=0.3, seed=6)
    assert forward != [other_seed.arrival_s(1, 2, seq, 1.0) for seq in range(200)]


def test_each_receiver_draws_its_own_losses():
    ch = ChannelModel(loss=0.5, seed=1)
    to_a = [ch.arrival_s(1, 2, seq, 0.0) is None for seq in range(500)]
    to_b = [ch.arrival_s(1, 3, seq, 0.0) is None for seq in range(500)]
    assert to_a != to_b


def test_position_noise_is_gaussian_with_the_given_sigma():
    ch = ChannelModel(position_noise_m=5.0, seed=4)
    errors = np.array([ch.position_error_m(0xABC, seq) for seq in range(20000)])
    assert np.allclose(errors.mean(axis=0), 0.0, atol=0.15)
    assert np.allclose(errors.std(axis=0), 5.0, rtol=0.03)
    assert ChannelModel(seed=4).position_error_m(0xABC, 3) == (0.0, 0.0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"loss": 1.5}, "loss"),
        ({"loss": math.nan}, "loss"),
        ({"latency_s": -0.1}, "latency_s"),
        ({"latency_jitter_s": math.inf}, "latency_jitter_s"),
        ({"position_noise_m": -1.0}, "position_noise_m"),
    ],
)
def test_bad_settings_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ChannelModel(**kwargs)
