"""The typed records a run keeps beside its trajectory: its steady summary and its solver's statistics.

Each is written to the trajectory file as the attributes of one HDF5 group (`as_dict`: the fields that have a value)
and read back from it (`from_dict`), so a `RunResult` and the `Trajectory` read from its file carry the same record.
"""

from __future__ import annotations

import dataclasses


class _Record:
    """Mixin: the record as the attributes of its HDF5 group, and back."""

    def as_dict(self) -> dict:
        """The fields that have a value (None: not applicable, left out of the file and of `--json`)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}  # type: ignore[call-overload]

    @classmethod
    def from_dict(cls, values: dict):
        """The record from its group's attributes (names it does not know, from another version, are left out)."""
        names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        return cls(**{k: v for k, v in values.items() if k in names})


@dataclasses.dataclass(frozen=True)
class SteadySummary(_Record):
    """A run's final state (SI: m/s, m, rad/s, s) beside the closed form of the thin law nearest its layer and the
    direct steady solve, where they apply (None where not)."""

    u_c: float
    h_f: float
    omega: float
    h_min: float  # the thinnest film [m], read between the full model's nodes (the recorded min_gap: at them)
    t_final: float
    reached: bool  # the run ended steady
    u_c_closed: float | None = None
    h_f_closed: float | None = None
    omega_closed: float | None = None
    Lambda_star: float | None = None
    closed_form_law: str | None = None
    closed_form_applies: bool | None = None
    rel_diff_u_c: float | None = None  # final/closed - 1
    rel_diff_h_f: float | None = None
    rel_diff_omega: float | None = None
    Lambda: float | None = None  # the compliance at the final state (h_f > 0)
    u_c_direct: float | None = None
    h_f_direct: float | None = None
    omega_direct: float | None = None
    h_min_direct: float | None = None
    contact_half_width_direct: float | None = None  # [m]
    direct_method: str | None = None
    rel_diff_u_c_direct: float | None = None  # final/direct - 1
    rel_diff_h_f_direct: float | None = None
    rel_diff_omega_direct: float | None = None
    direct_error: str | None = None  # why the direct solve (a cross-check) failed


@dataclasses.dataclass(frozen=True)
class SolverStats(_Record):
    """How a run's integration ended and what it cost: accepted and rejected steps, run and compile time [s]."""

    status: str
    steps: int
    rejected_steps: int
    run_s: float
    compile_s: float


__all__ = ["SolverStats", "SteadySummary"]
