"""A scene added from outside the package, in this one file: a cylinder that rolls without slipping (u_c = a Omega,
W = 0 in place of the torque balance), the torque that makes it roll recorded. Registered, it is a scenario's
`scene.kind`, and `run` integrates it like a shipped scene; nothing else in the package knows it.

Expected values, each by another route:
- on a rigid wall, the closed forms of lubrication (squeeze: the load W cos(alpha) = 3 sqrt(2) pi mu a^(3/2)
  (-dh/dt)/h^(3/2), so h^(-1/2) grows linearly in time; Couette drag 2 pi mu u_c (2a/h)^(1/2) = W sin(alpha) at
  W = 0, as for the torque-free slide): the gap to 1e-8 (the run at rtol 1e-10 integrates it, 100 times its
  tolerance for the error accumulated over the steps), u_c to round-off at the computed gap, a Omega/u_c = 1;
- on a soft layer, the shipped `torque` scene with the external torque the rolling run records at its end: the
  same balances with the torque given instead of W, so it relaxes to the same steady state: 1e-8, ten times the
  steady tolerance at which both runs stop (a gap rate of 1e-9 per gap time leaves each about that far from its
  steady state; measured 2e-10 to 5e-10).
"""

import math

import numpy as np
import pytest

import transient
from transient.models import scenes
from transient.models.scenes import AbstractScene, SceneKey

from .helpers import SCENARIOS, write_scenario


class Rolling(AbstractScene):
    """Rolling without slipping: W = (u_c - a Omega)/u_r = 0; lift and drag balance the loads."""

    name = "rolling"
    description = "rolls without slipping (u_c = a Omega), the torque recorded"
    models = ("full",)
    not_rigid_because = "the rolling scene is written for the film only"

    def film_rows(self, rows, u, ev, tau, prescribed, args):
        return rows["lift"], rows["drag"], u[2]

    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        import jax.numpy as jnp

        lz, lx, _ = loads(tau)
        r = jnp.sqrt(eta)
        return jnp.stack([lx * r / math.pi, -2.0 * eta**1.5 * lz / (3.0 * math.pi), 0.0 * r])


class Slipping(Rolling):
    """Rolling with a given slip, a key of its own: W = s V, i.e. u_c - a Omega = s (u_c + a Omega), so
    a Omega/u_c = (1 - s)/(1 + s); s = 0 rolls, s = 1 is held. On a rigid wall the drag balance
    pi V (1 + s)/eta^(1/2) = l_x leaves u_c = (V + W)/2 what it is when rolling."""

    name = "slipping"
    description = "rolls with the slip scene.slip_ratio (u_c - a Omega = s (u_c + a Omega))"
    own_keys = (SceneKey(name="slip_ratio", type=float, default=0.0, lo=-1.0, hi=1.0),)

    def arguments(self, settings):
        return (settings.value("slip_ratio"),)

    def film_rows(self, rows, u, ev, tau, prescribed, args):
        return rows["lift"], rows["drag"], u[2] - args[0] * u[0]

    def rigid_unknowns(self, tau, eta, loads, prescribed, args):
        import jax.numpy as jnp

        lz, lx, _ = loads(tau)
        V = lx * jnp.sqrt(eta) / (math.pi * (1.0 + args[0]))
        return jnp.stack([V, -2.0 * eta**1.5 * lz / (3.0 * math.pi), args[0] * V])


@pytest.fixture
def rolling():
    scene = scenes.register(Rolling())
    yield scene
    scenes.unregister(scene.name)


@pytest.fixture
def slipping():
    scene = scenes.register(Slipping())
    yield scene
    scenes.unregister(scene.name)


OUT = {"samples": 40}


def test_a_registered_scene_rolls_on_a_rigid_wall_as_its_closed_form_says(rolling, tmp_path):
    h0 = 2e-5
    path = write_scenario(
        tmp_path / "r.toml",
        "small_compliance.toml",
        layer={"thickness_m": 0.0},
        initial={"gap_m": h0},
        stop={"t_end_s": 5.0},
        scene={"kind": "rolling"},
        solver={"rtol": 1e-10},
        output=OUT,
    )
    r = transient.run(path, str(tmp_path / "r.h5"))
    p = transient.load_scenario(path).parameters
    a, mu, alpha = p.cylinder.radius, p.liquid.viscosity, p.incline.alpha
    t, h, u = r.series["t"], r.series["h_f"], r.series["u_c"]
    squeeze = p.weight * math.cos(alpha) / (6 * math.sqrt(2) * math.pi * mu * a**1.5)
    np.testing.assert_allclose(h, (h0**-0.5 + squeeze * t) ** -2, rtol=1e-8)
    np.testing.assert_allclose(u, p.weight * math.sin(alpha) * np.sqrt(h / (2 * a)) / (2 * math.pi * mu), rtol=1e-12)
    np.testing.assert_allclose(a * r.series["omega"] / u, 1.0, rtol=1e-13)


