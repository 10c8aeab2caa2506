"""Campaign specs: a TOML file expanded into runs (one aa-sim process each).

    [campaign]
    name = "in_lobe_map"
    scenario = "../scenarios/slip_in_lobe.toml"  # relative to the spec; left out: aa-sim's built-in default
    timeout_s = 120                              # per run (one aa-sim process); default 300
    samples = 4                                  # draws of the random axes per grid point; default 1
    random_seed = 1                              # seeds those draws; default 1
    seeds = [1, 2, 3]                            # sim.seed of each run, or {first = 1, count = 10}
    metrics = ["outcome", "realign_time_s"]      # aa-sim summary fields (dotted for nested ones)

    [set]                                        # --set keys shared by every run
    sim.duration_s = 40

    [report]                                     # for aa-campaign report (both optional)
    success = ["realigned"]                      # outcomes that count as a success (default: realigned)
    class_by = "scenario"                        # the column of the CDFs' classes (default: the scenario axis)

    [[axis]]                                     # one of grid, list, random per axis
    key = "antenna.diameter_m"
    grid = {min = 0.3, max = 1.2, steps = 4}     # log = true: log-spaced
    [[axis]]
    key = "rsl.update_hz"
    list = [5, 20, 100]
    [[axis]]
    key = "rsl.noise_db_rms"
    random = {min = 0.0, max = 1.5}              # log = true: log-uniform
    [[axis]]                                     # the base scenario itself, as a list axis (the report's
    key = "scenario"                             # classes); paths relative to the spec
    list = ["../scenarios/slip_in_lobe.toml", "../scenarios/slip_near.toml"]

Or the runs of `aa-bench envelope` (its seeded draws of hops, readings and
disturbances, each run by aa-sim to the same end as the bench's), instead of
axes, with the columns class and index:

    [envelope]
    runs = 3                                     # per class, as aa-bench envelope --runs
    seed = 20240901                              # its --seed (default: the bench's)
    class = "near"                               # one class only (default: all)
    aa_bench = "/path/to/aa-bench"               # default: $AA_BENCH, else this checkout's build/bin/aa-bench

The report's fields (outcome, realign_time_s, hpbw_deg) are collected
whatever `metrics` says. The runs are the product of the grid and list axes, times `samples` draws of
the random axes, times the seeds. A run's id is a hash of what it runs (its
base scenario's text, its keys, its seed), so a rerun of the same spec, or of
one with more values, finds the runs already stored.
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import random
import shlex
import subprocess
import tomllib

from . import runner

DEFAULT_TIMEOUT_S = 300.0
SCENARIO_AXIS = "scenario"  # the axis over base scenarios
ENVELOPE_PARAMS = ["class", "index"]  # the columns of an [envelope] spec's runs
ENVELOPE_SEED = 20240901  # aa-bench envelope's default --seed
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
REPORT_METRICS = ["outcome", "realign_time_s", "hpbw_deg"]  # what aa-campaign report maps
# Columns of the results table that a metric or a key may not be named after.
RESERVED = {"run_id", "seed", "status", "exit_code", "stderr_tail", "attempts", "first_failure", "wall_s",
            "worker", "finished_at", "command"}


class SpecError(ValueError):
    """A spec that cannot be expanded; the message names the file and the field."""


@dataclasses.dataclass(frozen=True)
class Axis:
    key: str
    kind: str  # grid | list | random
    values: tuple = ()  # grid and list
    lo: float = 0.0  # random
    hi: float = 0.0
    log: bool = False


@dataclasses.dataclass(frozen=True)
class Run:
    run_id: str
    seed: int
    params: dict  # key -> value, for every axis
    sets: tuple  # "key=value" for aa-sim --set: the spec's [set] then the axes
    scenario_path: str | None  # None: aa-sim's built-in default, or scenario_text alone
    scenario_text: str
    args: tuple = ()  # more aa-sim options (an [envelope] run's early end)

    def command_text(self, aa_sim: str) -> str:
        """The bash command that reproduces the run, on one line; a scenario without a file goes in by
        process substitution, as an ANSI-C quoted string ($'...\\n...')."""
        text = runner.command_text(runner.command(aa_sim, self.scenario_path, self.sets, self.seed, self.args))
        if self.scenario_text and not self.scenario_path:
            head = shlex.quote(aa_sim)
            quoted = self.scenario_text.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n")
            text = f"{head} <(printf %s $'{quoted}'){text[len(head):]}"
        return text


@dataclasses.dataclass
class Campaign:
    name: str
    path: str
    text: str  # the spec as written (stored with the results)
    scenario_path: str | None
    scenario_text: str  # "" for aa-sim's built-in default
    scenarios: dict  # the scenario axis's values -> (path, text)
    timeout_s: float
    samples: int
    random_seed: int
    seeds: list
    metrics: list
    fixed: dict
    axes: list
    aa_sim: str | None
    success: list  # outcomes that count as a success in the report
    class_by: str | None
    envelope: dict | None = None  # [envelope]: runs, seed, class, aa_bench

    def param_keys(self) -> list:
        return list(ENVELOPE_PARAMS) if self.envelope else [a.key for a in self.axes]

    def runs(self) -> list:
        return expand_envelope(self) if self.envelope else expand(self)


def value_text(v) -> str:
    """A value as aa-sim's --set reads it; floats to 10 significant digits (no 0.30000000000000004)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return format(v, ".10g")
    return str(v)


