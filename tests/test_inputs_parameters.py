"""Parameters (issue 15): one table (incline.parameters) gives each parameter's default,
range and help; the command-line options, PrepareConfig, the contact model and the workflow
schema agree with it, and NaN fails every range."""
import argparse
import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from incline.cli import build_parser
from incline.dem.params import ContactModel
from incline.errors import InputError
from incline.parameters import PARAMETERS, SEED_MAX, Param
from incline.prepare.settings import PrepareConfig

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
PARAMS = SCHEMA["$defs"]["params"]["properties"]

# schema entry -> (table name, schema node of one value)
SCHEMA_ENTRIES = {
    "preps": ("prep", PARAMS["preps"]["items"]),
    "alphas": ("alpha", SCHEMA["$defs"]["angle_list"]["items"]),
    "seeds": ("seed", PARAMS["seeds"]["items"]),
    "n_grains": ("n_grains", PARAMS["n_grains"]),
    "aspect": ("aspect", PARAMS["aspect"]),
    "mu": ("mu", PARAMS["mu"]),
    "kn": ("kn", PARAMS["kn"]),
    "rolling_friction": ("rolling_friction", PARAMS["rolling_friction"]),
    "max_time": ("max_time", PARAMS["max_time"]),
    "n_loads": ("loads", PARAMS["n_loads"]),
    "load_batch": ("batch_size", PARAMS["load_batch"]),
    "method": ("method", PARAMS["method"]),
    "thetas": ("theta", PARAMS["thetas"]["items"]),
    "coarse_graining_w": ("w", PARAMS["coarse_graining_w"]),
    "F0": ("F0", PARAMS["F0"]),
    "micro_epsilon": ("epsilon", PARAMS["micro_epsilon"]),
    "figures.dpi": ("dpi", PARAMS["figures"]["properties"]["dpi"]),
    "alpha_c.seeds": ("seed", PARAMS["alpha_c"]["properties"]["seeds"]["items"]),
    "alpha_c.n_grains": ("n_grains", PARAMS["alpha_c"]["properties"]["n_grains"]),
    "alpha_c.aspect": ("aspect", PARAMS["alpha_c"]["properties"]["aspect"]),
    "alpha_c.max_time": ("max_time", PARAMS["alpha_c"]["properties"]["max_time"]),
}
# defaults that differ on purpose: the schema's are the study's, for a scale
SCHEMA_DEFAULT_DIFFERS = {
    "n_grains": "the schema's default is a small study (200); the package's the paper's N",
    "method": "the study's default is incremental (valid up to alpha_c); the command's linear",
    "alpha_c.n_grains": "the scan's own small layers",
    "alpha_c.aspect": "the scan's own thicker box",
    "alpha_c.max_time": "the scan's own shorter limit",
}


def test_schema_agrees_with_the_table():
    for entry, (name, node) in SCHEMA_ENTRIES.items():
        p = PARAMETERS[name]
        types = node["type"] if isinstance(node.get("type"), list) else [node.get("type")]
        want = {float: "number", int: "integer", str: "string"}[p.type]
        assert want in types, (entry, types)
        if p.choices is not None:
            assert tuple(node["enum"]) == p.choices, entry
            continue
        lo = node.get("minimum", node.get("exclusiveMinimum"))
        hi = node.get("maximum", node.get("exclusiveMaximum"))
        assert lo == p.lo and hi == p.hi, (entry, lo, hi, p)
        assert ("exclusiveMinimum" in node) == p.lo_open, entry
        assert ("exclusiveMaximum" in node) == p.hi_open, entry
        assert (node.get("not") == {"const": 0}) == p.nonzero, entry
        if "default" in node and entry not in SCHEMA_DEFAULT_DIFFERS:
            d = node["default"]
            if isinstance(d, float):   # the schema writes 1/6 as 0.1667
                assert math.isclose(d, p.default, rel_tol=5e-4), entry
            else:
                assert d == p.default, entry


def test_prepare_config_fields_are_the_table():
    for f in dataclasses.fields(PrepareConfig):
        p = PARAMETERS[f.name]
        assert p.default == f.default, f.name
        assert p.ok(f.default), f.name


def _option_actions():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for cmd, sp in sub.choices.items():
        for a in sp._actions:
            if a.option_strings and a.dest in PARAMETERS:
                yield cmd, a


# options whose default is the command's own, not the table's (the table's is what a
# layer or a Python call gets)
OWN_DEFAULTS = {("respond", "theta"), ("respond-batch", "theta"), ("respond", "seed"),
                ("respond-batch", "seed"), ("respond", "load_depth"),
                ("respond-batch", "load_depth"), ("respond", "baseline"),
                ("respond-batch", "baseline"), ("micro", "bands"), ("export", "steps")}


