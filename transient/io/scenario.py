"""Scenario files: TOML with keys in words and SI units in the key names.

A scenario is data. `load` reads one file (following `extends = "other.toml"`, whose keys the
file overrides), checks every key against `SCHEMA` (the physical sections here, the run sections from
`transient.io.settings`), and returns a `Scenario`: the validated parameters and the typed settings. Every
problem is a `ScenarioError` naming the file, the key, its line where it can be found, and what is allowed.
"""

from __future__ import annotations

import codecs
import dataclasses
import math
import os
import re

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]

from ..errors import ParameterError, ScenarioError, SettingError
from ..models.scenes import get as get_scene
from ..models.scenes import names as scene_names
from ..physics.params import FLAT_FIELDS, Parameters, wall_law_choices
from . import settings as st

# section -> key -> (flat parameter name or None, type, required)
SCHEMA: dict[str, dict[str, tuple]] = {
    "cylinder": {"radius_m": ("radius", float, True), "density_kg_m3": ("cylinder_density", float, True)},
    "liquid": {"density_kg_m3": ("liquid_density", float, True), "viscosity_Pa_s": ("viscosity", float, True)},
    "layer": {
        "model": ("wall_law", str, False),
        "thickness_m": ("layer_thickness", float, True),
        "shear_modulus_Pa": ("shear_modulus", float, False),
        "lame_lambda_Pa": ("lame_lambda", float, False),
        "youngs_modulus_Pa": ("youngs_modulus", float, False),
        "poisson_ratio": ("poisson_ratio", float, False),
    },
    "incline": {"angle_deg": ("angle_deg", float, True), "gravity_m_s2": ("gravity", float, False)},
    **{name: {key: (None, spec.type, False) for key, spec in cls.KEYS.items()} for name, cls in st.SECTIONS.items()},
}
TOP_LEVEL = {"description": str, "extends": str}


def schema() -> dict[str, dict[str, tuple]]:
    """`SCHEMA` with the keys of their own that the registered scenes add to [scene] (`AbstractScene.own_keys`)."""
    own = {name: (None, spec.type, False) for name, spec in st.own_scene_keys().items()}
    return {**SCHEMA, "scene": SCHEMA["scene"] | own} if own else SCHEMA


SWEEP_KEYS = {"base": "'base'", "axes": "an [axes] table"}  # a sweep file's top-level keys, which no scenario has


