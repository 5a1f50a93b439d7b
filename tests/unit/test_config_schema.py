"""Config validation: a bad key or value stops the run with a message that names it."""

from __future__ import annotations

import json

import pytest

from ventreserve.config_io import ConfigError, load_config, validate_config
from ventreserve.plant.parameters import read_cell_params


def test_shipped_config_is_valid(base_config):
    assert base_config["data_source"] in {"auto", "real", "sample"}


def test_bad_data_source_is_named(config):
    config["data_source"] = "internet"
    with pytest.raises(ConfigError, match=r"config data_source: 'internet' is not one of"):
        validate_config(config)


def test_unknown_key_is_named(config):
    config["plant"]["cabin"]["volume_litres"] = 3000
    with pytest.raises(ConfigError, match=r"config plant\.cabin: Additional properties .*'volume_litres'"):
        validate_config(config)


def test_wrong_type_and_range_are_named(config):
    config["plant"]["dt_s"] = "five"
    config["mechanism"]["fresh_fractions"] = [0.3, 1.4]
    with pytest.raises(ConfigError) as err:
        validate_config(config)
    msg = str(err.value)
    assert "config plant.dt_s: 'five' is not of type 'number'" in msg
    assert "config mechanism.fresh_fractions.1: 1.4 is greater than the maximum of 1" in msg


def test_missing_section_is_named(config):
    del config["stress_case"]
    with pytest.raises(ConfigError, match="'stress_case' is a required property"):
        validate_config(config)


