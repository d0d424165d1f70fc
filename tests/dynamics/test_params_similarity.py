"""Parameter tree, similarity scaling (closed-form ratios for C_l = 10) and the model files."""

import math
from pathlib import Path

import pytest

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.params import SCHEMA
from shearer_doe.dynamics.similarity import UNIT_DIMENSIONS, ratios
from shearer_doe.errors import ConfigError, InvalidParameterError
from shearer_doe.io.model_files import model_files, read_parameters

ROOT = Path(__file__).resolve().parents[2]
FULL = load_parameters({})


def test_every_key_names_its_unit_and_has_a_tag():
    suffix = {
        "kg": "_kg",
        "m": "_m",
        "N/m": "_n_per_m",
        "N s/m": "_n_s_per_m",
        "m/s": "_m_s",
        "m/min": "_m_min",
        "m/s^2": "_m_s2",
        "s/m": "_s_per_m",
        "1/m": "_per_m",
        "kg m^2": "_kg_m2",
        "N m/rad": "_n_m_per_rad",
        "N m s/rad": "_n_m_s_per_rad",
        "W": "_w",
        "1/min": "_rpm",
        "deg": "_deg",
        "rad": "_rad",
    }
    for sec, keys in SCHEMA.items():
        for key, p in keys.items():
            assert p.tag in {"T", "G", "L", "R", "E"}, key
            assert p.unit in UNIT_DIMENSIONS, key
            if p.unit in suffix:
                assert key.endswith(suffix[p.unit]), f"{sec}.{key} ({p.unit})"


def test_cauchy_ratios_for_c_l_10():
    r = ratios(10.0, "cauchy")
    # model.md §3.2: frequency 1/10, velocity 1, acceleration 1/10, force 100, stiffness 10
    assert r["frequency"] == pytest.approx(0.1)
    assert r["velocity"] == pytest.approx(1.0)
    assert r["acceleration"] == pytest.approx(0.1)
    assert r["force"] == pytest.approx(100.0)
    assert r["stiffness"] == pytest.approx(10.0)
    assert r["mass"] == pytest.approx(1000.0)
    assert r["stress"] == pytest.approx(1.0)


def test_froude_ratios_for_c_l_10():
    r = ratios(10.0, "froude")
    assert r["time"] == pytest.approx(math.sqrt(10))
    assert r["acceleration"] == pytest.approx(1.0)
    assert r["force"] == pytest.approx(1000.0)
    assert r["velocity"] == pytest.approx(math.sqrt(10))


def test_scaled_model_frequencies_are_ten_times_higher_and_gravity_is_violated():
    model, report = scale_parameters(FULL, length_ratio=10.0)
    for k_key, m_key in (
        ("contact_stiffness_vertical_n_per_m", "guide_mass_kg"),
        ("connection_stiffness_n_per_m", "flat_mass_kg"),
    ):
        f_full = math.sqrt(FULL["boot"][k_key] / FULL["boot"][m_key])
        f_model = math.sqrt(model["boot"][k_key] / model["boot"][m_key])
        assert f_model / f_full == pytest.approx(10.0)
    assert model["body"]["mass_kg"] == pytest.approx(55.0)  # model.md §3.2 baseline
    assert model["mesh"]["pin_pitch_m"] == pytest.approx(0.0126)
    assert model["operation"]["haulage_speed_m_min"] == FULL["operation"]["haulage_speed_m_min"]
    assert model["excitation"]["drum_speed_rpm"] == pytest.approx(300.0)
    assert report["violated"] == ["g m / (k l)"]
    assert "three_body.particle_size_m" in report["unscaled"]
    assert model["three_body"]["particle_size_m"] == FULL["three_body"]["particle_size_m"]
    _, froude = scale_parameters(FULL, length_ratio=10.0, law="froude")
    assert froude["violated"] == ["k / (E l), same material"]


def test_model_files_are_what_the_schema_and_similarity_render():
    texts = model_files(ROOT / "model")
    for name, text in texts.items():
        assert (ROOT / "model" / name).read_text(encoding="utf-8") == text, (
            f"model/{name} is stale: run `shearer-doe model-files model/`"
        )
    full = read_parameters(ROOT / "model" / "mg500-1130.toml")
    model = read_parameters(ROOT / "model" / "mg500-1130-1to10.toml")
    assert dict(full["body"]) == dict(FULL["body"])
    assert model["boot"]["connection_stiffness_n_per_m"] == pytest.approx(5e7)


def test_overrides_and_bad_keys():
    p = with_overrides(FULL, {"condition.roll_deg": 5.0, "friction.law": "stribeck"})
    assert p["condition"]["roll_deg"] == 5.0 and p["friction"]["law"] == "stribeck"
    with pytest.raises(InvalidParameterError, match="not a model parameter"):
        with_overrides(FULL, {"condition.yaw_deg": 1.0})
    with pytest.raises(InvalidParameterError, match=r"unknown key `boot\.mass_kg`"):
        load_parameters({"boot": {"mass_kg": 1.0}})


def test_bad_parameter_file_is_a_config_error(tmp_path):
    bad = tmp_path / "m.toml"
    bad.write_text("[body]\nmass_kg = 'heavy'\n")
    with pytest.raises(ConfigError, match="must be a number"):
        read_parameters(bad)


def test_thesis_experiment_names_model_parameters():
    from shearer_doe.design import make_plan
    from shearer_doe.io import load_experiment

    plan = make_plan(load_experiment(ROOT / "experiments" / "thesis-l16" / "experiment.toml"))
    for run in plan.table["run"]:
        with_overrides(FULL, plan.settings(int(run)))  # raises on any unknown path
