"""Laboratory coatings (issue 26, first part): the direct steady solve of a PDMS film converges and the run relaxes
to it; a thick soft gel whose cylinder sits below the undeformed surface is solved directly and the run relaxes to it; a failed
cross-check is a warning beside the run's own outcome, never its replacement."""

import json

import numpy as np
import pytest

import transient
from transient.cli import main
from transient.errors import NonConvergence

from ..helpers import write_scenario

LAB = dict(
    cylinder={"radius_m": 1e-2, "density_kg_m3": 7800.0},  # steel
    liquid={"density_kg_m3": 970.0, "viscosity_Pa_s": 1.0},  # a silicone oil
    incline={"angle_deg": 5.0},
)


def test_a_pdms_film_has_a_direct_steady_state_and_its_run_relaxes_to_it(tmp_path, capsys):
    """The reported case: 100 um of PDMS (E = 1 MPa, nu = 1/2; auto takes the exact layer). The steady solve ended
    'residual nan' (its fixed point on h_e/l jumped from 0.32 to 0.53, too far for Newton's start) and the run,
    steady at t ~ 10 s, ended internal_error because of it. Now the fixed point steps back towards the last h_e/l
    that converged; the solve refines its grid until two grids agree to 1e-6 (EXACT_AGREEMENT); the run ends
    steady and its final state is the direct one to 1e-6 (the issue's bar; an independent computation: the DAE on
    its own grid against Newton on the whole line)."""
    path = write_scenario(
        tmp_path / "pdms.toml",
        **LAB,
        layer={"model": "auto", "thickness_m": 1e-4, "youngs_modulus_Pa": 1e6, "poisson_ratio": 0.5},
        output={"samples": 40},
    )
    r = transient.run(path, out_path=str(tmp_path / "o.h5"))
    assert r.status == "steady" and r.setup.scenario.parameters.wall_law == "elastic_layer"
    assert not any("cross-check" in w for w in r.warnings)
    for k in ("u_c", "h_f", "omega"):
        assert abs(getattr(r.steady, f"rel_diff_{k}_direct")) < 1e-6, (k, getattr(r.steady, f"rel_diff_{k}_direct"))
    # the thinnest film, read between the run's nodes (`summary.thinnest_film`), is the direct solve's to the same
    # 1e-6 (measured 1.6e-7); the nodes' minimum, which the run records, stands 1.1e-3 above it
    assert abs(r.steady.h_min / r.steady.h_min_direct - 1) < 1e-6
    assert r.series["min_gap"][-1] / r.steady.h_min_direct - 1 > 1e-4
    tr = transient.load(str(tmp_path / "o.h5"))
    assert tr.status == "steady" and tr.groups["solver"]["steps"] > 0
    # `inspect` reads the thinnest film and the contact's half-width beside h_f, and prints no closed form where none
    # applies (the exact layer at nu = 1/2: the incompressible law's would stand in for a layer it does not describe)
    assert main(["inspect", str(tmp_path / "o.h5")]) == 0
    out = capsys.readouterr().out
    assert "h_min  final" in out and "half-width" in out and "closed form: none applies" in out
    assert "; closed form" not in out
    # the direct solve itself: refined past n = 96, and h_min beside h_f (the lowest point's height above the
    # undeformed surface): the pressure pushes the layer in under the cylinder, so the film's minimum is above it
    s = transient.steady_state(r.setup.scenario.parameters)
    assert s.n > 96 and s.spatial_error <= 1e-6 and s.h_min > s.h_f > 0
    assert s.as_dict()["h_min"] == s.h_min


