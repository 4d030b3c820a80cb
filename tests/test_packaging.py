"""The installed package works from another folder: console script, bundled profiles, examples.

In CI the package is installed (not editable) into the venv, so the console script found beside
the interpreter runs the installed copy, with the current directory outside the checkout.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def console_script() -> str:
    script = Path(sys.executable).with_name("origamifab")
    if script.exists():
        return str(script)
    found = shutil.which("origamifab")
    if not found:
        pytest.skip("the origamifab console script is not installed in this environment")
    return found


def run(tmp_path, *args):
    return subprocess.run([console_script(), *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)


def test_version_from_another_folder(tmp_path):
    from origamifab import __version__

    result = run(tmp_path, "--version")
    assert result.returncode == 0, result.stderr
    assert __version__ in result.stdout


def test_builtin_profiles_ship_with_the_package(tmp_path):
    result = run(tmp_path, "machines")
    assert result.returncode == 0, result.stderr
    for name in ("grbl-laser", "hpgl-cutter", "hp7475a", "graphtec-ce", "silhouette-cameo"):
        assert name in result.stdout


def test_info_on_an_example_from_another_folder(tmp_path):
    result = run(tmp_path, "info", str(EXAMPLES / "bunny.obj"), "--json")
    assert result.returncode == 0, result.stderr
    assert '"faces": 374' in result.stdout


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "empty.obj").write_text("# nothing\n")
    result = run(tmp_path, "info", "empty.obj")
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr


def test_readme_main_job_runs(tmp_path):
    """The README's first quick-start command (after its install step) runs to the end."""
    import shlex

    readme = (EXAMPLES.parent / "README.md").read_text()
    line = next(l for l in readme.splitlines() if "origamifab cut" in l and l.startswith("python3"))
    args = shlex.split(line.split(".venv/bin/origamifab", 1)[1])
    (tmp_path / "examples").mkdir()
    shutil.copy(EXAMPLES / "bunny.obj", tmp_path / "examples" / "bunny.obj")
    result = run(tmp_path, *args)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "job done" in result.stdout
    assert (tmp_path / "bunny.preview.png").stat().st_size > 10_000
