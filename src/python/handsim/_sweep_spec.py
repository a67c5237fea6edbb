"""A sweep spec: its file read and checked (file:line:col: key: what), its points."""

import math
import os
import random

import yaml

from handsim import _override, screwing_report


SPEC_KEYS = {"scenario", "set", "grid", "random", "plot", "timeout_s"}
MAX_POINTS = 100_000     # a sweep's points, grid or random
MAX_TIMEOUT_S = 86_400   # s: one point's limit


class SpecError(ValueError):
    """A mistake in a sweep spec: file:line:col: key: what."""


# ---- The spec ----

def _where(path, node):
    m = node.start_mark
    return f"{path}:{m.line + 1}:{m.column + 1}"


def _mapping(path, node, key):
    if not isinstance(node, yaml.MappingNode):
        raise SpecError(f"{_where(path, node)}: {key}: expected a mapping")
    out = {}
    for k, v in node.value:
        out[k.value] = (k, v)
    return out


def _value(node):
    return yaml.safe_load(yaml.serialize(node))


def _number(path, node, key):
    v = _value(node)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SpecError(f"{_where(path, node)}: {key}: expected a number, got {v!r}")
    return v


def _count(path, node, key, low=1, high=None):
    high = MAX_POINTS if high is None else high
    v = _value(node)
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
        raise SpecError(f"{_where(path, node)}: {key}: expected a whole number in [{low}, {high}],"
                        f" got {v!r}")
    return v


def _grid_values(path, node, key):
    """A grid axis: a list, {from, to, num} (evenly spaced, ends included) or {seeds: N,
    first: 1} (N whole numbers)."""
    if isinstance(node, yaml.SequenceNode):
        values = _value(node)
        if not values:
            raise SpecError(f"{_where(path, node)}: grid.{key}: the list is empty")
        return values
    fields = _mapping(path, node, f"grid.{key}")
    if "seeds" in fields:
        unknown = set(fields) - {"seeds", "first"}
        if unknown:
            raise SpecError(f"{_where(path, fields[min(unknown)][0])}: grid.{key}.{min(unknown)}:"
                            " unknown key (seeds takes seeds and first)")
        n = _count(path, fields["seeds"][1], f"grid.{key}.seeds")
        first = _count(path, fields["first"][1], f"grid.{key}.first", 0, 2**31) \
            if "first" in fields else 1
        return list(range(first, first + n))
    unknown = set(fields) - {"from", "to", "num"}
    missing = {"from", "to", "num"} - set(fields)
    if unknown:
        raise SpecError(f"{_where(path, fields[min(unknown)][0])}: grid.{key}.{min(unknown)}: "
                        "unknown key (a range takes from, to and num)")
    if missing:
        raise SpecError(f"{_where(path, node)}: grid.{key}: missing {', '.join(sorted(missing))}")
    lo = _number(path, fields["from"][1], f"grid.{key}.from")
    hi = _number(path, fields["to"][1], f"grid.{key}.to")
    n = _count(path, fields["num"][1], f"grid.{key}.num")
    if n == 1:
        return [lo]
    # Rounded to 12 significant digits, so that 0.1 + k 0.05 prints as it reads.
    return [float(f"{lo + (hi - lo) * k / (n - 1):.12g}") for k in range(n)]


def _random_sampler(path, node, key):
    """A random axis: {uniform: [lo, hi]}, {log_uniform: [lo, hi]}, {integers: [lo, hi]}
    (both ends included) or {choice: [values]}."""
    fields = _mapping(path, node, f"random.keys.{key}")
    if len(fields) != 1:
        raise SpecError(f"{_where(path, node)}: random.keys.{key}: expected one of uniform, "
                        "log_uniform, integers, choice")
    (kind, (knode, vnode)), = fields.items()
    v = _value(vnode)
    name = f"random.keys.{key}.{kind}"
    if kind == "choice":
        if not isinstance(v, list) or not v:
            raise SpecError(f"{_where(path, vnode)}: {name}: expected a non-empty list")
        return lambda rng: rng.choice(v)
    if kind not in ("uniform", "log_uniform", "integers"):
        raise SpecError(f"{_where(path, knode)}: {name}: unknown kind (uniform, log_uniform, "
                        "integers, choice)")
    if (not isinstance(v, list) or len(v) != 2 or
            not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) or v[0] > v[1]):
        raise SpecError(f"{_where(path, vnode)}: {name}: expected [low, high] with low <= high")
    lo, hi = v
    if kind == "uniform":
        return lambda rng: float(f"{rng.uniform(lo, hi):.12g}")
    if kind == "log_uniform":
        if lo <= 0:
            raise SpecError(f"{_where(path, vnode)}: {name}: the bounds must be positive")
        return lambda rng: float(f"{math.exp(rng.uniform(math.log(lo), math.log(hi))):.12g}")
    if not all(isinstance(x, int) for x in v):
        raise SpecError(f"{_where(path, vnode)}: {name}: expected whole numbers")
    return lambda rng: rng.randint(lo, hi)


_PLAIN_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq",
                                                 "map", "merge")}