def test_unreadable_config_file(tmp_path):
    bad = tmp_path / "config.yaml"
    bad.write_text("data_source: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "nope.yaml")


def test_cell_parameter_file_errors(tmp_path):
    p = tmp_path / "cell.json"
    p.write_text(json.dumps({"c_j_per_k": 200.0, "ha_w_per_k": 0.2}))
    with pytest.raises(ValueError, match="lacks r0_ohm"):
        read_cell_params(p)
    p.write_text(json.dumps({"c_j_per_k": 200.0, "ha_w_per_k": -0.2, "r0_ohm": 0.02}))
    with pytest.raises(ValueError, match="ha_w_per_k .* must be positive"):
        read_cell_params(p)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_cell_params(tmp_path / "missing.json")


def test_unknown_seed_is_rejected(config):
    config["seeds"]["surogate"] = 7  # a typo would leave the surrogate on its default seed
    with pytest.raises(ConfigError, match=r"config seeds: Additional properties .*'surogate'"):
        validate_config(config)


def test_missing_or_negative_seed_is_named(config):
    del config["seeds"]["controller"]
    config["seeds"]["robustness"] = -1
    with pytest.raises(ConfigError) as err:
        validate_config(config)
    assert "'controller' is a required property" in str(err.value)
    assert "config seeds.robustness: -1 is less than the minimum of 0" in str(err.value)


def _with_cli_config(base, *entries):
    """``base`` overridden the way ``snakemake --config ENTRY ...`` does it (Snakemake's own
    parser and merge), then coerced to the schema's types as the Snakefile does."""
    from snakemake.cli import parse_config
    from snakemake.utils import update_config

    from ventreserve.config_io import coerce_config_strings

    update_config(base, parse_config(list(entries)))
    return coerce_config_strings(base)


def test_nested_number_set_with_config(config):
    # Snakemake reads the nested form with YAML's BaseLoader: every scalar arrives as a string
    from snakemake.cli import parse_config

    assert parse_config(["plant={dt_s: 2.5}"]) == {"plant": {"dt_s": "2.5"}}
    cfg = _with_cli_config(config, "plant={dt_s: 2.5, cabin: {occupants: 3}}",
                           "mechanism={fresh_fractions: [0.3, 0.5]}")
    validate_config(cfg)
    assert cfg["plant"]["dt_s"] == 2.5 and isinstance(cfg["plant"]["dt_s"], float)
    assert cfg["plant"]["cabin"]["occupants"] == 3 and isinstance(cfg["plant"]["cabin"]["occupants"], int)
    assert cfg["mechanism"]["fresh_fractions"] == [0.3, 0.5]
    # the rest of the section is kept (Snakemake merges nested dicts)
    assert cfg["plant"]["cabin"]["volume_m3"] == 3.0


def test_nested_value_that_is_not_a_number_is_still_named(config):
    cfg = _with_cli_config(config, "plant={dt_s: five}")
    with pytest.raises(ConfigError, match=r"config plant\.dt_s: 'five' is not of type 'number'"):
        validate_config(cfg)


def test_nested_strings_stay_strings(config):
    cfg = _with_cli_config(config, "fmu={compiler: 1}")
    # fmu.compiler is a string in the schema: "1" is not turned into a number
    assert cfg["fmu"]["compiler"] == "1"


def test_dotted_config_key_is_not_snakemake_syntax():
    # `--config plant.dt_s=2.5` is refused by Snakemake itself (keys are identifiers);
    # the nested form above is the way (docs/workflow.md)
    from snakemake.cli import parse_config

    with pytest.raises(ValueError, match="valid identifier"):
        parse_config(["plant.dt_s=2.5"])


def test_policy_overrides_share_one_definition_and_are_coerced_through_it(config):
    # Table 4's rows, the extensions and the prose-only ablations all point at one $defs entry;
    # a nested --config value reaches its type through the $ref.
    from ventreserve.config_io import load_schema

    control = load_schema()["properties"]["control"]["properties"]
    for group in ("policies", "extensions", "prose_ablations"):
        assert control[group]["additionalProperties"] == {"$ref": "#/$defs/policy_override"}, group
    name = next(iter(config["control"]["prose_ablations"]))
    cfg = _with_cli_config(config, f"control={{prose_ablations: {{{name}: {{cabin_precondition: true, "
                                   f"fresh_floor: 0.5}}}}, policies: {{no_cbf: {{battery_cbf: false}}}}}}")
    validate_config(cfg)
    assert cfg["control"]["prose_ablations"][name]["cabin_precondition"] is True
    assert cfg["control"]["prose_ablations"][name]["fresh_floor"] == 0.5
    assert cfg["control"]["policies"]["no_cbf"]["battery_cbf"] is False
    # The shared definition still refuses an unknown key, and names where it is.
    ext = next(iter(config["control"]["extensions"]))
    cfg = _with_cli_config(config, f"control={{extensions: {{{ext}: {{bogus: 1}}}}}}")
    with pytest.raises(ConfigError, match=rf"config control\.extensions\.{ext}"):
        validate_config(cfg)


def test_schema_defs_are_hoisted_once_and_a_dangling_ref_is_named(tmp_path):
    import json

    from ventreserve.config_io import coerce_config_strings, load_schema

    (tmp_path / "sections").mkdir()
    (tmp_path / "config.schema.json").write_text(json.dumps({"type": "object", "properties": {}}))
    section = {"type": "object", "properties": {"x": {"$ref": "#/$defs/num"}, "y": {"$ref": "#/$defs/gone"}},
               "$defs": {"num": {"type": "number"}}}
    (tmp_path / "sections" / "a.schema.json").write_text(json.dumps(section))
    schema = load_schema(tmp_path)
    assert schema["$defs"] == {"num": {"type": "number"}} and "$defs" not in schema["properties"]["a"]
    assert coerce_config_strings({"a": {"x": "2.5"}}, schema) == {"a": {"x": 2.5}}
    with pytest.raises(ConfigError, match="#/\\$defs/gone"):
        coerce_config_strings({"a": {"y": "1"}}, schema)
    (tmp_path / "sections" / "b.schema.json").write_text(json.dumps({"type": "object", "$defs": {"num": {}}}))
    with pytest.raises(ConfigError, match="b.schema.json: \\$defs/num"):
        load_schema(tmp_path)
