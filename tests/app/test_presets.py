"""Closed-loop presets: valid configurations, the authors' defaults untouched, clear errors."""

import pytest

from pymodel.app.baselines import CNN_ONLY_SCORE_THRESHOLD, authors_config, sensor_config
from pymodel.app.closed_loop import ChaseSettings, snn_config_for
from pymodel.app.presets import DEFAULT_PRESET, PRESETS, preset_overrides
from pymodel.config import SnnConfig
from pymodel.errors import InputError


class _Sim:
    class imu_spec:  # noqa: N801 - stands in for ChaseSim.imu_spec
        gyro_lsb_per_dps = 16.4


def test_every_preset_is_a_valid_config_and_authors_is_the_default():
    for name in PRESETS:
        cfg = snn_config_for(ChaseSettings(snn_overrides=preset_overrides(name)), _Sim)
        assert isinstance(cfg, SnnConfig)
    assert PRESETS["authors"] == {}
    assert DEFAULT_PRESET == "chase"
    chase = snn_config_for(ChaseSettings(snn_overrides=preset_overrides("chase")), _Sim)
    assert chase.gate_px_sq == 900 and chase.confirm_count == 250 and chase.epoch_us <= 1000
    # SnnConfig's own defaults stay the authors' constants
    assert SnnConfig().gate_px_sq == 15000 and SnnConfig().confirm_count == 6
    assert CNN_ONLY_SCORE_THRESHOLD == SnnConfig().cnn_score_threshold == 0.15


def test_sensor_config_drops_the_preset_but_keeps_the_sensor():
    cfg = SnnConfig(width=160, height=120, epoch_us=500, gyro_lsb_per_dps=32.8).replace(**PRESETS["chase"])
    auth = sensor_config(cfg)
    assert (auth.width, auth.height, auth.epoch_us, auth.gyro_lsb_per_dps) == (160, 120, 500, 32.8)
    assert auth.gate_px_sq == 15000 and auth.confirm_count == 6 and auth.fusion_hold_max_epochs == 64


def test_unknown_preset_is_a_clear_error():
    with pytest.raises(InputError, match="unknown closed-loop preset"):
        preset_overrides("nope")


def test_fusion_hold_covers_the_cnn_result_interval():
    from pymodel.app.closed_loop import fusion_hold_for

    cfg = SnnConfig()  # 1 ms epochs, request periods 8 / 16 epochs, hold 64
    assert fusion_hold_for(cfg, 7838) == 64  # a 7.8 ms CNN (googlenet_yolo at 320 x 240): 8 + 16 epochs between results, 64 kept
    assert fusion_hold_for(cfg, 83905) == 84 + 16  # resnet_retina: its fixes must outlast 84 ms
    assert fusion_hold_for(cfg.replace(epoch_us=500), 83905) == 168 + 16
    assert fusion_hold_for(cfg, 10**9) == 65535  # the 16-bit age counter
    slow = snn_config_for(ChaseSettings(snn_overrides=preset_overrides("chase")), _Sim, 83905)
    assert slow.fusion_hold_max_epochs == 100 and slow.gate_px_sq == 900


def test_authors_baseline_gets_the_runs_cnn_latency_hold():
    cfg = SnnConfig(epoch_us=1000).replace(**PRESETS["chase"])
    slow = authors_config(cfg, 83905)
    assert slow.fusion_hold_max_epochs == 100 and slow.gate_px_sq == 15000  # the hold, not the preset
    assert authors_config(cfg, 7838) == sensor_config(cfg)