def _plain_yaml(path, root):
    """Refuses a node with a tag outside YAML's own (!!python/object and the like): a spec
    holds numbers, strings, lists and mappings."""
    todo = [root]
    while todo:
        node = todo.pop()
        if node.tag not in _PLAIN_TAGS:
            raise SpecError(f"{_where(path, node)}: the tag {node.tag} is not plain YAML (a spec "
                            "holds numbers, strings, lists and mappings)")
        if isinstance(node, yaml.SequenceNode):
            todo.extend(node.value)
        elif isinstance(node, yaml.MappingNode):
            todo.extend(n for kv in node.value for n in kv)


def load_spec(path):
    """The spec as {scenario, fixed, keys, points, plot, timeout_s}: points is a list of
    {key: value}, in a fixed order (grid: the last key varies fastest)."""
    try:
        text = screwing_report.read_bounded(path, screwing_report.MAX_TEXT_BYTES)
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror}") from None
    except ValueError as e:
        raise SpecError(str(e)) from None
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as e:
        m = getattr(e, "problem_mark", None)
        where = f"{path}:{m.line + 1}:{m.column + 1}" if m else path
        raise SpecError(f"{where}: {getattr(e, 'problem', e)}") from None
    if root is None:
        raise SpecError(f"{path}: empty spec")
    _plain_yaml(path, root)
    top = _mapping(path, root, "the spec")
    for k, (knode, _) in top.items():
        if k not in SPEC_KEYS:
            raise SpecError(f"{_where(path, knode)}: {k}: unknown key (known: "
                            f"{', '.join(sorted(SPEC_KEYS))})")
    if "scenario" not in top:
        raise SpecError(f"{path}:1:1: scenario: missing (the scenario file the points vary)")
    scenario = _value(top["scenario"][1])
    if not isinstance(scenario, str):
        raise SpecError(f"{_where(path, top['scenario'][1])}: scenario: expected a file name")
    scenario = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), scenario))
    fixed = {}
    if "set" in top:
        fixed = {k: _value(v) for k, (_, v) in _mapping(path, top["set"][1], "set").items()}
    if ("grid" in top) == ("random" in top):
        raise SpecError(f"{path}:1:1: grid or random: give exactly one")
    if "grid" in top:
        axes = {k: _grid_values(path, v, k)
                for k, (_, v) in _mapping(path, top["grid"][1], "grid").items()}
        if not axes:
            raise SpecError(f"{_where(path, top['grid'][1])}: grid: no keys")
        size = math.prod(len(v) for v in axes.values())
        if size > MAX_POINTS:  # before a point is built
            raise SpecError(f"{_where(path, top['grid'][1])}: grid: "
                            f"{' x '.join(str(len(v)) for v in axes.values())} = {size} points; "
                            f"at most {MAX_POINTS}")
        points = [{}]
        for k, values in axes.items():
            points = [dict(p, **{k: v}) for p in points for v in values]
        keys = list(axes)
    else:
        r = _mapping(path, top["random"][1], "random")
        for k, (knode, _) in r.items():
            if k not in ("samples", "seed", "keys"):
                raise SpecError(f"{_where(path, knode)}: random.{k}: unknown key "
                                "(samples, seed, keys)")
        if "samples" not in r or "keys" not in r:
            raise SpecError(f"{_where(path, top['random'][1])}: random: needs samples and keys")
        samples = _count(path, r["samples"][1], "random.samples")
        seed = _count(path, r["seed"][1], "random.seed", 0, 2**63) if "seed" in r else 0
        samplers = {k: _random_sampler(path, v, k)
                    for k, (_, v) in _mapping(path, r["keys"][1], "random.keys").items()}
        rng = random.Random(seed)
        points = [{k: s(rng) for k, s in samplers.items()} for _ in range(samples)]
        keys = list(samplers)
    plot = {"value": "ok"}
    if "plot" in top:
        for k, (knode, v) in _mapping(path, top["plot"][1], "plot").items():
            if k != "value":
                raise SpecError(f"{_where(path, knode)}: plot.{k}: unknown key (value)")
            value = _value(v)
            groups = screwing_report.CRITERIA_GROUPS
            if value != "ok" and not (isinstance(value, str) and "." in value and
                                      value.split(".", 1)[0] in groups):
                raise SpecError(f"{_where(path, v)}: plot.value: expected ok or a criterion's "
                                f"column of results.csv (a name in {', '.join(groups)}, such as "
                                f"no_slip.max_friction_ratio), got {value!r}")
            plot["value"] = value
    timeout = 600
    if "timeout_s" in top:
        timeout = _number(path, top["timeout_s"][1], "timeout_s")
        if not 0 < timeout <= MAX_TIMEOUT_S:
            raise SpecError(f"{_where(path, top['timeout_s'][1])}: timeout_s: expected a number "
                            f"of seconds in (0, {MAX_TIMEOUT_S}], got {timeout!r}")
    return {"scenario": scenario, "fixed": fixed, "keys": keys, "points": points, "plot": plot,
            "timeout_s": timeout}


def overrides_of(spec, point):
    """The --set strings of a point: the spec's fixed keys, then the point's."""
    return [_override(k, v) for k, v in {**spec["fixed"], **point}.items()]
