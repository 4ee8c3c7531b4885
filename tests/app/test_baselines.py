import numpy as np

from pymodel.app import baselines


def _moving_square_frames(n: int = 40, period_us: int = 10_000) -> list[tuple[int, np.ndarray]]:
    """A static textured background with a bright 8 x 8 square moving right by 2 px per frame."""
    rng = np.random.default_rng(0)
    background = rng.integers(40, 80, size=(60, 120), dtype=np.uint8)
    frames = []
    for k in range(n):
        img = background.copy()
        x0 = 10 + 2 * k
        img[20:28, x0:x0 + 8] = 250
        frames.append((k * period_us, np.repeat(img[:, :, None], 3, axis=2)))
    return frames


def test_background_subtraction_finds_the_mover_at_the_frame_time_and_repeats():
    frames = _moving_square_frames()
    t_frames = np.array([t for t, _ in frames])
    t_query = np.stack([t_frames + 9_999, t_frames + 10_000], axis=1).ravel()  # just before the next frame, then at it
    track, cpu_ms = baselines.background_subtraction(frames, t_query)
    again, _ = baselines.background_subtraction(frames, t_query)
    assert cpu_ms > 0
    assert np.array_equal(track.valid, again.valid) and np.array_equal(track.x, again.x)
    late = slice(2 * 25, 2 * 39)  # after the model has learnt the background
    assert track.valid[late].all()
    x_before, x_at = track.x[late].reshape(-1, 2).T
    # the next frame's result is held from that frame's own time (no load-dependent delay)
    assert np.array_equal(x_at - x_before, np.full(x_at.size, 2.0))
    k = np.arange(25, 39)
    assert np.allclose(x_before, 10 + 2 * k + 3.5, atol=1.5)
    assert np.allclose(track.y[late], 23.5, atol=1.0)
