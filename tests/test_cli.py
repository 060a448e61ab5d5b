"""The command line, run as a subprocess: `python -m kinematics ...`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def strict_json(text: str) -> object:
    """``json.loads`` that refuses NaN and ±Infinity, which are not JSON."""
    def refuse(name: str) -> object:
        raise AssertionError(f"the output holds {name}, which is not JSON")

    return json.loads(text, parse_constant=refuse)


def run(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "kinematics", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def write(tmp_path: Path, data: object, name: str = "problem.json") -> str:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data), encoding="utf-8")
    return str(path)


PLATE = {
    "points": [["1/2", "-sqrt(3)/6", 0], [0, "sqrt(3)/3", 0], ["-1/2", "-sqrt(3)/6", 0]],
    "velocities": [[0, 0, "(4-sqrt(2))/4"], [0, 0, "(4-sqrt(3))/4"], [0, 0, "(4+sqrt(2))/4"]],
    "accelerations": [["(-6+4*sqrt(3))/24", "(12-3*sqrt(2))/24", 0],
                      ["-(8*sqrt(3)+3*sqrt(6))/24", "-3*sqrt(3)/24", 0],
                      ["(6+4*sqrt(3))/24", "(-12+3*sqrt(2))/24", 0]],
}


def test_json_output_of_example_8_3_1_has_the_books_answers(tmp_path: Path) -> None:
    out = run("analyze", write(tmp_path, PLATE), "--json")
    assert out.returncode == 0, out.stderr
    data = strict_json(out.stdout)
    assert isinstance(data, dict)
    assert data["n_points"] == 3 and data["collinear"] is False
    assert data["velocity"]["compatible"] is True and data["velocity"]["mismatched_pairs"] == []
    assert data["omega"] == pytest.approx([-0.5, 2**0.5 / 2, 0.0], abs=1e-12)
    assert data["trace_formulation"]["singular"] is False
    assert data["trace_formulation"]["omega"] == pytest.approx(data["omega"], abs=1e-12)
    s3, s2 = 3**0.5, 2**0.5
    k = (12 - s3) / 18
    assert data["screw_axis"]["point"] == pytest.approx([k * s2, k, 0.0], abs=1e-12)
    assert data["screw_axis"]["pitch"] == pytest.approx(0.0, abs=1e-12)
    assert data["omega_dot"] == pytest.approx([0, 0, 1], abs=1e-12)
    assert data["acceleration"]["compatible"] is True
    assert isinstance(data["warnings"], list)


def test_text_report_shows_exact_forms(tmp_path: Path) -> None:
    out = run("analyze", write(tmp_path, PLATE))
    assert out.returncode == 0, out.stderr
    assert "½(−1, √2, 0)" in out.stdout or "(1/2)(−1, √2, 0)" in out.stdout
    assert "(12 − √3)/18" in out.stdout
    assert "✔ velocities compatible" in out.stdout


def test_incompatible_data_lists_the_mismatched_pair(tmp_path: Path) -> None:
    problem = {"points": [[0, 0, 0], [0, 1, 0], [0, 1, 1]],
               "velocities": [[1, 1, 0], [1, 0, 1], [-1, 0, 1]]}
    data = json.loads(run("analyze", write(tmp_path, problem), "--json").stdout)
    assert data["velocity"]["compatible"] is False
    pairs = data["velocity"]["mismatched_pairs"]
    assert any(p["points"] == [1, 2] and p["along_i"] == pytest.approx(1.0)
               and p["along_j"] == pytest.approx(0.0) for p in pairs)


def test_collinear_points_exit_0_with_null_omega_and_a_warning(tmp_path: Path) -> None:
    problem = {"points": [[0, 0, 0], [1, 1, 1], [2, 2, 2]],
               "velocities": [[0, 1, -1], [0, 1, -1], [0, 1, -1]]}
    out = run("analyze", write(tmp_path, problem), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["collinear"] is True and data["omega"] is None and data["screw_axis"] is None
    assert "collinear" in data["warning_codes"]


def test_tolerance_flag_changes_the_verdict_on_rounded_data(tmp_path: Path) -> None:
    # ṗ2 of Example 8.2.1 (c) rounded: rigid only to about 1e-4.
    problem = {"points": [[0, 0, 0], [0, 1, 0], [0, 1, 1]],
               "velocities": [[1, 1, 0], [0, 1.0001, 1], [-1, 0, 1]]}
    path = write(tmp_path, problem)
    strict = json.loads(run("analyze", path, "--json").stdout)
    loose = json.loads(run("analyze", path, "--json", "--tol", "1e-3").stdout)
    assert strict["velocity"]["compatible"] is False and loose["velocity"]["compatible"] is True


def test_wrench_problem_reports_force_and_line_of_action(tmp_path: Path) -> None:
    problem = {"points": [[0, 0, 0], ["1/2", "sqrt(3)/2", 0], ["-1/2", "sqrt(3)/2", 0]],
               "moments": [["-sqrt(2)/4", 0, 0], ["3*sqrt(2)/12", "-2*sqrt(6)/12", "2*sqrt(3)/12"],
                           ["3*sqrt(2)/12", "2*sqrt(6)/12", "-2*sqrt(3)/12"]]}
    data = json.loads(run("analyze", write(tmp_path, problem), "--json").stdout)
    assert data["kind"] == "wrench" and data["compatible"] is True
    assert data["force"] == pytest.approx([0, 3**0.5 / 3, 6**0.5 / 3], abs=1e-12)
    assert data["min_moment"] == pytest.approx([0, 0, 0], abs=1e-12)


@pytest.mark.parametrize("preset", ["example-8.2.1c", "exercise-8.2", "exercise-8.13",
                                    "exercise-8.11", "demo-8.6-spherical"])
def test_presets_analyse_from_the_command_line(preset: str) -> None:
    out = run("analyze", "--preset", preset, "--json")
    assert out.returncode == 0, out.stderr
    strict_json(out.stdout)


def test_presets_command_lists_every_preset_file() -> None:
    out = run("presets")
    assert out.returncode == 0
    stems = sorted(p.stem for p in (ROOT / "scenes" / "presets").glob("*.toml"))
    listed = sorted(line.split()[0] for line in out.stdout.splitlines() if line.strip())
    assert listed == stems


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ("{not json", "invalid JSON at line 1"),
        ('{"points": [[0,0,0],[1,0,0]], "velocities": [[0,0,0],[0,0,0]]}', "at least 3"),
        ('{"velocities": []}', "missing key 'points'"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]]}', "missing key 'velocities'"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], "velocities": [[0,0,0],[0,0,0]]}',
         "velocities: expected 3 entries"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], "velocities": [[0,0,"x"],[0,0,0],[0,0,0]]}',
         "velocities[0][2]"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], "velocities": [[0,0,0],[0,0,NaN],[0,0,0]]}',
         "finite"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], "velocities": [[0,0,0],[0,0,0],[0,0]]}',
         "velocities[2]"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], '
         '"velocities": [["__import__(\'os\')",0,0],[0,0,0],[0,0,0]]}', "velocities[0][0]"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], '
         '"velocities": [["9**9**9**9",0,0],[0,0,0],[0,0,0]]}',
         "velocities[0][0]"),
        ('[1, 2, 3]', "expected a JSON object"),
        ('{"points": [[0,0,0],[1,0,0],[0,1,0]], '
         '"velocities": [[0,0,0],[0,0,0],[0,0,0]], "oops": 1}',
         "unknown key 'oops'"),
    ],
)
def test_bad_input_exits_2_with_one_error_line(tmp_path: Path, content: str, expected: str) -> None:
    out = run("analyze", write(tmp_path, content), timeout=20)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    assert expected in lines[0]
    assert "Traceback" not in out.stderr and out.stdout == ""


def test_missing_file_and_unknown_preset_exit_2(tmp_path: Path) -> None:
    for args, expected in ((["analyze", str(tmp_path / "nope.json")], "cannot read"),
                           (["analyze", "--preset", "no-such"], "unknown preset"),
                           (["analyze"], "either a PROBLEM.json")):
        out = run(*args)
        assert out.returncode == 2 and expected in out.stderr and "Traceback" not in out.stderr


def test_rows_given_as_strings_read_like_typed_fields(tmp_path: Path) -> None:
    as_strings = {key: [", ".join(str(x) for x in row) for row in rows]
                  for key, rows in PLATE.items()}
    out = run("analyze", write(tmp_path, as_strings), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    reference = json.loads(run("analyze", write(tmp_path, PLATE, "list.json"), "--json").stdout)
    assert data["omega"] == reference["omega"]
    assert data["omega_dot"] == reference["omega_dot"]
    text = run("analyze", write(tmp_path, as_strings)).stdout
    assert "½(−1, √2, 0)" in text  # the exact forms survive: every component is exact


def test_bad_string_row_names_the_row_and_the_character(tmp_path: Path) -> None:
    problem = {"points": ["0, 0, 0", "1, 0, 0", "0, 1, 0"],
               "velocities": ["0, 0, 0", "0, 0, 2sqrt(2)", "0, 0, 0"]}
    out = run("analyze", write(tmp_path, problem))
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.strip().splitlines() == [
        "error: velocities[1]: component 3: missing operator before the name 'sqrt': implicit "
        "multiplication is not allowed, write '*' (e.g. 2*sqrt(3)) at position 8 of "
        "'0, 0, 2sqrt(2)'"]


# Magnitudes at the edges of floating point: the answer is either right and finite, or a
# one-line refusal -- never NaN or Infinity in the output, never a traceback.
_EXTREME = [(f"positions {s:g}", [[0, 0, 0], [s, 0, 0], [0, s, 0]],
             [[0, 0, 0], [0, 0, s], [0, 0, 0]]) for s in (1e-60, 1e-50, 1e-45, 1e52, 1e60)]
_EXTREME += [(f"velocities {s:g}", [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
              [[s, 0, 0], [s, 0, s], [s, 0, 0]]) for s in (1e-300, 1e-160, 1e80)]


@pytest.mark.parametrize(("name", "points", "velocities"), _EXTREME, ids=[e[0] for e in _EXTREME])
@pytest.mark.parametrize("mode", [["--json"], []], ids=["json", "text"])
def test_extreme_magnitudes_give_a_finite_answer_or_one_error_line(
        tmp_path: Path, name: str, points: list, velocities: list, mode: list[str]) -> None:
    out = run("analyze", write(tmp_path, {"points": points, "velocities": velocities}), *mode)
    assert "Traceback" not in out.stderr, out.stderr
    if out.returncode == 2:
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
        assert out.stdout == ""
        return
    assert out.returncode == 0, out.stderr
    if mode:
        strict_json(out.stdout)
    else:
        assert "nan" not in out.stdout.lower() and "inf" not in out.stdout.lower()


def _satellite(rate: float) -> dict[str, object]:
    """Three points 1 m apart, 7 000 km from the origin, at 7 500 m/s, turning at ``rate``
    rad/s about Z: exactly rigid data as a logger writes them (floats)."""
    import numpy as np

    p = np.array([[7e6, 0, 0], [7e6 + 1, 0, 0], [7e6, 1, 0]])
    v = np.array([0, 7500.0, 0]) + np.cross([0, 0, rate], p - p[0])
    return {"points": p.tolist(), "velocities": v.tolist()}


@pytest.mark.parametrize("rate", [1e-4, 1e-6])
def test_a_fast_far_satellite_is_rigid_and_turning_in_the_report_and_the_json(
        tmp_path: Path, rate: float) -> None:
    path = write(tmp_path, _satellite(rate))
    out = run("analyze", path, "--json")
    assert out.returncode == 0, out.stderr
    data = strict_json(out.stdout)
    assert isinstance(data, dict)
    assert data["velocity"]["compatible"] is True
    assert "translation" not in data["warning_codes"]
    assert data["omega"][2] == pytest.approx(rate, rel=1e-5)
    # The floor the data's own precision sets is reported beside the tolerance.
    assert data["velocity"]["round_off_floor"] > data["velocity"]["tolerance"]
    text = run("analyze", path)
    assert text.returncode == 0
    first = next(line for line in text.stdout.splitlines() if "velocities" in line)
    assert first.startswith("✔ velocities compatible") and "round-off allows" in first
