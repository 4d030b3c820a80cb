"""Machine profiles: every built-in loads; broken ones fail with one line naming file and key."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner

from origamifab.cli import main
from origamifab.errors import UserError
from origamifab.fab.machine import OPERATIONS, builtin_dir, get_machine, list_machines, load_profile

BUILTINS = {"grbl-laser", "hpgl-cutter", "hp7475a", "graphtec-ce", "silhouette-cameo"}


def test_every_builtin_loads_with_all_operations():
    machines = {m.name: m for m in list_machines()}
    assert BUILTINS <= set(machines)
    for m in machines.values():
        assert set(m.operations) == set(OPERATIONS)
        assert m.resolution > 0 and m.bed.width > 0
        assert (m.serial is not None) == (m.connection == "serial")
        lo, hi = m.speed_range
        assert all(lo <= op.speed <= hi for op in m.operations.values())
    assert machines["grbl-laser"].laser.s_max == 1000
    assert machines["hpgl-cutter"].per_mm == 40
    assert abs(machines["hp7475a"].per_mm - 1021 / 25.4) < 1e-4
    assert machines["silhouette-cameo"].usb.vendor_id == 0x0B4D


def _broken(tmp_path: Path, edit) -> Path:
    text = (builtin_dir() / "hpgl-cutter.toml").read_text()
    path = tmp_path / "mine.toml"
    path.write_text(edit(text))
    return path


CASES = [
    # (edit, words the one-line message must contain)
    (lambda t: t.replace("speed = 100.0\nforce = 6", "sped = 100.0\nforce = 6", 1), ["sped", "did you mean 'speed'"]),
    (lambda t: t.replace("baud = 9600", 'baud = "fast"'), ["serial.baud", "expected an integer"]),
    (lambda t: t.replace("baud = 9600", "baud = 9601"), ["serial.baud", "9601", "one of"]),
    (lambda t: t.split("[operations.draw]")[0], ["operations.draw", "missing"]),
    (lambda t: t.replace("force = 20\npasses = 1\ntool = 1\ndash = [0, 0]", "force = 99\npasses = 1\ntool = 1\ndash = [0, 0]"),
     ["operations.cut.force", "99", "1..31"]),
    (lambda t: t.replace('x_axis = "right"', 'x_axis = "left"'), ["bed", "x_axis", "origin"]),
    (lambda t: t.replace("dash = [3.0, 1.0]", "dash = [3.0]"), ["operations.score-valley.dash", "[on, off]"]),
    (lambda t: t.replace('prepares = "mountain"  # a half-cut', '# prepares', 1), ["score-mountain.prepares", "missing"]),
    (lambda t: t.replace("[operations.perforate]", "[operations.perferate]"), ["perferate", "did you mean 'perforate'"]),
    (lambda t: t.replace("per_mm = 40", "per_mm = -40"), ["units.per_mm", "> 0"]),
    (lambda t: t + "\nwhat = 1\n", ["unknown key"]),
    (lambda t: t.replace("[bed]", "[bed"), ["not valid TOML"]),
]


@pytest.mark.parametrize("edit,words", CASES)
def test_broken_profile_gives_one_line_through_the_cli(tmp_path, edit, words):
    path = _broken(tmp_path, edit)
    with pytest.raises(UserError) as exc:
        load_profile(path)
    assert str(path) in str(exc.value)
    result = CliRunner().invoke(main, ["machines", "show", str(path)])
    assert result.exit_code == 2
    err = result.output.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("origamifab: error:"), result.output
    for w in words:
        assert w in err[0], (w, err[0])
    assert "Traceback" not in result.output


def test_broken_profile_through_export(tmp_path):
    path = _broken(tmp_path, lambda t: t.replace("baud = 9600", 'baud = "fast"'))
    fold = tmp_path / "x.fold"
    fold.write_text('{"vertices_coords": [[0,0],[1,0],[1,1]], "edges_vertices": [[0,1],[1,2],[2,0]], '
                    '"edges_assignment": ["B","B","B"]}')
    result = CliRunner().invoke(main, ["export", str(fold), "--machine", str(path), "-o", str(tmp_path / "o.hpgl")])
    assert result.exit_code == 2 and "serial.baud" in result.output
    assert not (tmp_path / "o.hpgl").exists()


def test_user_profiles_from_xdg_config_home(tmp_path, monkeypatch):
    folder = tmp_path / "origamifab" / "machines"
    folder.mkdir(parents=True)
    text = (builtin_dir() / "grbl-laser.toml").read_text().replace('name = "grbl-laser"', 'name = "my-laser"')
    (folder / "my-laser.toml").write_text(text)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert get_machine("my-laser").source.endswith("my-laser.toml")
    result = CliRunner().invoke(main, ["machines"])
    assert result.exit_code == 0 and "my-laser" in result.output and "grbl-laser" in result.output
    shown = CliRunner().invoke(main, ["machines", "show", "my-laser"])
    assert shown.exit_code == 0
    assert tomllib.loads("\n".join(shown.output.splitlines()[1:]))["name"] == "my-laser"


def test_unknown_machine_suggests_the_close_name():
    with pytest.raises(UserError, match="did you mean 'grbl-laser'"):
        get_machine("grbl-lazer")
