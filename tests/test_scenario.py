"""Scenario schema and loader: the built-in `paper` scenario against spec section 9 (Table 1,
Table 2, the stated defaults), and every kind of bad input rejected with the key path, the value
and what is allowed."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from strapdown import InvalidInputError
from strapdown.errors import ScenarioError
from strapdown.scenario import (
    InitialState,
    Scenario,
    builtin_scenarios,
    builtin_text,
    load_scenario,
    parse_scenario,
)

PAPER_TEXT = builtin_text("paper")


def paper_with(old: str, new: str) -> str:
    """The paper scenario's text with the one line ``old`` replaced by ``new``."""
    assert PAPER_TEXT.count(old) == 1, old
    return PAPER_TEXT.replace(old, new)


def rejected(text: str) -> str:
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(text, "test scenario")
    return str(caught.value)


def test_paper_is_built_in() -> None:
    assert "paper" in builtin_scenarios()


def test_paper_table_1_instruments() -> None:
    """Spec section 9, Table 1: Q, H, C of G1-G3 and m, L, kY of A1-A3."""
    instruments = load_scenario("paper").instruments
    gyros = (instruments.g1, instruments.g2, instruments.g3)
    for gyro, q_kg_m2 in zip(gyros, (4.3e-5, 4.8e-5, 5.85e-5), strict=True):
        assert gyro.q_kg_m2 == q_kg_m2
        assert gyro.inertia_kg_m2 == q_kg_m2  # the stated assumption B = Q
        assert gyro.angular_momentum_kg_m2_s == 0.237
        assert gyro.spring_rate_n_m_rad == 2.8
    for accelerometer in (instruments.a1, instruments.a2, instruments.a3):
        assert accelerometer.mass_kg == 30e-3
        assert accelerometer.arm_m == 12e-3
        assert accelerometer.spring_rate_n_m_rad == 15.6e-3
        point_mass_kg_m2 = 30e-3 * 12e-3**2
        assert accelerometer.inertia_kg_m2 == pytest.approx(point_mass_kg_m2, rel=1e-12)
        assert accelerometer.d_kg_m2 == pytest.approx(point_mass_kg_m2, rel=1e-12)
        assert accelerometer.friction_n_m == 0.0
    assert instruments.damping_ratio == 0.7


def test_paper_table_2_angle_laws() -> None:
    """Spec section 9, Table 2: β_X = 0.1 sin 0.8t, β_Y = 0.07 sin t, β_Z = 0.13 sin 0.2t,
    φ_X = 0.05 sin 2t, φ_Y = 0.1 sin 1.1t, φ_Z = sin 0.6t."""
    angles = load_scenario("paper").angles
    assert angles is not None
    laws = angles.laws()
    table_2 = {
        "beta_x": (0.1, 0.8),
        "beta_y": (0.07, 1.0),
        "beta_z": (0.13, 0.2),
        "phi_x": (0.05, 2.0),
        "phi_y": (0.1, 1.1),
        "phi_z": (1.0, 0.6),
    }
    assert {k: (v.amplitude_rad, v.frequency_rad_s) for k, v in laws.items()} == table_2
    assert all(law.phase_rad == 0.0 for law in laws.values())


def test_paper_section_9_defaults() -> None:
    scenario = load_scenario("paper")
    assert scenario.launch is not None
    assert (scenario.launch.latitude_deg, scenario.launch.longitude_deg) == (50.0, 36.25)
    assert scenario.earth.ellipsoid == "krasovsky_triaxial"
    assert scenario.earth.gravity_model == "maccullagh"
    assert scenario.earth.rotation is False
    assert (scenario.sampling.duration_s, scenario.sampling.rate_hz) == (60.0, 1000.0)
    assert scenario.sampling.sample_count == 60_001
    assert scenario.compensation.level == "paper"
    initial = scenario.initial
    assert isinstance(initial, InitialState)
    assert (initial.yaw_deg, initial.pitch_deg, initial.roll_deg) == (0.0, 0.0, 0.0)
    assert initial.r_l_m == initial.velocity_l_m_s == [0.0, 0.0, 0.0]


