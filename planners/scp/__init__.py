"""Sequential convex programming (SCP) for formations on Clarabel: planner ``scp`` (see :mod:`.planner`)."""