def _canonical(v):
    """The value a run stores: what its --set text says, as a number where it is one."""
    if isinstance(v, float):
        return float(value_text(v))
    return v


def _flatten(table: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _number(where: str, table: dict, name: str):
    v = table.get(name)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(f"{where}: '{name}' must be a number")
    return v


def _axis(where: str, t: dict) -> Axis:
    key = t.get("key")
    if not isinstance(key, str) or not key:
        raise SpecError(f"{where}: 'key' (an aa-sim --set key) is required")
    kinds = [k for k in ("grid", "list", "random") if k in t]
    if len(kinds) != 1:
        raise SpecError(f"{where} ({key}): exactly one of grid, list, random")
    kind = kinds[0]
    body = t[kind]
    if kind == "list":
        if not isinstance(body, list) or not body:
            raise SpecError(f"{where} ({key}): list must be a non-empty array")
        if key == SCENARIO_AXIS and not all(isinstance(v, str) for v in body):
            raise SpecError(f"{where} (scenario): a list of scenario file paths")
        return Axis(key, kind, tuple(_canonical(v) for v in body))
    if key == SCENARIO_AXIS:
        raise SpecError(f"{where} (scenario): only a list")
    if not isinstance(body, dict):
        raise SpecError(f"{where} ({key}): {kind} must be a table, e.g. {{min = 0, max = 1}}")
    lo, hi = _number(f"{where} ({key}).{kind}", body, "min"), _number(f"{where} ({key}).{kind}", body, "max")
    log = bool(body.get("log", False))
    if hi < lo or (log and lo <= 0):
        raise SpecError(f"{where} ({key}).{kind}: needs min <= max{' and min > 0 (log)' if log else ''}")
    if kind == "random":
        return Axis(key, kind, lo=float(lo), hi=float(hi), log=log)
    steps = body.get("steps")
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise SpecError(f"{where} ({key}).grid: 'steps' must be an integer >= 1")
    if steps == 1:
        return Axis(key, kind, (_canonical(float(lo)),))
    if log:
        vals = [math.exp(math.log(lo) + i * (math.log(hi) - math.log(lo)) / (steps - 1)) for i in range(steps)]
    else:
        vals = [lo + i * (hi - lo) / (steps - 1) for i in range(steps)]
    return Axis(key, kind, tuple(_canonical(float(v)) for v in vals))


def _seeds(where: str, s) -> list:
    if s is None:
        return [1]
    if isinstance(s, int) and not isinstance(s, bool):
        return [s]
    if isinstance(s, list) and s and all(isinstance(x, int) and not isinstance(x, bool) for x in s):
        return list(s)
    if isinstance(s, dict):
        first, count = s.get("first", 1), s.get("count")
        if isinstance(first, int) and isinstance(count, int) and count >= 1:
            return list(range(first, first + count))
    raise SpecError(f"{where}: 'seeds' must be an integer, a list of integers or {{first = N, count = M}}")


def _read_scenario(where: str, spec_path: str, rel: str) -> tuple:
    path = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(spec_path)), rel))
    try:
        with open(path) as f:
            return path, f.read()
    except OSError as e:
        raise SpecError(f"{where}: scenario: {e}") from None


