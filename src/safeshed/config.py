"""The configuration, read once.

YAML files are merged as Snakemake merges ``--configfile`` (later files win, key by key),
checked against ``workflow/schemas/config.schema.yaml`` (no unknown keys anywhere), every
number finite, then against the rules between keys, and turned into a frozen ``Config`` of
the settings dataclasses (safeshed.settings and safeshed.envelope, the layer below this
module: it imports nothing of the case, the simulator, the learning or the evaluation). Each
error is an InputError naming where the bad value came from (the file, or the command-line
argument, that set it last), the key and the value.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from safeshed.envelope import Envelope
from safeshed.errors import InputError
from safeshed.settings.ars import ARSArgs
from safeshed.settings.case import CaseSpec, parse_case_spec
from safeshed.settings.environment import (
    EnvironmentSettings,
    Task,
    evaluation_tasks,
    grid_durations,
    training_tasks,
)
from safeshed.settings.feasibility import FeasibilitySettings
from safeshed.settings.reward import RewardSpec
from safeshed.settings.sensitivity import SensitivitySettings
from safeshed.settings.simulation import SimulationSettings, parse_settings
from safeshed.settings.uvls import UVLSStage
from safeshed.yamlfile import read_yaml

DEFAULT_CONFIG = Path("config/config.yaml")
SCHEMA = Path("workflow/schemas/config.schema.yaml")
README = Path("config/README.md")
# The checkout this package runs from (an editable install or PYTHONPATH=src).
CHECKOUT = Path(__file__).resolve().parents[2]
# Where the settings of the Snakemake scripts come from: the Snakefile checked the files.
WORKFLOW = "the workflow's configuration"

# The fault buses of the paper's claims (safeshed.eval.summary.CLAIMS; a test holds them
# equal): importing that module here would cost the command line seconds (scipy).
CLAIM_BUSES = (4, 7)

Layer = tuple[str, Mapping]  # (where it came from: a file or an argument, its keys)


# -- where things are -------------------------------------------------------------------------

def find_project(start: Path | None = None) -> Path | None:
    """The project folder (holding config/config.yaml and the schema): the working directory
    or a folder above it, else the checkout this package runs from; None when neither is."""
    start = (Path.cwd() if start is None else Path(start)).resolve()
    for folder in (start, *start.parents, CHECKOUT):
        if (folder / DEFAULT_CONFIG).is_file() and (folder / SCHEMA).is_file():
            return folder
    return None


def project_dir() -> Path:
    found = find_project()
    if found is None:
        raise InputError(f"no safeshed project found from {Path.cwd()} (a folder holding "
                         f"{DEFAULT_CONFIG} and {SCHEMA}): run safeshed inside the project "
                         f"folder, or install the package from it (pip install -e PROJECT)")
    return found


def default_config() -> Path:
    """The project's config/config.yaml (relative when the project is the working folder)."""
    project = project_dir()
    return DEFAULT_CONFIG if project == Path.cwd().resolve() else project / DEFAULT_CONFIG


@functools.cache
def _schema_at(path: Path) -> dict:
    document = read_yaml(path)
    return _inline_refs(document, document.get("$defs", {}))


def _inline_refs(node: Any, defs: Mapping) -> Any:
    """The schema with each local ``$ref: "#/$defs/<name>"`` replaced by that definition
    (the node's own keys on top): one copy of a section's keys in the file, plain nodes for
    the validator and the table of keys."""
    if isinstance(node, list):
        return [_inline_refs(item, defs) for item in node]
    if not isinstance(node, dict):
        return node
    node = {k: _inline_refs(v, defs) for k, v in node.items() if k != "$defs"}
    ref = node.pop("$ref", None)
    if ref is None:
        return node
    return {**_inline_refs(defs[ref.removeprefix("#/$defs/")], defs), **node}


def schema() -> dict:
    """The schema of the code that runs (its checkout's), else the project's."""
    path = CHECKOUT / SCHEMA
    return _schema_at(path if path.is_file() else project_dir() / SCHEMA)


# -- merging, with the origin of every key ----------------------------------------------------

