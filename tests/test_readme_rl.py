"""The README's reinforcement-learning script runs as written (with fewer training steps) and its checkpoint loads."""

from __future__ import annotations

import os
import re
from pathlib import Path

from formation_gym.baselines.registry import load_policy

README = Path(__file__).parents[1] / "README.md"


def _script() -> str:
    text = README.read_text()
    section = text[text.index("## Reinforcement learning"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_rl_script_trains_and_saves_a_loadable_checkpoint(tmp_path, monkeypatch):
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path / "sb3"))  # SB3's own logger writes there, not into a new temp folder
    script = _script()
    assert "model.learn(250_000)" in script and '"runs/my_hover/best"' in script
    script = script.replace("model.learn(250_000)", "model.learn(512)").replace("num_envs=64", "num_envs=8")
    script = script.replace("n_envs=64", "n_envs=8")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(script, str(README), "exec"), {"__name__": "readme_rl"})
    finally:
        os.chdir(cwd)
    spec, policy = load_policy(f"sb3:PPO:{tmp_path / 'runs/my_hover/best.zip'}")
    assert spec.action_type == "position" and spec.env_ids == ("formation_gym/Hover-v0",)
