"""The ``dualeuler`` console script of the wheel: the Rust command line, run as a user runs it."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dualeuler

from conftest import Floats

#: The console script installed beside this interpreter (the test venv's ``bin/``).
SCRIPT = Path(sys.executable).parent / ("dualeuler.exe" if os.name == "nt" else "dualeuler")

#: The sample motion of ``dualeuler demo``: ZYX screws in degrees and millimetres.
SAMPLE_DEG = [15.0, -8.0, 5.0]
SAMPLE_MM = [2.0, -1.5, 0.8]


def run(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout, check=False
    )


def test_the_script_is_installed() -> None:
    assert SCRIPT.is_file() and os.access(SCRIPT, os.X_OK), SCRIPT


def test_help_lists_the_commands() -> None:
    out = run("--help")
    assert out.returncode == 0, out.stderr
    for command in ["gimbal", "emulate", "record", "replay", "ankle", "angles", "demo"]:
        assert re.search(rf"^\s+{command}\s", out.stdout, re.MULTILINE), out.stdout
    assert "Usage: dualeuler" in out.stdout
    assert "Exit codes" in out.stdout
    version = run("--version")
    assert (version.returncode, version.stdout.strip()) == (0, f"dualeuler {dualeuler.__version__}")


def test_usage_errors_exit_2() -> None:
    out = run("gimbal", "--bogus")
    assert out.returncode == 2
    assert "unexpected argument '--bogus'" in out.stderr and out.stdout == ""
    # no subcommand: the help on stderr, a usage error
    none = run()
    assert none.returncode == 2 and "Usage" in none.stderr


def test_a_failing_command_prints_its_error_chain() -> None:
    out = run("replay", "/nonexistent/capture.bin")
    assert out.returncode == 3
    lines = out.stderr.splitlines()
    assert lines[0].startswith("dualeuler: cannot use /nonexistent/capture.bin")
    # each cause once: this one's text is already on the first line, so no "caused by" line
    assert "No such file or directory" in lines[0]
    assert out.stderr.count("No such file or directory") == 1
    assert all(line.startswith("  caused by: ") for line in lines[1:])


def screw(axis: str, angle_deg: float, d: float) -> Floats:
    """The homogeneous screw: rotation about and translation along a coordinate axis."""
    h = np.eye(4)
    h[:3, :3] = Rotation.from_euler(axis.lower(), angle_deg, degrees=True).as_matrix()
    h[:3, 3] = d * np.eye(3)["xyz".index(axis.lower())]
    return h


def screws(seq: str, angles: list[float], mm: list[float]) -> Floats:
    """Intrinsic ``ABC``: H_A H_B H_C; extrinsic ``abc``: H_c H_b H_a."""
    factors = [screw(a, theta, d) for a, theta, d in zip(seq, angles, mm)]
    if seq.islower():
        factors.reverse()
    product = np.eye(4)
    for factor in factors:
        product = product @ factor
    return product


def test_demo_prints_the_sample_in_all_24_conventions() -> None:
    out = run("demo")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == (
        "Sample motion x_F = R x_M + t, from ZYX screws [15.0, -8.0, 5.0] deg / "
        "[2.0, -1.5, 0.8] mm"
    )
    assert lines[2].split() == [
        "seq", "θ1", "°", "θ2", "°", "θ3", "°", "d1", "mm", "d2", "mm", "d3", "mm", "cond",
        "round", "trip",
    ]  # fmt: skip
    rows = [line.split() for line in lines[3:]]
    assert len(rows) == 24 and len({r[0] for r in rows}) == 24
    assert rows[0][:7] == ["ZYX", "15.0000", "-8.0000", "5.0000", "2.0000", "-1.5000", "0.8000"]
    motion = screws("ZYX", SAMPLE_DEG, SAMPLE_MM)
    sample = Rotation.from_matrix(motion[:3, :3])
    for row in rows:
        seq, numbers = row[0], [float(v) for v in row[1:7]]
        # the angles are scipy's (printed to 1e-4 degrees)
        np.testing.assert_allclose(numbers[:3], sample.as_euler(seq, degrees=True), atol=6e-5)
        # the three screws, multiplied out in numpy, give back the sample motion
        np.testing.assert_allclose(screws(seq, numbers[:3], numbers[3:]), motion, atol=5e-4)
        assert float(row[8]) < 1e-12


def test_gimbal_on_the_virtual_clock_prints_table_1() -> None:
    out = run("gimbal", "--virtual-clock", "--every", "20")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("Gimbal accuracy test (Ying & Kim 2002, Section 3.1): 6 steps")
    assert "virtual clock" in out.stdout
    number = r"(\d+\.\d+) ± (\d+\.\d+)"
    rows = re.findall(rf"(Rotation|Translation)\s+{number}\D+{number}\D+{number}", out.stdout)
    assert [r[0] for r in rows] == ["Rotation", "Translation"] * 3, out.stdout
    for _, paper, _, closed_form, _, sqp, _ in rows:
        # both estimators well inside the paper's errors
        assert float(closed_form) < float(paper) and float(sqp) < float(paper)
    assert "closed form: 6 steps" in out.stdout and "paper's SQP: 6 steps" in out.stdout


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    assert len(data) > 20_000, path  # a drawn figure, not an empty canvas
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_ankle_writes_the_table_and_both_figures(tmp_path: Path) -> None:
    out = run("ankle", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    table = (tmp_path / "ankle_dual_euler.csv").read_text().splitlines()
    assert table[0] == (
        "trial,time_s,theta_z_deg,theta_y_deg,theta_x_deg,d_z_mm,d_y_mm,d_x_mm,fit_rms_mm"
    )
    # one row per frame of each trial, as the summary counts them
    summary = re.findall(r"^\s+(trial\d)\s+(\d+) frames", out.stdout, re.MULTILINE)
    frames = {name: int(n) for name, n in summary}
    assert len(frames) == 3
    rows = [line.split(",") for line in table[1:]]
    assert {name: sum(r[0] == name for r in rows) for name in frames} == frames
    assert png_size(tmp_path / "fig5_dual_euler_angles.png") == (1320, 720)
    assert png_size(tmp_path / "fig6_coupling.png") == (1440, 660)


def test_ankle_into_an_unwritable_directory_exits_6(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    out = run("ankle", "--out", str(blocker / "out"))
    assert out.returncode == 6
    assert out.stderr.startswith("dualeuler: figures: cannot write"), out.stderr
    assert out.stderr.count("Not a directory") == 1, out.stderr


@pytest.mark.skipif(os.name == "nt", reason="SIGINT to a child process is POSIX")
def test_ctrl_c_ends_a_running_command() -> None:
    with subprocess.Popen(
        [str(SCRIPT), "emulate", "--seconds", "60"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    ) as proc:
        try:
            assert proc.stdout is not None
            assert proc.stdout.readline().startswith("/dev/")  # the emulator's pseudo-terminal
            proc.send_signal(signal.SIGINT)
            assert proc.wait(timeout=10) == -signal.SIGINT
        finally:
            proc.kill()