def merge(base: dict, override: dict) -> dict:
    """Deep merge as Snakemake merges ``--configfile``: mappings merge, other values replace."""
    return merge_layers([("base", base), ("override", override)])[0]


def merge_layers(layers: Sequence[Layer]) -> tuple[dict, dict[tuple[str, ...], str]]:
    """The merged mapping and, for every key path, the layer that set it last."""
    data: dict = {}
    origins: dict[tuple[str, ...], str] = {}
    for name, mapping in layers:
        data = _merge(data, mapping, origins, name, ())
    return data, origins


def _merge(base: dict, override: Mapping, origins: dict, name: str, prefix: tuple) -> dict:
    merged = dict(base)
    for key, value in override.items():
        path = (*prefix, str(key))
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value, origins, name, path)
            continue
        for old in [p for p in origins if p[:len(path)] == path]:
            del origins[old]
        merged[key] = value
        _mark(value, origins, name, path)
    return merged


def _mark(value: Any, origins: dict, name: str, path: tuple) -> None:
    origins[path] = name
    if isinstance(value, dict):
        for key, item in value.items():
            _mark(item, origins, name, (*path, str(key)))


def _origin(origins: Mapping[tuple[str, ...], str], field: str | None, default: str) -> str:
    """The layer of ``field`` ('a.b[0].c'), or of its nearest parent that has one."""
    # list indices dropped; an empty key ('ars.' is the key '' of ars) kept
    text = re.sub(r"\[\d*\]", "", field or "")
    parts = tuple(text.split(".")) if text else ()
    while parts:
        if parts in origins:
            return origins[parts]
        parts = parts[:-1]
    return default


def read_layers(paths: Sequence[str | Path]) -> list[Layer]:
    layers = []
    for path in paths:
        data = read_yaml(Path(path))
        if not isinstance(data, dict):
            raise InputError("a configuration file must be a mapping of keys", file=path)
        layers.append((str(path), data))
    return layers


def load_config(paths: Sequence[str | Path]) -> dict[str, Any]:
    """The merged mapping of ``paths``, unchecked: for code that draws the mapping as it is
    (safeshed.figures.oneline's script); everything else takes ``read_config``'s Config."""
    return merge_layers(read_layers(paths))[0]


# -- checking ---------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class EvaluationSettings:
    figure_seed: int
    standard_method: str
    safe_method: str
    confidence: float


@dataclasses.dataclass(frozen=True)
class ParallelSettings:
    backend: str
    dask_scheduler: str


@dataclasses.dataclass(frozen=True)
class MethodSettings:
    """A ``methods`` entry: its ARS settings and what it changes of the run for itself."""

    args: ARSArgs | None  # with seed 0; None when the mapping had no ars section
    tasks: str  # "all" training tasks, or the "feasible" ones (the feasibility table's)
    environment: tuple  # (key, value) of its keys of the environment section (): the run's
    seeds: tuple[int, ...] | None  # None: the top-level seeds


