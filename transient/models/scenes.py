"""The scenes a model can be run in (plain data, importable without JAX)."""

SCENES = ("torque_free", "held", "torque", "prescribed")
"""torque_free: no torque; held: Omega = 0, torque recorded; torque: an external torque; prescribed: gap and speed
given as functions of time, forces and the torque-free spin recorded."""

MODELS = ("rigid", "reduced", "full")
"""The models a run can integrate, cheapest first (`transient.models.choice`, docs/reduced_model.md)."""

__all__ = ["MODELS", "SCENES"]
