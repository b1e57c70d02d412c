"""Models of the coupled motion: the full film DAE (`FilmSystem`), the rigid wall (`RigidSystem`), their loads
and scenes, and the steady problems (`steady`).

May import: `physics`, `discretisation`, `integration` (Newton, linear algebra), `errors`. Imported by
`simulation`, `studies`, `post`."""

from .._lazy import exports

__all__ = [
    "AbstractSystem",
    "Elimination",
    "FilmSystem",
    "Loads",
    "Prescribed",
    "RigidSystem",
    "SCENES",
    "sliding_coefficients",
    "steady_state",
]
__getattr__, __dir__ = exports(
    __name__,
    {
        "AbstractSystem": ".base",
        "Elimination": ".base",
        "FilmSystem": ".systems",
        "Loads": ".loads",
        "Prescribed": ".loads",
        "RigidSystem": ".rigid",
        "SCENES": ".scenes",
        "sliding_coefficients": ".steady",
        "steady_state": ".steady",
    },
)
