"""Bad input fails cleanly: an error message, a non-zero exit, no hung rank."""
import pytest

from conftest import DECKS, HYBRID, run


@pytest.mark.parametrize("np", [1, 2])
def test_unknown_fix_style(workdir, np):
    deck = workdir / "in.unknown"
    deck.write_text((DECKS / "pour_box.in").read_text().replace(
        "fix integr all nve/sphere", "fix integr all nve/sphere\nfix x all no/such/style 1"))
    res = run(HYBRID, ["-in", str(deck), "-log", "none"], np, workdir, timeout=120)
    assert res.returncode != 0
    assert "Invalid fix style" in res.stdout + res.stderr


@pytest.mark.parametrize("np", [1, 2])
def test_unknown_command_line_flag(workdir, np):
    res = run(HYBRID, ["-no-such-flag", "-in", str(DECKS / "pour_box.in")], np, workdir, timeout=120)
    assert res.returncode != 0
    assert "Invalid command-line argument" in res.stdout + res.stderr


def test_missing_input_file(workdir):
    res = run(HYBRID, ["-in", str(workdir / "does_not_exist.in")], 2, workdir, timeout=120)
    assert res.returncode != 0
    assert "Cannot open input script" in res.stdout + res.stderr