def load(path: str) -> Campaign:
    with open(path, "rb") as f:
        raw = f.read()
    try:
        doc = tomllib.loads(raw.decode())
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: {e}") from None
    c = doc.get("campaign", {})
    where = f"{path}: [campaign]"
    unknown = set(doc) - {"campaign", "set", "axis", "report", "envelope"}
    if unknown:
        raise SpecError(f"{path}: unknown table(s) {', '.join(sorted(unknown))} (campaign, set, axis, report, envelope)")
    envelope = _envelope(path, doc) if "envelope" in doc else None
    report = doc.get("report", {})
    success = report.get("success", ["realigned"])
    if not isinstance(success, list) or not all(isinstance(x, str) for x in success):
        raise SpecError(f"{path}: [report] success must be a list of outcome names")
    scenario_path, scenario_text = _read_scenario(where, path, c["scenario"]) if c.get("scenario") else (None, "")
    metrics = c.get("metrics", ["outcome", "realign_time_s", "final_loss_db", "harmed"])
    if not isinstance(metrics, list) or not all(isinstance(m, str) and m for m in metrics):
        raise SpecError(f"{where}: 'metrics' must be a list of aa-sim summary field names")
    metrics = metrics + [m for m in REPORT_METRICS if m not in metrics]
    axes = [_axis(f"{path}: [[axis]] #{i + 1}", t) for i, t in enumerate(doc.get("axis", []))]
    scenarios = {}
    for i, a in enumerate(axes):
        if a.key == SCENARIO_AXIS:
            if c.get("scenario"):
                raise SpecError(f"{where}: 'scenario' and a scenario axis: one or the other")
            scenarios = {v: _read_scenario(f"{path}: [[axis]] #{i + 1}", path, v) for v in a.values}
    keys = [a.key for a in axes] + (ENVELOPE_PARAMS if envelope else [])
    clash = ({k for k in keys if keys.count(k) > 1} | (set(keys) | set(metrics)) & RESERVED
             | set(keys) & set(metrics))
    if clash:
        raise SpecError(f"{path}: name(s) used twice or reserved: {', '.join(sorted(clash))}")
    fixed = {k: _canonical(v) for k, v in _flatten(doc.get("set", {})).items()}
    both = set(fixed) & set(keys)
    if both:
        raise SpecError(f"{path}: [set] and an axis both set {', '.join(sorted(both))}")
    samples = c.get("samples", 1)
    if not isinstance(samples, int) or samples < 1:
        raise SpecError(f"{where}: 'samples' must be an integer >= 1")
    return Campaign(
        name=c.get("name") or os.path.splitext(os.path.basename(path))[0],
        path=os.path.abspath(path),
        text=raw.decode(),
        scenario_path=scenario_path,
        scenario_text=scenario_text,
        scenarios=scenarios,
        timeout_s=float(c.get("timeout_s", DEFAULT_TIMEOUT_S)),
        samples=samples,
        random_seed=int(c.get("random_seed", 1)),
        seeds=_seeds(where, c.get("seeds")),
        metrics=metrics,
        fixed=fixed,
        axes=axes,
        aa_sim=c.get("aa_sim"),
        success=success,
        class_by=report.get("class_by") or ("class" if envelope else None),
        envelope=envelope,
    )