def test_a_thick_soft_gel_below_the_surface_relaxes_to_its_direct_steady_state(tmp_path, capsys):
    """1 mm of gel at E = 100 kPa: the cylinder settles ~15 um below the undeformed surface (h_f < 0), where the
    gap scale sqrt(2 a h_f) has no meaning. `steady` solves it directly in the dry contact's scales; the transient
    run (the DAE on its own truncated grid, an independent computation) relaxes to that state to 1e-6, the issue's
    bar, in u_c, h_f and Omega."""
    path = write_scenario(
        tmp_path / "gel.toml",
        **LAB,
        layer={"model": "auto", "thickness_m": 1e-3, "youngs_modulus_Pa": 1e5, "poisson_ratio": 0.5},
        output={"samples": 40},
    )
    assert main(["steady", path, "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert "relaxing" not in cap.err and out["method"] == "contact" and out["spatial_error"] <= 1e-6
    assert -3e-5 < out["h_f"] < -5e-6 and out["h_min"] > 0 and out["Lambda"] is None
    assert out["h_min"] < out["contact_half_width"]
    r = transient.run(path, out_path=str(tmp_path / "o.h5"))
    assert r.status == "steady" and r.steady.direct_method == "contact"
    for k in ("u_c", "h_f", "omega"):
        assert abs(getattr(r.steady, f"rel_diff_{k}_direct")) < 1e-6, (k, getattr(r.steady, f"rel_diff_{k}_direct"))


def test_a_failed_cross_check_is_a_warning_beside_the_runs_own_outcome(tmp_path, monkeypatch):
    """The summary's direct solve made to fail: the run keeps its status (steady), its statistics and its file,
    and says, as a warning, that the cross-check failed and why."""
    import transient.models.steady as steady

    def fails(p, n=None):
        raise NonConvergence("a stand-in cross-check", 3, 0.5)

    monkeypatch.setattr(steady, "steady_state", fails)
    path = write_scenario(tmp_path / "s.toml", "moderate_compliance.toml", output={"samples": 30})
    r = transient.run(path, out_path=str(tmp_path / "o.h5"))
    assert r.status == "steady" and r.solver.steps > 0
    assert any("the direct steady solve (the summary's cross-check) failed" in w for w in r.warnings)
    tr = transient.load(str(tmp_path / "o.h5"))
    assert tr.status == "steady" and "a stand-in cross-check" in tr.steady.direct_error
    assert tr.steady.u_c_direct is None and np.isfinite(tr.steady.u_c)


def test_the_laboratory_map_command_writes_its_table(tmp_path, capsys):
    """`transient laboratory --quick`: two thin PDMS films, each solved directly in contact scales (the exact layer,
    the law auto takes at nu = 1/2), the fraction solved printed, the table written with one row a point."""
    import csv

    out = tmp_path / "lab"
    assert main(["laboratory", "--quick", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "laboratory map: 2 coatings, 100% with a steady state" in text and "newton_contact 2" in text
    with open(out / "laboratory.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["steady", "steady"] and {r["wall_law"] for r in rows} == {"elastic_layer"}
    assert all(float(r["h_min"]) > float(r["h_f"]) > 0 for r in rows)
    data = json.loads((out / "laboratory.json").read_text())
    assert data["solved"] == 1.0 and len(data["rows"]) == 2
    from transient.studies import laboratory as lab

    assert (out / "laboratory.md").read_text() == lab.table(data)
    # a retry keeps the solved points (none solved again), and the table goes between a README's markers
    again = tmp_path / "again"
    assert main(["laboratory", "--retry", str(out / "laboratory.json"), "-o", str(again)]) == 0
    assert json.loads((again / "laboratory.json").read_text())["rows"] == data["rows"]
    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{lab.README_BEGIN}\nold\n{lab.README_END}\nafter\n")
    assert main(["laboratory", "--from-json", str(out / "laboratory.json"), "--readme", str(readme)]) == 0
    assert (
        readme.read_text() == f"before\n{lab.README_BEGIN}\n{lab.table(data, unsolved=False)}{lab.README_END}\nafter\n"
    )


def test_a_relaxation_starts_within_lubrication_where_the_default_start_is_not():
    """A 1 mm cylinder on 3 mm of soft gel (a laboratory-map point): the closed-form gap h* = 0.055 a, so the default
    start 2 h* is refused as beyond lubrication (h_f(0) <= 0.1 a). `relax` (what `steady` and the laboratory map fall
    back on) then starts at 0.05 a, a start the plan accepts; a scenario that sets its start keeps it."""
    from transient.errors import ScenarioError
    from transient.io.scenario import Scenario
    from transient.simulation.plans import plan
    from transient.simulation.relaxation import _lubricated_start

    table = {
        "cylinder": {"radius_m": 1e-3, "density_kg_m3": 7800.0},
        "liquid": {"density_kg_m3": 970.0, "viscosity_Pa_s": 10.0},
        "layer": {"thickness_m": 3e-3, "youngs_modulus_Pa": 1e5, "poisson_ratio": 0.45},
        "incline": {"angle_deg": 5.0},
    }
    sc = Scenario.from_dict(table)
    with pytest.raises(ScenarioError, match="initial.gap_over_steady"):
        plan(sc)
    started = _lubricated_start(sc)
    assert started.initial.gap_m == pytest.approx(0.05 * 1e-3, rel=1e-15)
    assert plan(started).eta0 == pytest.approx(0.05e-3 / plan(started).ref.h, rel=1e-12)
    own = sc.replace({"initial.gap_over_steady": 1.5})
    assert _lubricated_start(own) is own


def _result(status, **steady):
    from transient.integration.outcomes import Status
    from transient.simulation import RunResult

    summary = transient.SteadySummary(**steady, t_final=1.0, reached=False)
    stats = transient.SolverStats(status, 0, 0, 0.0, 0.0)
    return RunResult(Status.named(status), "end time reached", "", {}, None, np.zeros(1), summary, stats, None)


def test_a_relaxation_that_has_stopped_changing_is_steady_though_its_rate_criterion_is_at_its_floor():
    """`relax`'s last resort (`simulation.relaxation._settled`): a run stopped at its default end time and the same run 10x as
    long, both `t_end`. Where their final states agree to RELAX_AGREEMENT (1e-9) the relaxation has settled: steady,
    the message saying by what measure; a change of 1e-6 in any quantity (h_f against the film's scale, here h_min,
    as h_f is near 0) leaves it `t_end`. (Measured on a laboratory-map point, a 1 mm cylinder on 3 mm of layer at
    E = 1 MPa: the two states agree to 1e-12 while the rate criterion reads 3e-9 to 1e-6: CHANGELOG.md.)"""
    from transient.simulation.relaxation import _settled

    state = dict(u_c=3.5732404e-3, omega=1.2e-2, h_f=-3.1213722e-7, h_min=3.17e-7)
    first = _result("t_end", **state)
    same = _settled(first, _result("t_end", **{**state, "u_c": state["u_c"] * (1 + 1e-12)}))
    assert same.status == "steady" and "equals the one at the default end time" in same.message
    for key, change in (("u_c", 1e-6 * state["u_c"]), ("omega", 1e-6 * state["omega"]), ("h_f", 1e-6 * 3.17e-7)):
        moved = _settled(first, _result("t_end", **{**state, key: state[key] + change}))
        assert moved.status == "t_end", key


def test_an_interrupted_laboratory_map_keeps_its_points_and_a_retry_resumes_it(tmp_path, monkeypatch):
    """The map writes its record after each point: interrupted at the second of two points (a stand-in solver, so
    the bookkeeping alone is tested), laboratory.json holds the first, marked incomplete, and `retry` solves only
    the point it lacks."""
    from transient.studies import laboratory as lab

    solved, interrupt = [], [True]

    def stand_in(flat):
        if len(solved) == 1 and interrupt[0]:
            raise KeyboardInterrupt
        solved.append(flat["youngs_modulus"])
        return {**flat, "wall_law": "x", "method": "newton_x", "status": "steady", "wall_s": 0.0, "error": ""}

    monkeypatch.setattr(lab, "solve_point", stand_in)
    out = tmp_path / "lab"
    with pytest.raises(KeyboardInterrupt):
        lab.laboratory_map(quick=True, outdir=str(out))
    partial = json.loads((out / "laboratory.json").read_text())
    assert partial["complete"] is False and [r["index"] for r in partial["rows"]] == [0]
    assert (out / "laboratory.md").read_text().startswith("Incomplete map (1 of 2 points")
    interrupt[0] = False
    whole = lab.laboratory_map(outdir=str(out), retry=partial)
    assert whole["complete"] is True and [r["index"] for r in whole["rows"]] == [0, 1]
    assert solved == [1e6, 1e7] and whole["retried"] == 1


def test_a_laboratory_point_the_direct_solve_misses_is_relaxed_then_solved_by_newton(monkeypatch):
    """The direct solve made to fail (a stand-in that raises) on a thin coating (10 um, nu = 0.3, the Winkler law):
    the point is relaxed, then Newton in the dry contact's scales is started from the relaxed film; the row holds
    that root's values, its agreement with the relaxed state (the relaxation's own tolerance: below 1e-6, as in
    tests/test_cli.py), and both agree with the real direct solve (two formulations of one discrete state, 1e-6);
    a retry keeps such a row and solves a relaxed row without a root again."""
    import transient.models.steady as steady
    from transient.errors import NonConvergence, NotSolved
    from transient.studies import laboratory as lab

    flat = dict(poisson_ratio=0.3, layer_thickness=1e-5, youngs_modulus=1e6, radius=0.01, viscosity=1.0)
    p = transient.Parameters.from_flat(**lab.FIXED, **flat, wall_law="auto")
    direct = steady.steady_state(p)

    def fails(p, n=None):
        raise NotSolved([("gap scales", NonConvergence("a stand-in", 3, 0.5))])

    monkeypatch.setattr(steady, "steady_state", fails)
    row = lab.solve_point(flat)
    assert row["wall_law"] == "winkler" and row["method"] == "relaxation_newton" and row["status"] == "steady"
    assert "a stand-in" in row["error"] and row["newton_agreement"] < 1e-6
    for k in ("u_c", "h_f", "omega"):
        assert row[k] == pytest.approx(getattr(direct, k), rel=1e-6), k
    assert lab._direct(row) and not lab._direct({**row, "method": "relaxation"})
