"""The command line and the figure."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from sfr.cli import main


def test_json_summary(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["silo", "--width", "60", "--height", "40", "--figure", "none", "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["grid"] == {"nx": 120, "ny": 80, "cell": 0.5, "cells": 9600}
    assert s["outflow"]["orifice_u_star"] == pytest.approx(4.0, rel=1e-12)
    assert s["kinematic_b"]["sfr_prediction_L_s_over_2"] == 1.5
    assert s["kinematic_b"]["slope"][0] == pytest.approx(1.5, rel=0.02)


def test_text_summary_and_figure(tmp_path: Path) -> None:
    fig = tmp_path / "silo.png"
    out = subprocess.run(
        [sys.executable, "-m", "sfr", "silo", "--width", "60", "--height", "40", "--figure", str(fig)],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "grid: 120 x 80 = 9600 cells" in out
    assert "Kinematic-Model b" in out
    assert fig.stat().st_size > 20_000
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_option_is_a_clean_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["silo", "--phi", "95", "--figure", "none"]) == 2
    assert "phi" in capsys.readouterr().err


def test_small_silo_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # H < 5 + 2 L_s: no default profile height fits; the figure falls back to mid-height
    fig = tmp_path / "small.png"
    assert main(["silo", "--width", "10", "--height", "10", "--figure", str(fig), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "grid: 20 x 20 = 400 cells" in out and f"figure: {fig}" in out
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("argv, message", [
    (["--vtk", "{tmp}/out.foo"], r"invalid --vtk = '.*out.foo': unknown file type '.foo'; allowed .vtu, .vtk"),
    (["--vtk", "{tmp}"], r"invalid --vtk = '.*': is a directory"),
    (["--save", "{tmp}"], r"invalid --save = '.*': is a directory"),
    (["--save", "/nonexistent/x.nc"], r"invalid --save = '/nonexistent/x.nc': no such directory '/nonexistent'"),
    (["--save", ""], r"invalid --save = '': allowed a non-empty file path"),
])
def test_output_paths_are_checked_before_the_solve(argv: list[str], message: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str],
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    import re

    from sfr import _presets

    monkeypatch.setattr(_presets, "make", lambda *a: pytest.fail("solved despite an unwritable output"))
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(["heap", *argv, "--no-progress"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert re.fullmatch("sfr: error: " + message + ".*", line), line


def test_config_json_must_be_a_boolean(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text('preset = "planar-shear"\n[parameters]\ngap = 4\n[output]\njson = "no"\n')
    assert main(["run", str(cfg), "--no-progress"]) == 2
    assert _one_error_line(capsys.readouterr().err) == \
        "sfr: error: invalid [output] json = 'no' in c.toml: allowed true or false"
    cfg.write_text('preset = "planar-shear"\n[parameters]\ngap = 4\n[output]\njson = false\n')
    assert main(["run", str(cfg), "--no-progress"]) == 0
    assert capsys.readouterr().out.startswith("SFR planar-shear")


@pytest.mark.parametrize("argv", [["rough-silo", "--width", "100000", "--height", "100000"],
                                  ["hopper", "--height", "100000"]])
def test_too_large_for_memory_is_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--no-progress"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith("sfr: error: ") and ("memory" in line or "GB" in line or "GiB" in line or "allowed at most" in line), line


def test_memory_errors_are_exit_2(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from sfr import _presets

    def boom(*a: object) -> None:
        raise MemoryError("Unable to allocate 74.5 GiB for an array with shape (100000, 100000)")

    monkeypatch.setattr(_presets, "make", boom)
    assert main(["heap", "--no-progress"]) == 2
    assert _one_error_line(capsys.readouterr().err) == \
        "sfr: error: out of memory: Unable to allocate 74.5 GiB for an array with shape (100000, 100000)"


def test_ctrl_c_is_one_line_and_130(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from sfr import _presets

    def interrupted(*a: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(_presets, "make", interrupted)
    assert main(["heap", "--no-progress"]) == 130
    assert _one_error_line(capsys.readouterr().err) == "sfr: interrupted"


def test_sigint_during_a_solve() -> None:
    # a real SIGINT to the main thread 1 s into a long silo solve (after the imports:
    # an interrupt while Python is still importing sfr is not the CLI's to catch)
    code = ("import os, signal, sys, threading; from sfr.cli import main; "
            "threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT)).start(); "
            "sys.exit(main(['silo', '--width', '400', '--height', '400', '--figure', 'none', '--no-progress']))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 130, (p.returncode, p.stderr)
    assert p.stderr.strip() == "sfr: interrupted" and p.stdout == ""


def test_broken_pipe_is_quiet() -> None:
    # sfr couette --json | head: the reader is gone before the summary is written
    p = subprocess.Popen([sys.executable, "-m", "sfr", "couette", "--json"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    assert p.stdout is not None
    p.stdout.close()
    _, err = p.communicate(timeout=60)
    assert err.decode() == "" and p.returncode == 141, (p.returncode, err)


def test_unknown_exceptions_keep_their_traceback(monkeypatch: pytest.MonkeyPatch) -> None:
    from sfr import _presets

    def bug(*a: object) -> None:
        raise AttributeError("a bug")

    monkeypatch.setattr(_presets, "make", bug)
    with pytest.raises(AttributeError, match="a bug"):
        main(["heap", "--no-progress"])