def test_paper_marks_its_assumptions() -> None:
    """Each default the paper does not state is in the `assumptions` list and marked in a
    comment."""
    assumptions = " ".join(load_scenario("paper").assumptions)
    for topic in ("B_i = Q_i", "m L^2", "damping ratio 0.7", "Q_co = 0", "Kharkiv", "rotation"):
        assert topic in assumptions, topic
    assert PAPER_TEXT.count("# ASSUMPTION") >= 10


def test_paper_text_is_the_file_loaded(tmp_path: Path) -> None:
    copy = tmp_path / "copy.toml"
    copy.write_text(PAPER_TEXT, encoding="utf-8")
    assert load_scenario(copy) == load_scenario("paper")


def test_digest_ignores_layout_and_sees_values() -> None:
    paper = load_scenario("paper")
    without_comments = "\n".join(line.split("#")[0] for line in PAPER_TEXT.splitlines())
    assert parse_scenario(without_comments).digest == paper.digest
    changed = parse_scenario(paper_with("rate_hz = 1000.0", "rate_hz = 2000.0"))
    assert changed.digest != paper.digest
    assert re.fullmatch(r"[0-9a-f]{64}", paper.digest)


def test_scenario_error_is_invalid_input_and_value_error() -> None:
    assert issubclass(ScenarioError, InvalidInputError)
    assert issubclass(ScenarioError, ValueError)


def test_unknown_top_level_key() -> None:
    message = rejected("wind_m_s = 3.0\n" + PAPER_TEXT)
    assert "wind_m_s: unknown key (value 3.0)" in message
    assert "allowed keys here: aiding, angles, assumptions, compensation" in message


def test_unknown_nested_key_lists_the_allowed_ones() -> None:
    message = rejected(
        paper_with(
            "spring_rate_n_m_rad = 2.8\n\n[instruments.G2]",
            "spring_rate_n_m_rad = 2.8\nspring_n_m = 1.0\n\n[instruments.G2]",
        )
    )
    assert "instruments.G1.spring_n_m: unknown key (value 1.0)" in message
    assert "angular_momentum_kg_m2_s" in message
    assert "spring_rate_n_m_rad" in message


def test_renamed_position_keys_name_the_new_key() -> None:
    """The keys renamed when positions became ``r_<frame>_m`` are refused, naming the new key."""
    message = rejected(paper_with("r_l_m = [0.0, 0.0, 0.0]", "position_l_m = [0.0, 0.0, 0.0]"))
    assert "initial.position_l_m: renamed to initial.r_l_m (positions are r_<frame>_m)" in message
    knots = "".join(
        f"[[truth.waypoints]]\nt_s = {t}\nposition_i_m = [0.0, 0.0, 0.0]\n"
        "euler_deg = [0.0, 0.0, 0.0]\n"
        for t in (0.0, 1.0, 2.0)
    )
    message = rejected(PAPER_TEXT + '\n[truth]\nkind = "waypoints"\n' + knots)
    assert "truth.waypoints.0.position_i_m: renamed to truth.waypoints.0.r_i_m" in message
    static = '\n[truth]\nkind = "static"\n[truth.parameters]\ny_l_m = 2.0\n'
    message = rejected(PAPER_TEXT + static)
    assert "truth.parameters.y_l_m: renamed to truth.parameters.r_l_y_m" in message


