"""Bad input around the wheel (docs/python.md, "Installing as a wheel"): the `skein` console
script when its bundled tool is missing or cannot run, and setup.py when CMake fails or the build
folder is not one of this source tree. The wheel itself is tested by wheel_test.py (label wheel).
"""

import os
import subprocess
import sys

import pytest

from conftest import REPO, SKEIN, cli_run
from skein import _installation, _launcher


def test_the_launcher_runs_the_tool_and_passes_its_exit_code():
    ok = subprocess.run([sys.executable, "-m", "skein._launcher", "--version"], capture_output=True,
                        text=True)
    assert ok.returncode == 0 and ok.stdout.startswith("skein "), ok.stderr
    bad = subprocess.run([sys.executable, "-m", "skein._launcher", "check", "nope.yaml"],
                         capture_output=True, text=True)
    assert bad.returncode == 2, bad.stderr
    assert "skein: error: nope.yaml: file not found" in bad.stderr


@pytest.mark.parametrize("kind, problem", [
    ("missing", "does not exist"),
    ("not_executable", "is not executable"),
    ("folder", "is not a file"),
])
def test_the_launcher_names_a_tool_it_cannot_run(tmp_path, monkeypatch, capsys, kind, problem):
    exe = tmp_path / "bin" / "skein"
    if kind == "not_executable":
        exe.parent.mkdir()
        exe.write_text("#!/bin/sh\necho should not run\n")
        exe.chmod(0o644)
    elif kind == "folder":
        exe.mkdir(parents=True)
    monkeypatch.setattr(_installation, "SKEIN_EXECUTABLE", str(exe))
    assert _launcher.main(["--version"]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"skein: internal error: the skein tool of this package, {exe}, {problem} ")
    assert "reinstall" in err and err.count("\n") == 1


def test_the_launcher_names_a_tool_that_is_not_a_program(tmp_path, monkeypatch, capsys):
    exe = tmp_path / "skein"
    exe.write_bytes(b"\x7fELF not really")
    exe.chmod(0o755)
    monkeypatch.setattr(_installation, "SKEIN_EXECUTABLE", str(exe))
    assert _launcher.main([]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"skein: internal error: cannot run the skein tool of this package, {exe}: ")


def build_wheel(tmp_path, build_dir, **env):
    """`python3 -m build --wheel --no-isolation` of the repository with SKEIN_WHEEL_BUILD_DIR."""
    e = {k: v for k, v in os.environ.items() if not k.startswith("SKEIN_")}
    e.update(SKEIN_WHEEL_BUILD_DIR=str(build_dir), **env)
    r = subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir",
                        str(tmp_path / "dist"), str(REPO)], cwd=REPO, env=e, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode != 0, r.stdout + r.stderr
    assert not list(tmp_path.glob("dist/*.whl"))
    out = r.stdout + r.stderr
    assert "Traceback" not in out, out
    return out


def test_setup_surfaces_the_cmake_error(tmp_path):
    # a compiler that does not exist: CMake's configure fails at once, and its error is repeated
    # in the failure's message (not a Python stack trace)
    out = build_wheel(tmp_path, tmp_path / "b", CC="/nonexistent/cc", CXX="/nonexistent/c++")
    assert "skein: configuring CMake failed (exit 1): " in out, out
    error = out[out.index("error: skein: configuring CMake failed"):]
    assert "Could not find compiler set in environment variable CC" in error, out


def test_setup_refuses_a_build_folder_of_another_source_tree(tmp_path):
    other = tmp_path / "b"
    other.mkdir()
    (other / "CMakeCache.txt").write_text("CMAKE_HOME_DIRECTORY:INTERNAL=/somewhere/else\n"
                                          "SKEIN_PYTHON_PACKAGE:INTERNAL=ON\n")
    out = build_wheel(tmp_path, other)
    assert (f"skein: {other / 'CMakeCache.txt'}: configured for the source tree /somewhere/else, "
            f"not {REPO}") in out, out


def test_setup_refuses_a_folder_that_is_neither_empty_nor_a_build(tmp_path):
    other = tmp_path / "b"
    other.mkdir()
    (other / "notes.txt").write_text("mine\n")
    out = build_wheel(tmp_path, other)
    assert f"skein: SKEIN_WHEEL_BUILD_DIR {other}: neither empty nor a configured CMake build folder" in out, out
    assert (other / "notes.txt").read_text() == "mine\n"


def test_skein_plot_runs_the_package_named_by_skein_python_package_dir(tmp_path):
    # the wheel's launcher sets SKEIN_PYTHON_PACKAGE_DIR to the installed package, so that the
    # bundled tool's `skein plot` never imports the build tree it was made from: a stand-in
    # package there is the one run
    run = tmp_path / "run"
    cli_run(run, "scenarios/case1.yaml")
    fake = tmp_path / "pkg" / "skein"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "plot.py").write_text("def main(argv, prog):\n    print('stand-in plot', prog, argv)\n"
                                  "    return 0\n")
    env = dict(os.environ, SKEIN_PYTHON_PACKAGE_DIR=str(tmp_path / "pkg"))
    r = subprocess.run([SKEIN, "plot", str(run)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"stand-in plot skein plot ['--', '{run}']"
