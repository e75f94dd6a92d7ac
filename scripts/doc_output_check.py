#!/usr/bin/env python3
"""Whether a docs block's printed output is what its commands print.

Usage: doc_output_check.py EXPECTED ACTUAL

EXPECTED holds the lines of a docs ```output block. Each must appear in
some line of ACTUAL (the block's stdout and stderr): its text word for word
(a run of spaces as any run), `...` for any text, and each of its numbers
within half a unit of the last digit the docs print (10.9 accepts 10.85 to
10.95, 52 only 52).
Prints one line per line not found; exits 1 if any.
"""
import re
import sys

NUMBER = r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?"


def half_unit(text):
    """Half a unit of the last digit a number is printed with."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def pieces(line):
    """The line as text, space, any-text and number pieces."""
    out = []
    for piece in re.split(f"({NUMBER}|\\.\\.\\.|\\s+)", line.strip()):
        if not piece:
            continue
        if piece == "...":
            out.append(("any", None))
        elif piece.isspace():
            out.append(("space", None))
        elif re.fullmatch(NUMBER, piece):
            out.append(("number", piece))
        else:
            out.append(("text", piece))
    return out


NUMBER_AT = re.compile(f"(?<![\\d.])({NUMBER})(?![\\d])")


def match_from(want, line, at):
    """Whether the pieces match the line from `at` on (backtracking)."""
    if not want:
        return True
    kind, value = want[0]
    rest = want[1:]
    if kind == "text":
        return line.startswith(value, at) and match_from(rest, line,
                                                         at + len(value))
    if kind == "space":
        end = at
        while end < len(line) and line[end].isspace():
            end += 1
        return end > at and match_from(rest, line, end)
    if kind == "any":
        return any(match_from(rest, line, i) for i in range(at, len(line) + 1))
    m = NUMBER_AT.match(line, at)
    return (m is not None and
            abs(float(m.group(1)) - float(value)) <=
            half_unit(value) * (1 + 1e-12) and
            match_from(rest, line, m.end()))


def found(expected_line, actual_lines):
    want = pieces(expected_line)
    return any(match_from(want, line, start)
               for line in actual_lines for start in range(len(line)))


def main():
    expected_path, actual_path = sys.argv[1:3]
    with open(expected_path, encoding="utf-8") as f:
        expected = [l.rstrip("\n") for l in f if l.strip()]
    with open(actual_path, encoding="utf-8", errors="replace") as f:
        actual = [l.rstrip("\n") for l in f]
    missing = [l for l in expected if not found(l, actual)]
    for line in missing:
        print(f"not printed: {line}")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