def test_unknown_instrument() -> None:
    message = rejected(PAPER_TEXT + "\n[instruments.G4]\nq_kg_m2 = 1.0\n")
    assert "instruments.G4: unknown key" in message
    assert "A1, A2, A3, G1, G2, G3, damping_ratio" in message


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("duration_s = 60.0", 'duration_s = "60"', "sampling.duration_s = '60': Input should be"),
        ("rotation = false", "rotation = 1", "earth.rotation = 1: Input should be a valid boolean"),
        (
            "r_l_m = [0.0, 0.0, 0.0]",
            "r_l_m = [0.0, 0.0]",
            "initial.r_l_m = [0.0, 0.0]: List should have at least 3 items",
        ),
        ("decimation = 1 ", "decimation = 1.5 ", "outputs.decimation = 1.5: Input should be"),
    ],
)
def test_wrong_type(old: str, new: str, expected: str) -> None:
    assert expected in rejected(paper_with(old, new))


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        (
            "rate_hz = 1000.0",
            "rate_hz = 10.0",
            "sampling.rate_hz = 10.0: Input should be greater than or equal to 100",
        ),
        (
            "latitude_deg = 50.0",
            "latitude_deg = 91.0",
            "launch.latitude_deg = 91.0: Input should be less than or equal to 90",
        ),
        (
            "duration_s = 60.0",
            "duration_s = -1.0",
            "sampling.duration_s = -1.0: Input should be greater than 0",
        ),
        (
            "duration_s = 60.0",
            "duration_s = nan",
            "sampling.duration_s = nan: Input should be a finite number",
        ),
        ("damping_ratio = 0.7", "damping_ratio = -0.1", "instruments.damping_ratio = -0.1"),
        (
            "spring_rate_n_m_rad = 2.8\n\n[instruments.G2]",
            "spring_rate_n_m_rad = 0.0\n\n[instruments.G2]",
            "instruments.G1.spring_rate_n_m_rad = 0.0: Input should be greater than 0",
        ),
        (
            'level = "paper"',
            'level = "exact"',
            "compensation.level = 'exact': Input should be 'naive', 'paper' or 'full'",
        ),
        (
            'ellipsoid = "krasovsky_triaxial"',
            'ellipsoid = "sphere"',
            "earth.ellipsoid = 'sphere': must be one of ['krasovsky_1940', 'krasovsky_triaxial', "
            "'wgs84']",
        ),
        (
            'attitude_method = "rotation-vector"',
            'attitude_method = "euler"',
            "navigation.attitude_method = 'euler': Input should be 'rotation-vector' or 'poisson'",
        ),
        (
            'gravity_model = "maccullagh"',
            'gravity_model = "egm2008"',
            "earth.gravity_model = 'egm2008': Input should be 'maccullagh', 'paper-printed', 'j2', "
            "'central', 'wgs84-normal', 'zonal-j6' or 'spherical-harmonics'",
        ),
    ],
)
def test_out_of_range(old: str, new: str, expected: str) -> None:
    assert expected in rejected(paper_with(old, new))


def test_frequency_above_nyquist() -> None:
    text = paper_with(
        "amplitude_rad = 0.05\nfrequency_rad_s = 2.0",
        "amplitude_rad = 0.05\nfrequency_rad_s = 4000.0",
    )
    message = rejected(text)
    assert "angles.phi_x.frequency_rad_s = 4000.0 is at or above the Nyquist rate" in message
    assert "3141.59 rad/s" in message


def test_too_few_samples() -> None:
    # No upper cap any more (issue 12): the run streams, and its kept output is checked against
    # memory and disk when it starts (tests/test_pipeline.py).
    message = rejected(paper_with("duration_s = 60.0", "duration_s = 0.001"))
    # The table is named, not dumped into the message (issue 12, defect 9).
    assert "sampling: duration_s × rate_hz" in message
    assert "{'duration_s'" not in message
    assert "duration_s × rate_hz gives 2 samples; at least 3 are needed" in message


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("duration_s = 60.0", "", "sampling.duration_s: required key is missing"),
        ('name = "paper"', "", "name: required key is missing"),
        (
            "[angles.phi_z]\namplitude_rad = 1.0\nfrequency_rad_s = 0.6",
            "",
            "angles.phi_z: required key is missing",
        ),
        (
            "[angles.beta_y]\namplitude_rad = 0.07",
            "[angles.beta_y]",
            "angles.beta_y.amplitude_rad: required key is missing",
        ),
    ],
)
def test_missing_required(old: str, new: str, expected: str) -> None:
    assert expected in rejected(paper_with(old, new))