def sweep_marks(table: dict) -> str:
    """What makes a TOML file's table a sweep's rather than a scenario's ("'base' and an [axes] table"), or "" for a
    scenario: the one test of which kind a file is (`transient.sweeps.is_sweep` and both readers use it)."""
    return " and ".join(words for key, words in SWEEP_KEYS.items() if key in table)


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A loaded scenario: its validated parameters, the merged table and its text (the file's, or for one built in
    code the table written as TOML). `source` is the file text whose lines `where` names ("" when built from a
    table), `in_code` the "section.key" names set in code since (`replace`)."""

    path: str
    parameters: Parameters
    table: dict
    text: str
    initial: st.InitialSettings
    scene: st.SceneSettings
    solver: st.SolverSettings
    stop: st.StopSettings
    output: st.OutputSettings
    description: str = ""
    source: str = ""
    in_code: frozenset[str] = frozenset()

    @property
    def restart_path(self) -> str | None:
        """initial.restart_file, a relative path taken from the scenario's folder; None unless initial.kind is
        'restart'."""
        path = self.initial.restart_file
        if self.initial.kind != "restart" or not path:
            return None
        return path if os.path.isabs(path) else os.path.join(os.path.dirname(os.path.abspath(self.path)), path)

    def inputs(self) -> list[tuple[str, str]]:
        """The files a run reads, (path, what it is): an output path must be none of them."""
        out = [(self.path, "the scenario file")]
        if self.restart_path:
            out.append((self.restart_path, "the restart file (initial.restart_file)"))
        return out

    def where(self, key: str) -> str:
        """'file:line' of a key ("section.key"); the file alone if the key is not written in it, and
        'file (set in code)' for a key `replace` set."""
        return _located(self.path, self.source, self.in_code, key)

    def error(self, e: SettingError) -> ScenarioError:
        """A setting error as a ScenarioError naming this file and the key's line."""
        return ScenarioError(f"{self.where(e.key)}: {e}")

    def resolved_toml(self) -> str:
        """The merged table (after `extends`) as TOML text: self-contained, loadable on its own."""
        top = {"description": self.description} if self.description else {}
        return dumps({**top, **{k: v for k, v in self.table.items() if isinstance(v, dict)}})

    @classmethod
    def from_dict(cls, table: dict, path: str = "<in code>") -> Scenario:
        """A scenario from its table ({"cylinder": {"radius_m": ...}, ...}, the keys of a file), checked as `load`
        checks a file; `extends` is taken relative to the working folder. `path` names it in errors and is the
        folder a relative restart file is read from."""
        if not isinstance(table, dict):
            raise ScenarioError(f"table = {_brief(table)} ({type(table).__name__}): expected a dict of sections")
        table = {k: dict(v) if isinstance(v, dict) else v for k, v in table.items()}
        parent = table.pop("extends", None)
        if parent is not None:
            if not isinstance(parent, str):
                raise ScenarioError(f"{path}: 'extends' must be a file name (string)")
            base, _ = _read(parent)
            table = _merge(base, table)
        return _from_table(path, table, dumps(table), source="")

    def replace(self, changes: dict | None = None, **sections) -> Scenario:
        """A copy with some keys changed, checked again: `changes` maps "section.key" to a value
        ({"incline.angle_deg": 5.0}); `sections` take whole tables' changes (incline={"angle_deg": 5.0}). Naming an
        elastic constant of the layer drops the ones it replaces: given alone, it is paired with the layer's Poisson
        ratio (or, for the Poisson ratio, its shear modulus); naming one key of a pair that says one thing two ways
        (`settings.ALTERNATIVES`: initial.gap_m or initial.gap_over_steady, ...) drops the other."""
        for name, keys in sections.items():
            if not isinstance(keys, dict):
                raise ScenarioError(f"{self.path}: {name} = {_brief(keys)}: expected a dict of that section's keys")
        if changes is not None and not isinstance(changes, dict):
            raise ScenarioError(f"{self.path}: changes = {_brief(changes)}: expected a dict of 'section.key' to values")
        over: dict = {name: dict(keys) for name, keys in sections.items()}
        for key, value in (changes or {}).items():
            section, dot, name = key.partition(".")
            if not dot:
                raise ScenarioError(f"{self.path}: change {key!r}: expected 'section.key' (e.g. 'incline.angle_deg')")
            over.setdefault(section, {})[name] = value
        in_code = self.in_code | {f"{s}.{k}" for s, keys in over.items() for k in keys}
        table = {k: dict(v) if isinstance(v, dict) else v for k, v in self.table.items()}
        given = set(over.get("layer", {})) & ELASTIC_KEYS
        if given:
            layer = table.setdefault("layer", {})
            for k in ELASTIC_KEYS - given:
                layer.pop(k, None)
            if len(given) == 1:
                partner = "shear_modulus_Pa" if given == {"poisson_ratio"} else "poisson_ratio"
                layer[partner] = getattr(self.parameters.layer, partner.removesuffix("_Pa"))
                in_code |= {f"layer.{partner}"}
        for pair in st.ALTERNATIVES:  # a key given in code replaces its other spelling in the file
            for mine, other in (pair, pair[::-1]):
                section, _, name = mine.partition(".")
                if name in over.get(section, {}) and isinstance(table.get(section), dict):
                    table[section].pop(other.partition(".")[2], None)
        for section, keys in over.items():
            if isinstance(table.get(section), dict):
                table[section].update(keys)
            else:
                table[section] = keys
        if self.description and "description" not in table:
            table["description"] = self.description
        return _from_table(self.path, table, dumps(table), source=self.source, in_code=in_code)


ELASTIC_KEYS = {"shear_modulus_Pa", "lame_lambda_Pa", "youngs_modulus_Pa", "poisson_ratio"}
"""The layer's elastic constants: a scenario gives one pair."""


