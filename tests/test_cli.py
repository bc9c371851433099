"""The gbs-theory command line."""

import subprocess
import sys

import pytest

from gbs_theory.cli import main


def test_describe_prints_the_space_summary(capsys):
    assert main(["describe", "--domain", "chain", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "|H| = 31" in out and "N = 32" in out and "Assumption 1  holds" in out


def test_unknown_domain_is_rejected():
    with pytest.raises(SystemExit) as exc:
        main(["describe", "--domain", "nowhere"])
    assert exc.value.code == 2


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "gbs_theory.cli", "describe"], capture_output=True, text=True,
                         check=True).stdout
    assert "domain        chain" in out