@dataclasses.dataclass(frozen=True)
class Config:
    """A checked configuration, the one the code below the boundary (the command line, the
    workflow's scripts, the tests' fixtures) is handed: it parses nothing again. A section
    the mapping did not hold (Snakemake hands each script only the sections its rule
    reads) is None."""

    source: str  # the files (or "the workflow's configuration") it came from, for errors
    data_json: str  # the checked mapping, as JSON: what hashes and provenance record
    case: CaseSpec | None = None
    simulation: SimulationSettings | None = None
    envelope: Envelope | None = None
    reward: RewardSpec | None = None
    environment: EnvironmentSettings | None = None
    training_tasks: tuple[Task, ...] | None = None
    evaluation_tasks: tuple[Task, ...] | None = None
    grid_durations_s: tuple[float, ...] | None = None
    uvls_stages: tuple[UVLSStage, ...] | None = None
    ars: ARSArgs | None = None  # of the ars section (seed 0, no method's keys)
    methods: tuple[tuple[str, MethodSettings], ...] | None = None  # (method, its settings)
    seeds: tuple[int, ...] | None = None
    parallel: ParallelSettings | None = None
    evaluation: EvaluationSettings | None = None
    feasibility: FeasibilitySettings | None = None
    sensitivity: SensitivitySettings | None = None
    origins: tuple = ()  # (key path, the layer that set it) of every key

    def as_dict(self) -> dict:
        """A fresh copy of the checked mapping."""
        return json.loads(self.data_json)

    def method(self, method: str) -> MethodSettings:
        methods = dict(self.methods or ())
        if method not in methods:
            raise InputError(f"unknown method; configured: {sorted(methods)}",
                             file=self.source, field="methods", value=method)
        return methods[method]

    def ars_args(self, method: str, seed: int):
        """ARSArgs of ``method`` with ``seed``."""
        args = self.method(method).args
        if args is None:
            raise InputError("the ARS settings of a method need the ars section",
                             file=self.source, field="ars")
        return dataclasses.replace(args, seed=seed)

    def method_seeds(self, method: str) -> tuple[int, ...]:
        """The seeds ``method`` is trained with: its own, else the top-level ``seeds``."""
        return self.method(method).seeds or self.seeds

    def for_method(self, method: str) -> Config:
        """This configuration as ``method`` trains and is evaluated in it: the method's
        ``environment`` keys over the section's (the check of the whole configuration has
        checked the merged section). Itself when the method changes nothing, or when this
        configuration has no environment section."""
        override = dict(self.method(method).environment)
        if not override or self.environment is None:
            return self
        data = self.as_dict()
        data["environment"] = {**data["environment"], **override}
        with self.located():
            return dataclasses.replace(_typed(data, self.source), origins=self.origins)

    def check_fault(self, duration_s: float, flag: str) -> None:
        """A fault of ``duration_s`` (set by ``flag``) runs long enough to be judged: the
        rule between the horizon and the configured faults (check_horizon), for this one."""
        with self.located():
            check_horizon(self.as_dict(), lambda f: _origin(dict(self.origins), f, self.source),
                          (duration_s, flag))

    def locate(self, exc: InputError) -> InputError:
        """An error of code that took this configuration, naming the layer of its key
        instead of ``source``."""
        if exc.file not in (None, self.source):
            return exc
        return exc.located(_origin(dict(self.origins), exc.field, self.source))

    @contextlib.contextmanager
    def located(self):
        """Around code that took this configuration: its errors about a key (with no file,
        or ``source``) name the layer that set the key."""
        try:
            yield
        except InputError as exc:
            raise self.locate(exc) from None


def read_config(paths: Sequence[str | Path] | None = None, arguments: Sequence[Layer] = (),
                configured_faults: bool = True) -> Config:
    """The checked configuration of ``paths`` (default: the project's config/config.yaml)
    with the ``arguments`` layers (command-line settings, named by their flags) on top.
    A relative ``case.tables_dir`` is taken from the project folder (``_typed``).
    ``configured_faults``: see ``check``."""
    if not paths:
        paths = [default_config()]
    layers = [*read_layers(paths), *arguments]
    data, origins = merge_layers(layers)
    return check(data, origins, " + ".join(name for name, _ in layers), configured_faults)


def check_workflow_config(config: dict, files: Sequence[str | Path],
                          overrides: Mapping | None = None) -> Config:
    """``check`` for the Snakefile, which then runs on what was checked: ``config`` (Snakemake's
    merge of ``files`` and of ``snakemake --config``'s ``overrides``) is replaced in place.

    Snakemake reads the files as YAML 1.1 (``1e-5`` a string, a key given twice silently the
    last), and a ``--config`` value nested or in a list as strings (``seeds=[0,1]`` is
    ``['0', '1']``): the files are read again here as the command line reads them, and each
    string of ``overrides`` that YAML 1.2 reads as a number or a boolean is that."""
    layers = read_layers([f for f in files if Path(f).is_file()])
    if overrides:
        layers.append(("snakemake --config", _scalars(dict(overrides))))
    data, origins = merge_layers(layers)
    checked = check(data, origins, " + ".join(name for name, _ in layers))
    config.clear()
    config.update(checked.as_dict())
    return checked