def test_several_problems_reported_together() -> None:
    text = paper_with("rate_hz = 1000.0", "rate_hz = 1.0").replace(
        "latitude_deg = 50.0", "latitude_deg = -95.0"
    )
    message = rejected(text)
    assert "sampling.rate_hz = 1.0" in message
    assert "launch.latitude_deg = -95.0" in message


def test_truth_section_is_checked_and_excludes_the_angle_laws() -> None:
    message = rejected(PAPER_TEXT + '\n[truth]\nmotion = "circle"\n')
    assert (
        "truth.motion: unknown key (value 'circle'); "
        "allowed keys here: csv_path, kind, parameters, waypoints" in message
    )
    message = rejected(PAPER_TEXT + '\n[truth]\nkind = "coning"\n')
    assert "give exactly one of [angles] (sensor-angle laws) and [truth]" in message


def test_toml_syntax_error() -> None:
    message = rejected(paper_with("rate_hz = 1000.0", "rate_hz = = 1000.0"))
    assert "test scenario is not valid TOML" in message
    assert "line" in message


def test_unknown_builtin_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"no built-in scenario 'papr'.*'paper'"):
        load_scenario("papr")
    missing = tmp_path / "missing.toml"
    with pytest.raises(ScenarioError, match=r"cannot read scenario file .*missing\.toml"):
        load_scenario(missing)


def test_overrides_are_validated() -> None:
    paper = load_scenario("paper")
    shorter = paper.with_overrides(level="full", duration_s=2.0, rate_hz=500.0)
    assert (shorter.compensation.level, shorter.sampling.duration_s) == ("full", 2.0)
    assert shorter.sampling.sample_count == 1001
    assert paper.sampling.duration_s == 60.0
    with pytest.raises(ScenarioError, match=r"sampling\.rate_hz = -5\.0"):
        paper.with_overrides(rate_hz=-5.0)


def test_minimal_scenario_takes_the_defaults() -> None:
    laws = "\n".join(
        f"[angles.{key}]\namplitude_rad = 0.1\nfrequency_rad_s = 1.0"
        for key in ("beta_x", "beta_y", "beta_z", "phi_x", "phi_y", "phi_z")
    )
    text = (
        'name = "minimal"\n[sampling]\nduration_s = 1.0\nrate_hz = 200.0\n'
        f"[launch]\nlatitude_deg = 0.0\nlongitude_deg = 0.0\n{laws}\n"
    )
    scenario = parse_scenario(text)
    assert scenario.compensation.level == "paper"
    assert scenario.instruments.damping_ratio == 0.7
    assert scenario.instruments.g1.spring_rate_n_m_rad is None
    assert scenario.outputs.decimation == 1
    assert scenario.sampling.sample_count == 201


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e3, max_value=1e3))
def test_latitude_accepted_exactly_in_range(latitude_deg: float) -> None:
    data = tomllib.loads(PAPER_TEXT)
    data["launch"]["latitude_deg"] = latitude_deg
    if -90.0 <= latitude_deg <= 90.0:
        launch = Scenario.model_validate(data).launch
        assert launch is not None
        assert launch.latitude_deg == latitude_deg
    else:
        with pytest.raises(ValueError, match="latitude_deg"):
            Scenario.model_validate(data)


@given(
    st.floats(min_value=0.01, max_value=100.0),
    st.floats(min_value=100.0, max_value=10_000.0),
)
def test_sample_count_covers_the_duration(duration_s: float, rate_hz: float) -> None:
    """Samples at k / rate_hz for k = 0 .. N-1 reach duration_s within one sample period."""
    assume(duration_s * rate_hz >= 2.0)
    scenario = load_scenario("paper")
    count = scenario.with_overrides(duration_s=duration_s, rate_hz=rate_hz).sampling.sample_count
    last_t_s = (count - 1) / rate_hz
    assert last_t_s <= duration_s * (1 + 1e-12)
    assert duration_s - last_t_s < 1.0 / rate_hz
