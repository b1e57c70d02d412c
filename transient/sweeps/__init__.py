"""Parameter sweeps: sweep files (`spec`), running their points in this process or in spawned workers (`runner`), and
the results table (`table`). May import: `io`, `simulation` (inside a point's run), `errors`."""

from .._lazy import exports

__all__ = ["Sweep", "SweepResult", "is_sweep", "load", "load_sweep", "run_sweep"]
__getattr__, __dir__ = exports(
    __name__,
    {
        "Sweep": ".spec",
        "is_sweep": ".spec",
        "load": ".spec",
        "SweepResult": ".table",
        "load_sweep": ".table",
        "run_sweep": ".runner",
    },
)
