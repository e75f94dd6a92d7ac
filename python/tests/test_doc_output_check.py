"""The docs' ```output check (scripts/doc_output_check.py): a figure off
by more than half a unit of its last printed digit, or changed text, fails."""
import os
import subprocess
import sys

import pytest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts",
                      "doc_output_check.py")

PRINTED = """\
identify: puma560, 1001 samples, wls: 52 base parameters of 78, condition number 10.9, relative error 0.02126
residual RMS per joint [N m]: 0.5103 0.5002 0.5056 0.4905 0.4777 0.4959
exit 1
"""


def check(tmp_path, expected):
    (tmp_path / "expected").write_text(expected)
    (tmp_path / "actual").write_text(PRINTED)
    return subprocess.run(
        [sys.executable, SCRIPT, tmp_path / "expected", tmp_path / "actual"],
        capture_output=True, text=True)


@pytest.mark.parametrize("expected", [
    "condition number 10.9, relative error 0.0213",
    "condition number 10.9, relative error 0.02126",
    "wls: 52 base parameters of 78",
    "identify: puma560, ... 52 base parameters",
    "residual RMS per joint [N m]: 0.510 0.500 ... 0.496",
    "residual RMS per joint [N m]: 0.51 0.5 0.51 0.49 0.48 0.50",
    "exit 1",
])
def test_figures_within_their_printed_precision_pass(tmp_path, expected):
    run = check(tmp_path, expected + "\n")
    assert run.returncode == 0, run.stdout


@pytest.mark.parametrize("expected", [
    "condition number 10.8",        # 0.1 off at one decimal
    "relative error 0.0212,",       # 0.00006 off at four decimals
    "52 base parameters of 77",     # an integer is exact
    "51 base parameters",
    "condition number 1",           # a number is matched whole
    "residual RMS per joint [N m]: 0.510 0.500 ... 0.497",
    "condition numbers 10.9",       # text word for word
    "exit 2",
])
def test_a_wrong_figure_or_word_fails_naming_the_line(tmp_path, expected):
    run = check(tmp_path, "exit 1\n" + expected + "\n")
    assert run.returncode == 1
    assert run.stdout == f"not printed: {expected}\n"