def test_a_registered_scene_relaxes_on_a_soft_layer_to_the_torque_it_records(rolling, tmp_path):
    path = write_scenario(tmp_path / "r.toml", "moderate_compliance.toml", scene={"kind": "rolling"}, output=OUT)
    roll = transient.run(path, str(tmp_path / "r.h5"))
    assert roll.status == "steady" and roll.setup.plan.model == "full"  # the only model the scene names
    tr = transient.load(str(tmp_path / "r.h5"))
    a = tr.parameters.cylinder.radius
    assert 'kind = "rolling"' in tr.attrs["scenario"]  # the file records the scene it ran
    np.testing.assert_allclose(a * roll.series["omega"] / roll.series["u_c"], 1.0, rtol=1e-12)
    torque = -float(roll.series["torque"][-1])  # the external torque that the fluid's balances
    assert torque > 0  # rolling is driven: the fluid alone spins it slower (a Omega/u_c << 1)
    path = write_scenario(
        tmp_path / "t.toml", "moderate_compliance.toml", scene={"kind": "torque", "torque_N": torque}, output=OUT
    )
    given = transient.run(path, str(tmp_path / "t.h5"))
    assert given.status == "steady"
    for k in ("u_c", "h_f", "omega"):
        assert getattr(given.steady, k) == pytest.approx(getattr(roll.steady, k), rel=1e-8), k


def test_an_unregistered_scene_is_refused_by_name(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", scene={"kind": "rolling"})
    with pytest.raises(transient.ScenarioError, match="rolling"):
        transient.load_scenario(path)


def test_a_scene_key_of_its_own_reaches_its_equations_on_a_rigid_wall_and_on_the_film(slipping, tmp_path):
    """Two slips in one batch (one program: the key is traced) on a rigid wall, each with its own spin ratio
    (1 - s)/(1 + s) and the rolling speed (the closed forms in `Slipping`); on the film, the elimination's third
    equation W = s V, to round-off."""
    from transient import simulation

    rigid = {"layer": {"thickness_m": 0.0}, "initial": {"gap_m": 2e-5}, "stop": {"t_end_s": 1.0}, "output": OUT}
    base = transient.load_scenario(write_scenario(tmp_path / "s.toml", "small_compliance.toml", **rigid))
    slips = (0.0, 0.5)
    runs = simulation.run_batch([base.replace(scene={"kind": "slipping", "slip_ratio": s}) for s in slips], True)
    p = base.parameters
    a, mu, alpha = p.cylinder.radius, p.liquid.viscosity, p.incline.alpha
    for s, r in zip(slips, runs):
        u = r.series["u_c"]
        assert r.status == "t_end" and len(u) == 41
        np.testing.assert_allclose(a * r.series["omega"] / u, (1 - s) / (1 + s), rtol=1e-13)
        closed = p.weight * math.sin(alpha) * np.sqrt(r.series["h_f"] / (2 * a)) / (2 * math.pi * mu)
        np.testing.assert_allclose(u, closed, rtol=1e-12)
    soft = transient.load_scenario(SCENARIOS + "/moderate_compliance.toml")
    setup = simulation.build(soft.replace(scene={"kind": "slipping", "slip_ratio": 0.25}), str(tmp_path / "f.h5"))
    assert setup.plan.model == "full"
    V, _, W = np.asarray(setup.system.solve(0.0, setup.y0).u)
    assert abs(W - 0.25 * V) <= 1e-14 * abs(V)


def test_a_scene_key_of_its_own_is_checked_and_known_only_with_its_scene(tmp_path):
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", scene={"slip_ratio": 0.5})
    with pytest.raises(transient.ScenarioError, match="unknown key 'scene.slip_ratio'"):
        transient.load_scenario(path)  # no scene reads it while none is registered
    scene = scenes.register(Slipping())
    try:
        sc = transient.load_scenario(path)  # known now; the default scene does not read it
        from transient.io.scenario import unused_settings

        assert unused_settings(sc) == ["scene.slip_ratio is not used: it needs scene.kind = 'slipping' (the file has "
                                       "'torque_free')"]  # fmt: skip
        bad = write_scenario(
            tmp_path / "b.toml", "moderate_compliance.toml", scene={"kind": "slipping", "slip_ratio": 1.5}
        )
        with pytest.raises(transient.ScenarioError, match=r"scene\.slip_ratio.*1\.5.*\(-1, 1\]"):
            transient.load_scenario(bad)
        assert transient.load_scenario(bad.replace("b.toml", "s.toml")).scene.value("slip_ratio") == 0.5
    finally:
        scenes.unregister(scene.name)
