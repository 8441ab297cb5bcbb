"""The flight stack's hooks in the world's C tick loop: the world keeps what they point into alive."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

#: A world kept after its env (and so its flight stack: the firmware, the meter, the sensor estimator) is dropped,
#: then flown: its hooks' memory must still be there. Run in a child process, as reading freed memory may crash.
SCRIPT = textwrap.dedent("""
    import gc, sys
    import gymnasium as gym
    import numpy as np
    import formation_gym

    env = gym.make("formation_gym/Hover-v0", backend=sys.argv[1], sensor_noise=sys.argv[2] == "noise")
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    world = env.unwrapped.core.stack.world
    del env
    gc.collect()
    churn = [np.full(64, float(k)) for k in range(20000)]  # reuse what a dropped stack would have freed
    for _ in range(40):
        world.fly(10)
    rows = world.states.packed
    print("ok" if np.isfinite(rows).all() and rows[0, 2] > 0.0 else "bad state")
""")


@pytest.mark.parametrize(("backend", "noise"), [("analytic", "clean"), ("analytic", "noise"), ("pybullet", "clean")])
def test_a_world_kept_after_its_env_is_dropped_flies_on_safely(backend, noise):
    done = subprocess.run([sys.executable, "-c", SCRIPT, backend, noise], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().splitlines()[-1] == "ok"
