"""torque: an external torque `scene.torque_N` [N m/m] on the free cylinder; its balances are the torque-free
scene's with the hydrodynamic torque equal to minus the applied one."""

from __future__ import annotations

from .base import register
from .torque_free import TorqueFree


class Torque(TorqueFree):
    """An external torque: the hydrodynamic torque balances it (the load l_t of `loads.Loads`)."""

    name = "torque"
    description = "an external torque scene.torque_N on the free cylinder"
    keys = ("torque_N",)
    buoyancy_steady = False

    def applied_torque(self, settings) -> float:
        return settings.torque_N


register(Torque())

__all__ = ["Torque"]
