"""The ahead-of-time cache of traced programs (`transient._jax.aot`): same answers, reused only where it may be."""

import glob
import os
import subprocess
import sys

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from transient import _jax


class _Power(eqx.Module):
    scale: jnp.ndarray
    power: int = eqx.field(static=True)


def _apply(m, x):
    return {"y": m.scale * x**m.power, "sum": jnp.sum(x)}


def test_aot_agrees_with_the_function_and_keys_on_static_fields():
    x = jnp.linspace(0.0, 2.0, 5)
    for power in (2, 3):  # a static field changes the program: each power gets its own
        m = _Power(jnp.asarray(1.5), power)
        f, how = _jax.aot("test_power", _apply, m, x)
        assert how in ("traced", "disk")
        out = f(m, x)
        np.testing.assert_array_equal(out["y"], 1.5 * np.asarray(x) ** power)
        m2 = _Power(jnp.asarray(-0.5), power)  # new values, same structure: the same program, no new trace
        g, how = _jax.aot("test_power", _apply, m2, x)
        assert how == "process" and g is f
        np.testing.assert_array_equal(g(m2, x)["y"], -0.5 * np.asarray(x) ** power)


_SCRIPT = """
import transient.process
transient.process.configure()  # the cache of TRANSIENT_JAX_CACHE, as the command sets it up
import jax.numpy as jnp
from transient import _jax
from tests.test_aot import _Power, _apply
m, x = _Power(jnp.asarray(2.0), 3), jnp.arange(4.0)
f, how = _jax.aot("test_power_disk", _apply, m, x)
print(how, f(m, x)["y"].tolist())
"""


def _run(cache):
    env = {**os.environ, "TRANSIENT_JAX_CACHE": str(cache)}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = subprocess.run([sys.executable, "-c", _SCRIPT], env=env, cwd=root, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    how, values = out.stdout.strip().split(" ", 1)
    return how, values


def test_a_second_process_loads_the_exported_program_and_a_damaged_file_is_traced_again(tmp_path):
    expected = str([2.0 * k**3 for k in (0.0, 1.0, 2.0, 3.0)])
    assert _run(tmp_path) == ("traced", expected)
    assert _run(tmp_path) == ("disk", expected)
    (path,) = glob.glob(str(tmp_path / "export" / "test_power_disk-*.jaxexport"))
    with open(path, "wb") as f:
        f.write(b"not a program")
    assert _run(tmp_path) == ("traced", expected)
    assert _run(tmp_path) == ("disk", expected)


_INTEGRATE = """
import sys
import transient.process
transient.process.configure()
import numpy as np
from tests.integration.test_integrate import Relaxation
from transient.integration.integrate import integrate
from transient.integration.options import SolverOptions, StopRules
o = integrate(Relaxation(), np.array([2.0, 0.0, 0.0]), np.linspace(4.0, 40.0, 10), SolverOptions(method="Rodas5"), StopRules(40.0))
print(o.status, o.steps, "diffrax" in sys.modules)
"""


def test_a_run_that_loads_its_integrator_from_disk_never_imports_diffrax(tmp_path):
    """diffrax (slow to import) is needed only to trace a diffrax method's solve (Rodas5 here; the default BDF is
    this package's own loop and never needs it): a later process loads the exported program and classifies its
    outcome without it, with the same steps."""
    env = {**os.environ, "TRANSIENT_JAX_CACHE": str(tmp_path)}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    outs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", _INTEGRATE], env=env, cwd=root, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        outs.append(out.stdout.split())
    (status, steps, traced), (status2, steps2, loaded) = outs
    assert status == status2 == "steady" and steps == steps2
    assert traced == "True" and loaded == "False"
