"""How a run can end: one enum, a message per member (as diffrax's RESULTS)."""

from __future__ import annotations

import enum


class Status(str, enum.Enum):
    """A run's outcome; compares equal to its name (`Status.steady == "steady"`), `.message` says it in words."""

    message: str

    def __new__(cls, value: str, message: str):
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.message = message
        return obj

    steady = ("steady", "steady state reached (relative rates below the tolerance)")
    contact = ("contact", "contact: the minimum gap fell below the contact threshold")
    t_end = ("t_end", "end time reached")
    step_limit = ("step_limit", "step limit reached")
    stiff = ("stiff", "stiff: use an implicit method (explicit solver hit its step limit)")
    step_size_underflow = ("step_size_underflow", "step size underflow")
    nonconvergence = (
        "nonconvergence",
        "the implicit stage equations did not converge (steps rejected until the limit)",
    )
    non_finite = ("non_finite", "non-finite state (NaN or inf)")
    interrupted = ("interrupted", "interrupted (SIGINT or SIGTERM)")
    internal_error = ("internal_error", "internal solver error")

    @classmethod
    def named(cls, value: str) -> Status:
        """The member whose name is `value`."""
        return cls._value2member_map_[value]  # type: ignore[return-value]

    def __str__(self) -> str:
        return self.value

    @property
    def succeeded(self) -> bool:
        """Whether the run ended as planned (steady, or at its end time): exit code 0."""
        return self in (Status.steady, Status.t_end)


__all__ = ["Status"]