def _envelope(path: str, doc: dict) -> dict:
    where = f"{path}: [envelope]"
    if doc.get("axis") or doc.get("set") or any(k in doc.get("campaign", {}) for k in ("scenario", "seeds", "samples")):
        raise SpecError(f"{where}: the bench's draws make the runs: no [[axis]], [set], scenario, seeds or samples")
    e = doc["envelope"]
    unknown = set(e) - {"runs", "seed", "class", "aa_bench"}
    if unknown:
        raise SpecError(f"{where}: unknown field(s) {', '.join(sorted(unknown))} (runs, seed, class, aa_bench)")
    runs, seed = e.get("runs"), e.get("seed", ENVELOPE_SEED)
    for name, v in (("runs", runs), ("seed", seed)):
        if not isinstance(v, int) or isinstance(v, bool) or v < (1 if name == "runs" else 0):
            raise SpecError(f"{where}: '{name}' must be an integer >= {1 if name == 'runs' else 0}")
    klass = e.get("class")
    if klass is not None and not isinstance(klass, str):
        raise SpecError(f"{where}: 'class' must be a class name (aa-bench envelope --class)")
    return {"runs": runs, "seed": seed, "class": klass, "aa_bench": e.get("aa_bench")}


def expand_envelope(c: Campaign) -> list:
    """The runs of aa-bench envelope --list-runs, each one aa-sim process that ends where the bench's run does."""
    e = c.envelope
    bench = e["aa_bench"] or os.environ.get("AA_BENCH") or os.path.join(REPO, "build", "bin", "aa-bench")
    argv = [bench, "envelope", "--runs", str(e["runs"]), "--seed", str(e["seed"]), "--list-runs", "-"]
    if e["class"]:
        argv += ["--class", e["class"]]
    try:
        out = subprocess.run(argv, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as err:
        raise SpecError(f"{c.path}: [envelope]: {shlex.join(argv)}: {err}") from None
    runs = []
    for line in out.splitlines():
        d = json.loads(line)
        sets = tuple(d["sets"])
        args = tuple(d["args"])
        rid = hashlib.sha256(json.dumps({"scenario": d["scenario"], "sets": list(sets), "seed": d["seed"], "args": list(args)},
                                        sort_keys=True).encode()).hexdigest()[:16]
        runs.append(Run(rid, d["seed"], {"class": d["class"], "index": d["index"]}, sets, None, d["scenario"], args))
    return runs


def _draw(axis: Axis, rng: random.Random):
    if axis.log:
        return _canonical(math.exp(rng.uniform(math.log(axis.lo), math.log(axis.hi))))
    return _canonical(rng.uniform(axis.lo, axis.hi))


def run_id(scenario_text: str, sets: tuple, seed: int) -> str:
    what = json.dumps({"scenario": scenario_text, "sets": list(sets), "seed": seed}, sort_keys=True)
    return hashlib.sha256(what.encode()).hexdigest()[:16]


def expand(c: Campaign) -> list:
    fixed_axes = [a for a in c.axes if a.kind != "random"]
    random_axes = [a for a in c.axes if a.kind == "random"]
    fixed_sets = tuple(f"{k}={value_text(v)}" for k, v in c.fixed.items())
    runs = []
    for point in itertools.product(*(a.values for a in fixed_axes)):
        base = dict(zip((a.key for a in fixed_axes), point))
        # Each point's draws come from its own values, so that adding a grid
        # value leaves the draws (and the ids) of the other points as they were.
        for sample in range(c.samples if random_axes else 1):
            rng = random.Random(f"{c.random_seed}|{json.dumps(base, sort_keys=True)}|{sample}")
            params = dict(base)
            params.update({a.key: _draw(a, rng) for a in random_axes})
            ordered = {a.key: params[a.key] for a in c.axes}
            sets = fixed_sets + tuple(f"{k}={value_text(v)}" for k, v in ordered.items() if k != SCENARIO_AXIS)
            path, text = c.scenarios.get(ordered.get(SCENARIO_AXIS), (c.scenario_path, c.scenario_text))
            for seed in c.seeds:
                runs.append(Run(run_id(text, sets, seed), seed, ordered, sets, path, text))
    ids = [r.run_id for r in runs]
    if len(set(ids)) != len(ids):
        raise SpecError(f"{c.path}: two runs are the same (a value listed twice?)")
    return runs