def test_every_option_of_a_parameter_has_its_range_and_default():
    seen = set()
    for cmd, a in _option_actions():
        p = PARAMETERS[a.dest]
        seen.add(a.dest)
        if (cmd, a.dest) not in OWN_DEFAULTS and not a.required:
            assert a.default == p.default, (cmd, a.dest, a.default, p.default)
        if p.choices is not None:
            assert tuple(a.choices) == p.choices or set(a.choices) == set(p.choices), (cmd, a.dest)
            continue
        assert a.type == p.parse, (cmd, a.dest)
        if p.type is float:
            with pytest.raises(argparse.ArgumentTypeError):
                a.type("nan")
        for bound, is_open, step in ((p.lo, p.lo_open, -1), (p.hi, p.hi_open, +1)):
            if bound is None:
                continue
            outside = bound if is_open else (bound + step if p.type is int else
                                             bound + step * max(1e-9, abs(bound) * 1e-9))
            with pytest.raises(argparse.ArgumentTypeError, match="allowed range"):
                a.type(str(outside))
    assert {"mu", "alpha", "theta", "seed", "epsilon", "w", "F0", "gg_max_drop_time"} <= seen


@pytest.mark.parametrize("name", sorted(n for n, p in PARAMETERS.items() if p.type is float))
def test_nan_and_inf_fail_every_float_range(name):
    p = PARAMETERS[name]
    for bad in (math.nan, math.inf, -math.inf):
        assert not p.ok(bad)
        with pytest.raises(InputError, match=name):
            p.check(bad)


def test_one_range_for_mu_everywhere():
    p = PARAMETERS["mu"]
    for v in (0.0, 0.5, 10.0, -1e-9, 10.0 + 1e-9, math.nan):
        try:
            ContactModel(mu=v)
            model_ok = True
        except ValueError:
            model_ok = False
        try:
            PrepareConfig(prep="RL", n_grains=400, mu=v).validate()
            config_ok = True
        except ValueError:
            config_ok = False
        assert model_ok == config_ok == p.ok(v), v
    assert PARAMS["mu"]["minimum"] == p.lo and PARAMS["mu"]["maximum"] == p.hi


def test_seed_range_is_what_an_attribute_can_hold():
    p = PARAMETERS["seed"]
    assert p.ok(SEED_MAX - 1) and not p.ok(SEED_MAX) and not p.ok(-1)
    assert "2**63" in p.range_text()


def test_degenerate_preparation_options_are_refused():
    with pytest.raises(InputError, match=r"gg_max_drop_time = 0.1 .*> gg_hold_time"):
        PrepareConfig(prep="GG", n_grains=400, gg_max_drop_time=0.1).validate()
    with pytest.raises(InputError, match="av_max_flow_time"):
        PrepareConfig(prep="AV", n_grains=400, av_max_flow_time=10.0).validate()
    with pytest.raises(InputError, match="gg_checkpoint_every"):
        PrepareConfig(prep="GG", n_grains=400, gg_checkpoint_every=0).validate()


def test_range_text_says_the_interval():
    p = Param("x", float, 0.5, "x", lo=0.0, hi=1.0, lo_open=True)
    assert p.range_text() == "a finite number in (0, 1]"
    assert not p.ok(0.0) and p.ok(1.0) and not p.ok(math.nan) and not p.ok(True)
    q = Param("n", int, 1, "n", lo=1)
    assert q.range_text() == "an integer >= 1, below 2**63" and not q.ok(1.5) and q.ok(3)
    assert not q.ok(2 ** 63) and q.ok(2 ** 63 - 1)


def test_yaml_boolean_for_an_on_off_choice_says_to_quote_it():
    """YAML 1.1 reads an unquoted ``on``/``off`` as True/False: the error for such a choice
    says so (the config's prepare_options go through this check before any job)."""
    from incline.errors import InputError
    from incline.workflow.settings import check_prepare_options

    P = {"prepare_options": {"flow_detect": True}, "mu": 0.5, "kn": 1000.0}
    with pytest.raises((InputError, ValueError), match=r"flow_detect = True .* write it quoted, 'on'"):
        check_prepare_options(P, "RL", 300, 0.25)
    P["prepare_options"] = {"flow_detect": False}
    with pytest.raises((InputError, ValueError), match=r"write it quoted, 'off'"):
        check_prepare_options(P, "RL", 300, 0.25)
    P["prepare_options"] = {"flow_detect": "on"}
    check_prepare_options(P, "RL", 300, 0.25)


def test_on_off_choices_survive_yaml():
    """``flow_detect: on`` in config.yaml (YAML 1.1: True) or via --config (read back as
    True by ``typed``) reaches the preparation as the word "on"; booleans of other options
    and words are left alone."""
    from incline.workflow.settings import typed, yaml_words

    got = yaml_words({"flow_detect": typed("on"), "av_arrest": "until_static", "mu": 0.5})
    assert got == {"flow_detect": "on", "av_arrest": "until_static", "mu": 0.5}
    assert yaml_words({"flow_detect": yaml.safe_load("off")}) == {"flow_detect": "off"}
    assert yaml_words({"gg_scheme": True}) == {"gg_scheme": True}   # no on/off choice: refused later