def _scalars(value: Any) -> Any:
    """``value`` with each string that YAML 1.2 reads as a number or a boolean replaced by it."""
    if isinstance(value, dict):
        return {key: _scalars(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_scalars(item) for item in value]
    if isinstance(value, str):
        from ruamel.yaml import YAML
        from ruamel.yaml.error import YAMLError

        try:
            parsed = YAML(typ="safe", pure=True).load(value)
        except (YAMLError, ValueError):
            return value
        if isinstance(parsed, bool | int | float):
            return parsed
    return value


def config_from_sections(sections: Mapping, source: str = WORKFLOW) -> Config:
    """The checked Config of some sections: those a Snakemake rule hands its script, or a
    mapping a test made (``source`` names it in errors)."""
    return check(json.loads(json.dumps(dict(sections))), {}, source)


def check(data: dict, origins: Mapping[tuple[str, ...], str], source: str,
          configured_faults: bool = True) -> Config:
    """The Config of ``data``, every key checked; errors name the key's layer in ``origins``.
    ``configured_faults`` False: the run's faults are not the configured ones (a command of
    its own fault checks it with Config.check_fault), whose horizon rule is left out."""
    try:
        config = _check(data, source, lambda field: _origin(origins, field, source),
                        configured_faults)
    except InputError as exc:
        if exc.file is not None:
            raise
        raise exc.located(_origin(origins, exc.field, source)) from None
    return dataclasses.replace(config, origins=tuple(origins.items()))


def _check(data: dict, source: str, origin_of, configured_faults: bool = True) -> Config:
    if not isinstance(data, dict):
        raise InputError("a configuration must be a mapping of keys")
    _check_finite(data, "")
    full = schema()
    # a script's rule hands it only some sections: require those
    present = {**full, "required": [k for k in full.get("required", ()) if k in data]}
    _check_schema(data, present)
    _check_cross_keys(data, origin_of, configured_faults)
    return _typed(data, source)


def _check_finite(value: Any, path: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError("must be a finite number", field=path, value=value)
    if isinstance(value, dict):
        for key, item in value.items():
            _check_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            _check_finite(item, f"{path}[{k}]")


_SCHEMA_WORDS = {
    "minItems": "needs at least {} entries",
    "maxItems": "takes at most {} entries", "enum": "must be one of {}",
    "type": "must be of type {}", "pattern": "must match {}", "minLength": "must not be empty",
    "uniqueItems": "lists an entry twice", "minProperties": "needs at least {} entries",
}


def _check_schema(data: dict, schema_: dict) -> None:
    import jsonschema

    error = jsonschema.exceptions.best_match(
        jsonschema.Draft202012Validator(schema_).iter_errors(data))
    if error is None:
        return
    field = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path)
    field = field.lstrip(".")
    join = (lambda key: f"{field}.{key}" if field else key)  # noqa: E731
    if error.validator == "additionalProperties":
        known = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(known))
        raise InputError(f"unknown key (a typo?); the keys here are {', '.join(known)}",
                         field=join(extra[0]))
    if error.validator == "required":
        missing = next(k for k in error.validator_value if k not in error.instance)
        raise InputError("missing", field=join(missing))
    if error.validator == "propertyNames":
        raise InputError(f"{error.message}", field=field)
    if error.validator in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        message = _bounds(error.schema)
    else:
        words = _SCHEMA_WORDS.get(error.validator)
        message = words.format(error.validator_value) if words else error.message
    value = error.instance
    raise InputError(message, field=field or None,
                     value=value if len(repr(value)) <= 80 else None)


def _bounds(node: dict) -> str:
    """'must lie in [0, 1]', 'must be > 0' ...: the range of a number of the schema."""
    low = ("[", node["minimum"]) if "minimum" in node else (
        ("(", node["exclusiveMinimum"]) if "exclusiveMinimum" in node else None)
    high = ("]", node["maximum"]) if "maximum" in node else (
        (")", node["exclusiveMaximum"]) if "exclusiveMaximum" in node else None)
    if low and high:
        return f"must lie in {low[0]}{low[1]}, {high[1]}{high[0]}"
    if low:
        return f"must be {'>=' if low[0] == '[' else '>'} {low[1]}"
    return f"must be {'<=' if high[0] == ']' else '<'} {high[1]}"


