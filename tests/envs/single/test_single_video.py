"""Video: gymnasium's RecordVideo writes an MP4 of the env's ``rgb_array`` frames (the ``video`` extra).

One Hover-v0 episode of a few steps (about 2 s with the headless TinyRenderer and ffmpeg).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

import formation_gym  # noqa: F401

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="the video extra: pip install 'formation_gym[video]'")

#: Steps of the recorded episode (it ends by truncation).
STEPS = 5


def test_record_video_writes_a_decodable_clip_of_the_rendered_frames(tmp_path):
    folder = tmp_path / "videos"  # RecordVideo makes it (and warns about one that exists)
    env = RecordVideo(
        gym.make("formation_gym/Hover-v0", render_mode="rgb_array", max_episode_steps=STEPS),
        str(folder), episode_trigger=lambda episode: True, disable_logger=True,
    )
    try:
        env.reset(seed=0)
        height, width, _ = env.render().shape
        truncated = False
        while not truncated:
            _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
            assert not terminated
        fps = env.unwrapped.metadata["render_fps"]
    finally:
        env.close()  # writes the clip
    clips = list(folder.glob("*.mp4"))
    assert len(clips) == 1 and clips[0].stat().st_size > 0
    reader = imageio_ffmpeg.read_frames(str(clips[0]))
    meta = next(reader)
    frames = list(reader)
    assert meta["size"] == (width, height) and meta["fps"] == fps
    assert len(frames) == STEPS + 1  # the reset frame, then one per step
    assert all(len(frame) == width * height * 3 for frame in frames)
