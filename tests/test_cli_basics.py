"""The command line's plumbing: version, help, error convention."""

from click.testing import CliRunner

from origamifab import __version__
from origamifab.cli import main


def test_version():
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert __version__ in result.output


def test_unknown_command_is_usage_error():
    result = CliRunner().invoke(main, ["no-such-command"])
    assert result.exit_code == 2