def _check_cross_keys(data: dict, origin_of, configured_faults: bool = True) -> None:
    """The rules between keys that the schema cannot say. The error names the file of the
    key it is about, and its message the file of the other key."""
    methods, trained = data.get("methods"), data.get("trained_methods")
    if methods is not None and trained is not None:
        unknown = sorted(set(trained) - set(methods))
        if unknown:
            raise InputError(f"{unknown} are not keys of 'methods' ({sorted(methods)}, set in "
                             f"{origin_of('methods')})",
                             field="trained_methods", value=trained)
    evaluation = data.get("evaluation")
    if evaluation is not None and trained is not None:
        for role in ("standard_method", "safe_method"):
            if evaluation[role] not in trained:
                raise InputError(f"is not one of 'trained_methods' ({trained}, set in "
                                 f"{origin_of('trained_methods')})",
                                 field=f"evaluation.{role}", value=evaluation[role])
    if evaluation is not None and data.get("seeds") is not None:
        for role in ("standard_method", "safe_method"):
            entry = (methods or {}).get(evaluation[role], {})
            key = f"methods.{evaluation[role]}.seeds" if "seeds" in entry else "seeds"
            seeds = entry.get("seeds", data["seeds"])
            if evaluation["figure_seed"] not in seeds:
                raise InputError(f"is not one of '{key}' ({seeds}, set in {origin_of(key)}), "
                                 f"the seeds of evaluation.{role}",
                                 field="evaluation.figure_seed", value=evaluation["figure_seed"])
    for method, entry in (methods or {}).items():
        if entry.get("tasks") == "feasible" and entry.get("environment"):
            raise InputError("cannot be 'feasible' with an environment override: the feasibility "
                             "search runs in the run's environment; drop one of the two",
                             field=f"methods.{method}.tasks", value="feasible")
    faults = data.get("faults")
    if faults is not None:
        buses = [f["bus"] for f in faults["evaluation"]]
        if len(set(buses)) != len(buses):
            raise InputError("lists a bus twice: the figures and claims pick a fault by its bus",
                             field="faults.evaluation", value=buses)
        claimed = sorted(set(CLAIM_BUSES) - set(buses))
        if claimed:
            raise InputError(f"has no fault at buses {claimed}, which the paper's claims read",
                             field="faults.evaluation", value=buses)
    ars = data.get("ars")
    if ars is not None and ars["init_scale"] == 0 and len(ars["hidden"]) % 2 == 1:
        raise InputError(
            "with init_scale 0 a bias-free tanh network with an odd number of hidden layers "
            "(an even number of weight matrices) gives the same output for theta and -theta: "
            "both perturbations of every direction score the same, so ARS never moves from 0; "
            "use an even number of hidden layers ([] or [32, 32]) or init_scale > 0",
            field="ars.hidden", value=ars["hidden"])
    simulation = data.get("simulation")
    if simulation is not None and simulation["fault"]["start_s"] >= simulation["horizon_s"]:
        raise InputError(f"must be before the end of the run (simulation.horizon_s = "
                         f"{simulation['horizon_s']} s, set in "
                         f"{origin_of('simulation.horizon_s')})", field="simulation.fault.start_s",
                         value=simulation["fault"]["start_s"])
    if simulation is not None and configured_faults:
        check_horizon(data, origin_of, longest_fault(data))


def longest_fault(data: Mapping) -> tuple[float, str] | None:
    """The longest fault duration of the run's faults (s) and its key; None without any."""
    durations = []
    faults = data.get("faults") or {}
    for part in ("training", "grid"):
        for k, d in enumerate((faults.get(part) or {}).get("durations_s", ())):
            durations.append((d, f"faults.{part}.durations_s[{k}]"))
    for key in ("faults.evaluation", "no_control_faults"):
        entries = faults.get("evaluation") if key == "faults.evaluation" else data.get(key)
        for k, entry in enumerate(entries or ()):
            durations.append((entry["duration_s"], f"{key}[{k}].duration_s"))
    return max(durations, key=lambda d: d[0], default=None)


