"""Applications built on the library: what the ``formation-gym`` verbs run (benchmarks, the demo, the energy jobs).

Nothing in the library packages (``envs``, ``firmware``, ``planners``,
``baselines``, ``leaderboards``) imports from here.
"""
