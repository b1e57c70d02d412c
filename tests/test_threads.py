"""Library manners (`transient.process`): importing and calling the package changes no environment variable and
sets up no compilation cache of its caller's process; the `transient` command configures its own process (one
XLA thread unless PJRT_NPROC is set, the persistent cache). Each case is a fresh process: XLA reads the thread
count once, when the client is made at the first computation."""

import os
import subprocess
import sys

from .helpers import SCENARIOS

_LIBRARY = """
import os, json
import jax  # JAX's own import sets variables of its own (TF_CPP_MIN_LOG_LEVEL): the package's are what is measured
before = dict(os.environ)
import transient
p = transient.Parameters.from_flat(radius=5e-3, cylinder_density=2500, liquid_density=1000, viscosity=1.0,
                                   layer_thickness=3e-5, shear_modulus=9e4, poisson_ratio=0.25, angle_deg=10)
s = transient.steady_state(p)
assert s.u_c > 0
changed = sorted(k for k in set(before) | set(os.environ) if before.get(k) != os.environ.get(k))
print(json.dumps({"changed": changed, "cache": jax.config.jax_compilation_cache_dir, "x64": jax.config.jax_enable_x64}))
"""

_COMMAND = """
import os, sys
from transient.cli import main
code = main(["check", sys.argv[1]])
import jax
import transient._jax  # the numerics, loaded after the command configured its process, take its cache
print(code, os.environ.get("PJRT_NPROC", "unset"), os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
      jax.config.jax_compilation_cache_dir)
"""


def _probe(script: str, *args, **env) -> str:
    unset = ("PJRT_NPROC", "TRANSIENT_JAX_CACHE", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")
    base = {k: v for k, v in os.environ.items() if k not in unset}
    out = subprocess.run(
        [sys.executable, "-c", script, *args], env={**base, **env}, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.splitlines()[-1]


def test_calling_the_library_changes_no_environment_variable_and_sets_no_cache():
    """A steady solve (JAX loaded, float64 on: the one setting the numerics make) leaves os.environ as it was and
    JAX's compilation cache unset."""
    import json

    r = json.loads(_probe(_LIBRARY))
    assert r == {"changed": [], "cache": None, "x64": True}


def test_the_command_takes_one_thread_and_the_cache_for_its_process(tmp_path):
    """One XLA thread and one BLAS thread (NumPy is not loaded when the command configures its process)."""
    out = _probe(_COMMAND, os.path.join(SCENARIOS, "moderate_compliance.toml"), TRANSIENT_JAX_CACHE=str(tmp_path))
    assert out.split() == ["0", "1", "1", str(tmp_path)]


def test_a_thread_count_the_user_set_is_left_as_it_is(tmp_path):
    out = _probe(
        _COMMAND, os.path.join(SCENARIOS, "moderate_compliance.toml"), PJRT_NPROC="2", OPENBLAS_NUM_THREADS="2"
    )
    assert out.split()[:3] == ["0", "2", "2"]


def test_bad_settings_are_named():
    import pytest

    import transient

    for key, value in (("threads", 0), ("threads", True), ("threads", 1.5), ("cache", 3)):
        with pytest.raises(transient.SettingError, match=f"{key} = "):
            transient.configure(**{key: value})
