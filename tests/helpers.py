"""Scenario files for tests, written next to the shipped ones' values."""

import os

from transient.io.scenario import toml_value  # the package's one TOML writer

SCENARIOS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenarios")


def write_scenario(path, extends=None, **sections):
    """Write a scenario TOML; sections given as dicts, e.g. solver={"rtol": 1e-6}."""
    lines = []
    if extends:
        lines.append(f'extends = "{os.path.join(SCENARIOS, extends)}"')
    for name, keys in sections.items():
        lines.append(f"[{name}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in keys.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return str(path)