def check_horizon(data: Mapping, origin_of, longest: tuple[float, str] | None) -> None:
    """The run outlasts what is judged after the clearing of its longest fault (``longest``:
    its duration and key, or flag): a sample in the last window of the envelope, and the
    reward's instability check; a shorter run would judge a window it never simulated."""
    simulation = data["simulation"]
    ends = []
    if data.get("envelope") is not None:
        ends.append((data["envelope"]["after_clearing_s"][-1], "envelope.after_clearing_s"))
    if data.get("reward") is not None:
        ends.append((data["reward"]["unstable_after_clearing_s"],
                     "reward.unstable_after_clearing_s"))
    if longest is None or not ends:
        return
    (duration_s, fault_key), (after_s, after_key) = longest, max(ends, key=lambda e: e[0])
    start_s, horizon_s = simulation["fault"]["start_s"], simulation["horizon_s"]

    def where(key: str) -> str:
        return key if key.startswith("--") else f"{key}, set in {origin_of(key)}"

    if horizon_s <= start_s + duration_s + after_s:
        raise InputError(
            f"must exceed the fault start {start_s:g} s + the longest fault {duration_s:g} s "
            f"({where(fault_key)}) + {after_s:g} s ({where(after_key)}) = "
            f"{start_s + duration_s + after_s:g} s, else what is judged there is never "
            f"simulated; lengthen it or shorten the others",
            field="simulation.horizon_s", value=horizon_s)


def _typed(data: dict, source: str) -> Config:
    """The settings dataclasses of every section present. ``data`` passed the schema: what
    is left to check are the rules within a section that the schema cannot say. Each section
    a training reads is built by its settings module (safeshed.settings, safeshed.envelope:
    modules of the training key, safeshed.rl.trainkey); this only calls them."""
    fields: dict[str, Any] = {}
    if "case" in data:
        fields["case"] = parse_case_spec(data["case"], find_project())
    if "simulation" in data:
        fields["simulation"] = parse_settings(data["simulation"])
    if "envelope" in data:
        fields["envelope"] = Envelope.from_section(data["envelope"])
    if "reward" in data:
        fields["reward"] = RewardSpec.from_section(data["reward"])
    if "environment" in data:
        fields["environment"] = EnvironmentSettings.from_section(data["environment"],
                                                                 fields.get("simulation"))
    if "faults" in data:
        faults = data["faults"]
        fields["training_tasks"] = training_tasks(faults)
        fields["evaluation_tasks"] = evaluation_tasks(faults)
        fields["grid_durations_s"] = grid_durations(faults)
    if "baselines" in data:
        fields["uvls_stages"] = tuple(UVLSStage(**{k: float(v) for k, v in stage.items()})
                                      for stage in data["baselines"]["uvls"]["stages"])
    if "ars" in data:
        fields["ars"] = ARSArgs.from_section(data["ars"])
    if "methods" in data:
        methods = []
        for method, entry in data["methods"].items():
            args = fields["ars"].for_method(entry) if "ars" in fields else None
            override = entry.get("environment", {})
            if override and "environment" in data:  # the merged section, checked as the section
                with _located_in(f"methods.{method}.environment", override):
                    EnvironmentSettings.from_section({**data["environment"], **override},
                                                     fields.get("simulation"))
            seeds = tuple(entry["seeds"]) if "seeds" in entry else None
            methods.append((method, MethodSettings(args, entry.get("tasks", "all"),
                                                   tuple(override.items()), seeds)))
        fields["methods"] = tuple(methods)
    if "seeds" in data:
        fields["seeds"] = tuple(data["seeds"])
    if "parallel" in data:
        section = data["parallel"]
        fields["parallel"] = ParallelSettings(section["backend"],
                                              section.get("dask_scheduler", ""))
    if "evaluation" in data:
        fields["evaluation"] = EvaluationSettings(**data["evaluation"])
    if "feasibility" in data:
        fields["feasibility"] = FeasibilitySettings.from_section(
            data["feasibility"], data.get("environment", {}).get("max_shed_per_step"))
    if "sensitivity" in data:
        fields["sensitivity"] = SensitivitySettings.from_section(data["sensitivity"])
    return Config(source=source, data_json=json.dumps(data, sort_keys=True), **fields)


