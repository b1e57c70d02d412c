"""The regime map's Winkler branch: the film's exponent in the speed at a shallow film and its turn towards the
large-deformation one as the contact deepens (docs/wall_laws.md section 7)."""

import numpy as np
import pytest

from transient.studies import regimes


def test_winkler_film_exponent_from_shallow_to_deep():
    """Shallow (tangential loads 1e4 and 2e4, Lambda* ~ 0.05): at fixed load the lift balance W_n ~ kappa mu^2 u^2 a^(3/2)
    h^(-7/2) gives h ~ u^(4/7); measured against it to 0.5 %, the size of the O(Lambda*^2) correction there. Deep
    (loads 1 and 2.15, the cylinder below the surface): the local exponent has left 4/7 towards the boundary-layer
    scaling's 1/2, strictly between them."""
    data = regimes.regime_map(targets=[1.0, 2.154, 1e4, 2e4], cases=["winkler"])["winkler"]
    assert not data["failed"], data["failed"]
    deep, _, shallow = regimes.local_slopes(data["states"])
    assert shallow == pytest.approx(4 / 7, rel=5e-3)
    assert 0.5 < deep < 4 / 7 - 0.005
    S = np.array(sorted(data["states"]))
    assert S[0][2] < 0 < S[-1][2]  # h_f: below the undeformed surface at the deep end, above it at the shallow
