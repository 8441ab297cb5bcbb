"""``formation-gym energy <job>``: hover endurance and the level-flight power sweep, flown on the envs' flight stack."""
