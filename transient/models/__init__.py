"""Models of the coupled motion: the full film DAE (`FilmSystem`), the reduced small-compliance ODE
(`ReducedSystem`), the rigid wall (`RigidSystem`), the choice between them (`choose`, no JAX), their loads and scenes,
and the steady problems (`steady`).

May import: `physics`, `discretisation`, `integration` (Newton, linear algebra), `errors`. Imported by
`simulation`, `studies`, `post`."""

from .._lazy import exports

__all__ = [
    "AbstractSlavedSystem",
    "AbstractSystem",
    "Elimination",
    "FilmSystem",
    "Loads",
    "MODELS",
    "Prescribed",
    "ReducedSystem",
    "RigidSystem",
    "SCENES",
    "choose",
    "sliding_coefficients",
    "steady_state",
]
__getattr__, __dir__ = exports(
    __name__,
    {
        "AbstractSlavedSystem": ".base",
        "AbstractSystem": ".base",
        "Elimination": ".base",
        "FilmSystem": ".systems",
        "Loads": ".loads",
        "MODELS": ".scenes",
        "Prescribed": ".loads",
        "ReducedSystem": ".reduced",
        "RigidSystem": ".rigid",
        "SCENES": ".scenes",
        "choose": ".choice",
        "sliding_coefficients": ".steady",
        "steady_state": ".steady",
    },
)
