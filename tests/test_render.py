"""Headless rendering and videos."""

import imageio.v3 as iio
import numpy as np
import pytest

from safegrasp.render import annotate, record, save_video


def test_recorded_frames_have_the_right_shape_and_change(tmp_path):
    frames, summary = record(None, "cube", episodes=1, seed=0, policy="scripted", frame_skip=5)
    assert len(frames) >= 5
    assert all(f.shape == (240, 320, 3) and f.dtype == np.uint8 for f in frames)
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.5
    assert summary[0]["success"]
    out = save_video(frames[:6], tmp_path / "ep.gif")
    assert iio.imread(out).shape[0] == 6


def test_annotation_writes_on_the_frame():
    frame = np.full((60, 120, 3), 128, np.uint8)
    out = annotate(frame, "step 3")
    assert out.shape == frame.shape and not np.array_equal(out, frame)


def test_bad_video_suffix_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        save_video([np.zeros((4, 4, 3), np.uint8)], tmp_path / "ep.avi")
