"""The CPU client's thread count (`transient._jax`): PJRT_NPROC is 1 unless the user set it, in the process and in
what it spawns. Each case is a fresh process: XLA reads the value once, when the client is made at the first
computation. What one thread buys (a Rodas5 step in ~0.8x the time on two cores) is a benchmark's measurement, in
the README, not a test's."""

import os
import subprocess
import sys

_PROBE = """
import os
import transient._jax
import jax.numpy as jnp
(jnp.ones((8, 8)) @ jnp.ones((8, 8))).block_until_ready()
print(os.environ.get("PJRT_NPROC", "unset"))
"""


def _probe(**env) -> str:
    base = {k: v for k, v in os.environ.items() if k != "PJRT_NPROC"}
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], env={**base, **env}, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.split()[-1]


def test_the_client_gets_one_thread_by_default():
    assert _probe() == "1"


def test_a_thread_count_the_user_set_is_left_as_it_is():
    assert _probe(PJRT_NPROC="2") == "2"
