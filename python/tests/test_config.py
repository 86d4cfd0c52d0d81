"""skillab.compose / config_yaml / validate against `skillab config` and `skillab validate`, and the
errors: the same message, file, line and column as the command prints."""

import re

import pytest

import skillab
from conftest import GRID, TOPPLE, cli


def test_config_yaml_is_what_the_command_prints():
    ovs = GRID + ["encoder.mca_rate=0.02", "+curiosity.extra=1"]
    out = cli("config", TOPPLE, *ovs, "--seed", 7).stdout
    assert skillab.config_yaml(TOPPLE, ovs, seed=7) == out


def test_compose_is_the_commands_config_as_a_dict():
    ovs = GRID + ["encoder.mca_rate=0.02"]
    out = cli("config", TOPPLE, *ovs).stdout
    d = skillab.compose(TOPPLE, ovs)
    assert d == skillab.parse_yaml(out)
    # Typed as YAML types them.
    assert d["seed"] == 0 and isinstance(d["seed"], int)
    assert d["encoder"]["mca_rate"] == 0.02
    assert d["encoder"]["plugin"] == "incsfa"
    assert d["simulator"]["plugin"] == "grid"
    assert d["abstractions"]["load"] is None
    assert d["skills"]["build"] is True
    assert d["options"][0]["name"] == "random_walk"


def test_validate_reports_missing_sections_like_the_command(tmp_path):
    cfg = tmp_path / "enc.yaml"
    cfg.write_text("seed: 1\nencoder:\n  plugin: incsfa\n  output_dim: 2\n")
    missing = skillab.validate(cfg)
    out = cli("validate", cfg).stdout
    assert missing and all(m in out for m in missing)
    assert "partial" in out


def command_error(args):
    p = cli(*args, check=False)
    return p.returncode, p.stderr


def test_unknown_key_override_raises_with_the_commands_message():
    ovs = GRID + ["encoder.mca_rat=0.1"]
    with pytest.raises(skillab.ConfigError) as e:
        skillab.compose(TOPPLE, ovs)
    code, err = command_error(["validate", TOPPLE, *ovs])
    assert code == 2
    assert str(e.value) in err
    assert e.value.override == "encoder.mca_rat=0.1"
    assert "mca_rate" in str(e.value)  # the suggestion
    assert isinstance(e.value, ValueError) and isinstance(e.value, skillab.Error)


def test_bad_value_in_a_file_raises_at_its_line_and_column(tmp_path):
    cfg = tmp_path / "bad.yaml"
    lines = TOPPLE.read_text().splitlines()
    # The encoder section of the experiment, with a value out of range at a known place.
    lines.append("encoder:")
    lines.append("  mca_rate: -0.5")
    cfg.write_text("\n".join(lines) + "\n")
    with pytest.raises(skillab.ConfigError) as e:
        skillab.compose(cfg, GRID)
    code, err = command_error(["validate", cfg, *GRID])
    assert code == 2
    assert str(e.value) in err
    assert e.value.file == str(cfg)
    assert e.value.line == len(lines)
    assert e.value.column == 13
    m = re.search(re.escape(str(cfg)) + r":(\d+):(\d+)", err)
    assert m and (int(m.group(1)), int(m.group(2))) == (e.value.line, e.value.column)
    assert e.value.location == f"{cfg}:{len(lines)}:13"


def test_yaml_syntax_error_has_its_location(tmp_path):
    cfg = tmp_path / "syntax.yaml"
    cfg.write_text("seed: 1\nencoder: {plugin: incsfa\n")
    with pytest.raises(skillab.ConfigError) as e:
        skillab.compose(cfg)
    code, err = command_error(["validate", cfg])
    assert code == 2 and str(e.value) in err
    assert e.value.file == str(cfg) and e.value.line is not None


def test_missing_plugin_raises_plugin_error_like_the_command():
    ovs = GRID + ["encoder.plugin=no_such_encoder"]
    with pytest.raises(skillab.PluginError) as e:
        skillab.compose(TOPPLE, ovs)
    code, err = command_error(["validate", TOPPLE, *ovs])
    assert code == 3
    assert e.value.kind == "not found"
    # The command prints the message over several lines after its prefix.
    assert str(e.value).splitlines()[0] in err
    assert "no_such_encoder" in str(e.value)


def test_bad_seed_is_a_usage_error():
    with pytest.raises(skillab.UsageError):
        skillab.compose(TOPPLE, GRID, seed=-1)
