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


def test_report_writes_the_default_folder_named_after_the_domain(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GBS_THEORY_CACHE", str(tmp_path / "cache"))
    assert main(["report", "--trials", "4", "--steps", "5", "--seed", "2", "--verdict-budget", "0"]) == 0
    out = capsys.readouterr().out
    assert "wrote chain/report.html and chain/report.md" in out
    assert "chain: |X| = 32, |A| = 2, |H| = 31, N = 32" in out
    for name in ("report.html", "report.md", "metadata.json"):
        assert (tmp_path / "chain" / name).is_file()
    meta = (tmp_path / "chain" / "metadata.json").read_text()
    assert '"command": "gbs-theory report --trials 4 --steps 5 --seed 2 --verdict-budget 0"' in meta
    assert (tmp_path / "cache").is_dir()
    assert "Not run: the verdict budget is 0 s" in (tmp_path / "chain" / "report.md").read_text()


@pytest.mark.parametrize("argv", [["report", "--trials", "0"], ["report", "--steps", "-3"], ["report", "--verdict-budget", "x"],
                                  ["report", "--domain", "nowhere"], ["figures", "--trials", "x"],
                                  ["figures", "--only", "5"]])
def test_report_and_figures_reject_bad_options(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "error" in capsys.readouterr().err


def test_figures_command_prints_the_main_numbers(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GBS_THEORY_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "figs"
    assert main(["figures", "--only", "10", "--trials", "2", "--steps", "3", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out / 'figures.html'}" in printed
    assert "Figure 10: Grid world" in printed and "axis 0 .. 180" in printed
    assert (out / "figures" / "fig10.png").is_file() and (out / "data" / "fig10.csv").is_file()