def toml_value(v) -> str:
    """A value as TOML: booleans, strings (escaped), numbers (NumPy's too), lists."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def dumps(table: dict) -> str:
    """The one TOML writer of scenarios and sweeps: top-level values first, then each [section]."""
    lines = [f"{k} = {toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    for section, keys in table.items():
        if isinstance(keys, dict):
            lines.append(f"\n[{section}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in keys.items()]
    return "\n".join(lines).lstrip("\n") + "\n"


def where_in(path: str, text: str, key: str) -> str:
    """file:line of the first line assigning `key` (bare, or quoted like a sweep's "section.key") in a TOML text,
    else the file."""
    for i, line in enumerate(text.splitlines(), 1):
        if re.match(rf"""\s*(["']?){re.escape(key)}\1\s*=""", line):
            return f"{path}:{i}"
    return path


def _where(path: str, text: str, key: str) -> str:
    return where_in(path, text, key.split(".")[-1])


def _located(path: str, source: str, in_code: frozenset[str], key: str) -> str:
    """Where a key ("section.key", or a top-level name) is set: 'path (set in code)' for one in `in_code`, else its
    line in the file text `source` (`where_in`)."""
    return f"{path} (set in code)" if key in in_code else _where(path, source, key)


def read_toml(path: str) -> tuple[dict, str]:
    """A TOML file's table and its text; an unreadable or invalid file is a ScenarioError naming it."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read ({e.strerror})") from None
    text = _text(path, raw)
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{path}: not valid TOML: {e}") from None


# byte-order marks of the other Unicode encodings an editor may save in (UTF-32's first: it starts as UTF-16's)
_BOMS = (
    (codecs.BOM_UTF32_LE, "UTF-32"),
    (codecs.BOM_UTF32_BE, "UTF-32"),
    (codecs.BOM_UTF16_LE, "UTF-16"),
    (codecs.BOM_UTF16_BE, "UTF-16"),
)


def _text(path: str, raw: bytes) -> str:
    """A TOML file's bytes as text: UTF-8 without a byte-order mark (TOML's one encoding), else a ScenarioError
    saying what the file is."""
    if raw.startswith(codecs.BOM_UTF8):
        raise ScenarioError(
            f"{path}: starts with a UTF-8 byte-order mark (BOM, bytes EF BB BF), which TOML does not allow: "
            "save it as UTF-8 without a BOM"
        )
    for bom, encoding in _BOMS:
        if raw.startswith(bom):
            raise ScenarioError(
                f"{path}: not a TOML text file: it is {encoding} text (byte-order mark {bom.hex(' ').upper()}); "
                "allowed UTF-8 text: save it as UTF-8"
            )
    nul = raw.find(b"\0")
    if nul >= 0:
        raise ScenarioError(
            f"{path}: not a TOML text file: it holds a NUL byte at offset {nul} (UTF-16 or UTF-32 "
            "text, or binary data); allowed UTF-8 text"
        )
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw.count(b"\n", 0, e.start) + 1
        raise ScenarioError(
            f"{path}:{line}: not a TOML text file: byte 0x{raw[e.start]:02X} at offset {e.start} is not UTF-8 "
            f"({e.reason}); allowed UTF-8 text: save it as UTF-8"
        ) from None


def _read(path: str, seen: tuple = ()) -> tuple[dict, str]:
    path = os.path.abspath(path)
    if path in seen:
        raise ScenarioError(f"{path}: 'extends' forms a cycle through {list(seen)}")
    table, text = read_toml(path)
    marks = sweep_marks(table)
    if marks:
        by = f"{seen[-1]}: 'extends' = {path!r}" if seen else path
        raise ScenarioError(
            f"{by}: expected a scenario file, given a sweep file (it has {marks}); "
            "`transient sweep` runs a sweep, `transient check` checks it"
        )
    parent = table.pop("extends", None)
    if parent is None:
        return table, text
    if not isinstance(parent, str):
        raise ScenarioError(f"{_where(path, text, 'extends')}: 'extends' must be a file name (string)")
    base, _ = _read(os.path.join(os.path.dirname(path), parent), seen + (path,))
    return _merge(base, table), text


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def _check_type(value, typ, what: str):
    """value converted to typ (int -> float allowed; a tuple of types: the first that fits), or a ScenarioError naming
    the key."""
    if isinstance(typ, tuple):
        for t in typ:
            try:
                return _check_type(value, t, what)
            except ScenarioError:
                pass
        raise ScenarioError(f"{what} = {value!r} must be " + " or ".join(f"a {t.__name__}" for t in typ))
    if typ is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{what} = {value!r} must be a number")
        if not math.isfinite(value):
            raise ScenarioError(f"{what} = {value!r} must be finite")
        return float(value)
    if typ is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{what} = {value!r} must be an integer")
        return value
    if typ is list:
        if not isinstance(value, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        ):
            raise ScenarioError(f"{what} = {value!r} must be a list of numbers")
        if not all(math.isfinite(v) for v in value):
            raise ScenarioError(f"{what} = {value!r} must hold finite numbers")
        return [float(v) for v in value]
    if not isinstance(value, typ):
        raise ScenarioError(f"{what} = {value!r} must be a {typ.__name__}")
    return value


def load(path: str) -> Scenario:
    """Read and validate a scenario file."""
    table, text = _read(path)
    return _from_table(path, table, text, source=text)


def _from_table(path: str, table: dict, text: str, source: str, in_code: frozenset[str] = frozenset()) -> Scenario:
    """A Scenario from a merged table, checked; errors name `path` and the key's line in `source` (the file's text;
    "" for a table built in code), or say "set in code" for the keys in `in_code`."""
    where = lambda key: _located(path, source, in_code, key)  # noqa: E731

    for key, value in table.items():
        if key in TOP_LEVEL:
            if not isinstance(value, TOP_LEVEL[key]):
                raise ScenarioError(f"{where(key)}: '{key}' must be a string")
        elif key not in SCHEMA:
            allowed = sorted(set(SCHEMA) | set(TOP_LEVEL))
            raise ScenarioError(f"{where(key)}: unknown key '{key}'; allowed: {allowed}")
        elif not isinstance(value, dict):
            raise ScenarioError(f"{where(key)}: '{key}' must be a table [{key}]")
    flat: dict = {}
    for section, keys in SCHEMA.items():
        given = table.get(section, {})
        _check_keys(path, section, given, where)
        flat |= {name: given[key] for key, (name, _, _) in keys.items() if name is not None and key in given}
    model = table.get("layer", {}).get("model", "auto")
    if model not in wall_law_choices():
        raise ScenarioError(f"{where('layer.model')}: 'layer.model' = {model!r}; allowed: {list(wall_law_choices())}")
    try:
        params = Parameters.from_flat(**flat)
    except ParameterError as e:
        key = next((f"{s}.{k}" for s, ks in SCHEMA.items() for k, v in ks.items() if v[0] == e.field), e.field)
        raise ScenarioError(
            f"{where(key)}: '{key}' ({e.field}) = {e.value!r} is invalid: allowed {e.allowed}"
        ) from None
    sections = _settings(table, where)
    return Scenario(
        path=path,
        parameters=params,
        table=table,
        text=text,
        description=table.get("description", ""),
        source=source,
        in_code=frozenset(in_code),
        **sections,
    )


def _check_keys(path: str, section: str, given: dict, where) -> None:
    """A section's keys known, the required ones given, each value's type checked and converted in place."""
    keys = schema()[section]
    for key in given:
        if key not in keys:
            raise ScenarioError(f"{where(f'{section}.{key}')}: unknown key '{section}.{key}'; allowed: {sorted(keys)}")
    for key, (name, typ, required) in keys.items():
        if key not in given:
            if required:
                raise ScenarioError(f"{path}: missing key '{section}.{key}' (SI units: {FLAT_FIELDS.get(name, '')})")
            continue
        given[key] = _check_type(given[key], typ, f"{where(f'{section}.{key}')}: '{section}.{key}'")


def _settings(table: dict, where) -> dict:
    """The run sections of a type-checked table as typed settings: each key's range and the cross-key rules
    (`transient.io.settings`), errors naming the key."""
    try:
        return {name: cls.from_table(table.get(name, {})) for name, cls in st.SECTIONS.items()}
    except SettingError as e:
        raise ScenarioError(f"{where(e.key)}: {e}") from None


def validate(scenario) -> Scenario:
    """A Scenario given in code (from `load`, or changed since with `dataclasses.replace`) checked as `load` checks a
    file, by the same functions: its parameters and its run settings' types, ranges and cross-key rules. Returns it;
    raises a ScenarioError naming the key, the value and what is allowed."""
    if not isinstance(scenario, Scenario):
        raise ScenarioError(
            f"scenario = {_brief(scenario)} ({type(scenario).__name__}): expected a Scenario (from "
            "transient.load_scenario) or a scenario file's path"
        )
    if not isinstance(scenario.parameters, Parameters):
        raise ScenarioError(
            f"{scenario.path}: parameters = {_brief(scenario.parameters)}: expected a transient.Parameters"
        )
    table = {}
    for name, cls in st.SECTIONS.items():
        settings = getattr(scenario, name)
        if not isinstance(settings, cls):
            raise ScenarioError(
                f"{scenario.path}: {name} = {_brief(settings)}: expected a transient.io.settings.{cls.__name__}"
            )
        values = {key: getattr(settings, key) for key in cls.KEYS if getattr(settings, key) is not None}
        values |= dict(getattr(settings, "own", ()))  # a plug-in scene's keys of its own
        table[name] = {k: list(v) if isinstance(v, tuple) else v for k, v in values.items()}

    def where(key: str) -> str:  # the file's line where the value is the file's, else "set in code"
        section, _, name = key.partition(".")
        given = table.get(section, {}).get(name)
        in_file = scenario.table.get(section, {}) if isinstance(scenario.table, dict) else {}
        return scenario.where(key) if name in in_file and in_file[name] == given else f"{scenario.path} (set in code)"

    for name in st.SECTIONS:
        _check_keys(scenario.path, name, table[name], where)
    _settings(table, where)
    return scenario


def _brief(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def unused_settings(scenario: Scenario, verb: str = "run") -> list[str]:
    """Warnings for settings the file gives but the run (or `verb`) does not use, each naming the key."""
    t = scenario.table
    given = {f"{s}.{k}" for s, keys in t.items() if isinstance(keys, dict) for k in keys}
    out = []
    kind = scenario.scene.kind
    scene = get_scene(kind)
    for key in sorted(k for k in given if k.startswith("scene.") and k != "scene.kind"):
        name = key.partition(".")[2]
        users = [s for s in scene_names() if get_scene(s).reads(name)]
        # a nonzero torque on a scene that reads none is refused by the settings; a zero one goes unremarked
        if not scene.reads(name) and users and name != "torque_N":
            needs = " or ".join(f"scene.kind = {s!r}" for s in users)
            out.append(f"{key} is not used: it needs {needs} (the file has {kind!r})")
    if "initial.restart_file" in given and scenario.initial.kind != "restart":
        out.append(
            f"initial.restart_file is not used: it needs initial.kind = 'restart' (the file has {scenario.initial.kind!r})"
        )
    if scenario.initial.kind not in ("rest", "restart"):
        for key in ("initial.load_ramp_s", "initial.load_ramp_gap_times"):
            if key in given:
                out.append(
                    f"{key} is not used: the loads start at their full values (initial.kind = "
                    f"{scenario.initial.kind!r}); a ramp needs initial.kind = 'rest' or 'restart'"
                )
    if scene.kinematics_given:
        for key in ("initial.gap_m", "initial.gap_over_steady"):
            if key in given:
                out.append(f"{key} is not used: a prescribed scene starts at its first scene.gap_m")
    if verb == "steady" and "scene.kind" in given and not scene.buoyancy_steady:
        out.append(
            f"scene.kind = {kind!r} is not used: `transient steady` solves the torque-free buoyancy-driven state"
        )
    return out