@contextlib.contextmanager
def _located_in(prefix: str, override: Mapping):
    """Around a check of a method's merged environment: an error about ``environment.<key>``
    names the override's key (``prefix.<key>``) when the override sets it, else the override."""
    try:
        yield
    except InputError as exc:
        key = (exc.field or "").removeprefix("environment.")
        if key in override:
            raise InputError(exc.message, field=f"{prefix}.{key}", value=override[key]) from None
        raise InputError(f"{exc.message} (environment.{key} of the run, with the method's keys "
                         f"over it)", field=prefix, value=dict(override)) from None


# -- the table of keys of config/README.md ---------------------------------------------------

TABLE_START = ("<!-- the table of keys is generated from the schema's descriptions: "
               "python -m safeshed.config writes it, tests/test_config.py checks it -->")
TABLE_END = "<!-- end of the table of keys -->"


def key_rows(node: dict, defaults: Any, path: str = "") -> list[tuple[str, str, str]]:
    """(key, default, meaning) of every key with a description, in the schema's order."""
    rows = []
    if "description" in node and path:
        rows.append((path, _default(defaults), node["description"]))
    types = node.get("type")
    if (types == "object" or isinstance(types, list) and "object" in types) \
            and "properties" in node:  # an object, or an object or null
        for key, child in node["properties"].items():
            value = defaults.get(key) if isinstance(defaults, dict) else None
            rows += key_rows(child, value, f"{path}.{key}" if path else key)
    elif isinstance(node.get("additionalProperties"), dict):  # methods: name -> settings
        entries = defaults if isinstance(defaults, dict) else {}
        for key, child in node["additionalProperties"].get("properties", {}).items():
            values = {name: entry.get(key) for name, entry in entries.items()
                      if isinstance(entry, dict) and key in entry}
            rows.append((f"{path}.<name>.{key}",
                         ", ".join(f"{n}: {_value(v)}" for n, v in values.items()) or "—",
                         child["description"]))
    elif node.get("type") == "array" and node.get("items", {}).get("type") == "object":
        entries = defaults if isinstance(defaults, list) else []
        for key, child in node["items"].get("properties", {}).items():
            values = [_value(e[key]) for e in entries if isinstance(e, dict) and key in e]
            rows.append((f"{path}[].{key}", ", ".join(values) or "—", child["description"]))
    return rows


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "—"
    if value == "":
        return '""'
    if isinstance(value, float):
        return re.sub(r"e([+-])0*(\d)", lambda m: f"e{m[1].replace('+', '')}{m[2]}",
                      repr(value))
    if isinstance(value, list):
        return "[" + ", ".join(map(_value, value)) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_value(v)}" for k, v in value.items()) + "}"
    return str(value)


def _default(value: Any) -> str:
    """A default; a list or mapping of mappings has a row for each of their keys."""
    if isinstance(value, list) and value and isinstance(value[0], dict):
        return f"{len(value)} entries (below)"
    if isinstance(value, dict) and value and all(isinstance(v, dict) for v in value.values()):
        return ", ".join(value)
    return _value(value)


def key_table(config_path: str | Path | None = None) -> str:
    """The Markdown table of config/README.md: every key, its default, its meaning."""
    root = CHECKOUT if (CHECKOUT / DEFAULT_CONFIG).is_file() else project_dir()
    defaults = read_yaml(Path(config_path) if config_path else root / DEFAULT_CONFIG)
    lines = ["| key | default | meaning |", "|---|---|---|"]
    for key, default, meaning in key_rows(schema(), defaults):
        cells = (f"`{key}`", f"`{default}`" if default != "—" else default, meaning)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def readme_with_table(readme: str, table: str) -> str:
    """``readme`` with the text between the table's markers replaced by ``table``."""
    start, end = readme.find(TABLE_START), readme.find(TABLE_END)
    if start < 0 or end < start:
        raise InputError(f"lacks the markers of the table of keys ({TABLE_START!r} ... "
                         f"{TABLE_END!r})", file=README)
    return readme[:start + len(TABLE_START)] + "\n\n" + table + "\n" + readme[end:]


if __name__ == "__main__":  # python -m safeshed.config: rewrite the table of config/README.md
    from safeshed.atomic import write_text

    path = CHECKOUT / README
    write_text(path, readme_with_table(path.read_text(encoding="utf-8"), key_table()))
    print(f"wrote the table of keys of {path}")
