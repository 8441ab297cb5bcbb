"""RTH completes from a mid-mission link loss and lands within LANDING_RADIUS_M of home (NumPy plant)."""

from __future__ import annotations

import numpy as np

from formation_gym.firmware import FlightController, Mode, RthPhase, Status


def test_firmware_rth_after_mid_mission_link_loss_lands_at_home(f450, plant_module, rth_module) -> None:
    scenario = rth_module
    controller = FlightController(f450, gains="spiral")
    plant = plant_module.RigidBodyPlant(f450)
    plant.reset(np.zeros((1, 3)))
    before_step = scenario.commander(controller)
    log = plant_module.fly(controller, plant, 12000, before_step)  # RTH is done by ~43 s

    first_silent = before_step.lost[0]
    timeout_steps = round(controller.settings.failsafe_timeout / controller.settings.dt)
    status = log["status"][:, 0]
    failsafe_at = int(np.argmax(status & Status.FAILSAFE))
    assert failsafe_at - first_silent in (timeout_steps, timeout_steps + 1)  # "longer than", up to rounding
    phases = log["rth_phase"][failsafe_at:, 0]
    assert list(dict.fromkeys(RthPhase(int(p)) for p in phases)) == [
        RthPhase.CLIMB, RthPhase.CRUISE, RthPhase.DESCEND, RthPhase.LAND, RthPhase.DONE]
    top = log["position"][failsafe_at:, 0, 2].max()
    assert abs(top - (scenario.HOME[2] + controller.settings.rth_climb_height)) < 0.1
    final = Status(int(status[-1]))
    assert all(flag in final for flag in (Status.RTH_COMPLETE, Status.LANDED, Status.FAILSAFE)) and Status.ARMED not in final
    assert int(controller.outputs["mode"][0]) == Mode.RETURN_TO_HOME
    assert np.linalg.norm(plant.position[0, :2] - scenario.HOME[:2]) < scenario.LANDING_RADIUS_M
    assert plant.position[0, 2] == 0.0
