"""Scenario files for tests, written next to the shipped ones' values."""

import os

SCENARIOS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenarios")


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)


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
