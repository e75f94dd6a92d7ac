"""Runs an identify command line through the Python module and compares the
report with the one the CLI just wrote: every number to 1e-12 (relative,
with an absolute floor of 1e-12), every other value equal.

scripts/check_docs.sh puts a shim named identify first on PATH that runs
the real executable and then this, so that every identify example of the
README and docs/ is also run through the module.

Usage: identify_through_module.py IDENTIFY_EXECUTABLE ARGS...
"""
import json
import math
import os
import re
import subprocess
import sys

import ident

TOLERANCE = 1e-12  # both sides run the same task: only the last bits may move


def cli_options(executable):
    """identify's options from its --help: name -> the type of its value
    ("" for a flag, "FLOAT..." for a comma-separated list)."""
    text = subprocess.run([executable, "--help"], check=True,
                          capture_output=True, text=True).stdout
    options = {}
    for line in text.splitlines():
        match = re.match(r"\s+(-\w,)?--([\w-]+)((\s+(TEXT|FLOAT|INT)\S*)"
                         r"(\s+(\.\.\.|x \d+))?)?", line)
        if match:
            options[match.group(2)] = (match.group(5) or "") + (
                "..." if match.group(6) else "")
    return options


def to_keywords(executable, args):
    """The positional logs and the keywords of a command line."""
    options = cli_options(executable)
    logs, keywords, model = [], {}, ""
    i = 0
    while i < len(args):
        word = args[i]
        if word == "-o":
            word = "--output"
        if not word.startswith("--"):
            logs.append(word)
            i += 1
            continue
        name, _, inline = word[2:].partition("=")
        kind = options[name]
        if not kind:
            value = True
        else:
            if inline:
                text = inline
            else:
                i += 1
                text = args[i]
            if kind.endswith("..."):
                value = [float(x) for x in text.split(",")]
            elif kind == "INT":
                value = int(text)
            elif kind == "FLOAT":
                value = float(text)
            else:
                value = text
        i += 1
        if name == "model":
            model = value
        elif name not in ("json",):
            keywords[name.replace("-", "_")] = value
    return model, logs, keywords


def compare(ours, theirs, where="report"):
    if isinstance(theirs, dict):
        assert isinstance(ours, dict) and set(ours) == set(theirs), (
            f"{where}: keys {sorted(set(ours) ^ set(theirs))} differ")
        for key in theirs:
            compare(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(theirs, list):
        assert isinstance(ours, list) and len(ours) == len(theirs), (
            f"{where}: lengths {len(ours)} and {len(theirs)}")
        for k, (a, b) in enumerate(zip(ours, theirs)):
            compare(a, b, f"{where}[{k}]")
    elif isinstance(theirs, float) or isinstance(ours, float):
        assert math.isclose(ours, theirs, rel_tol=TOLERANCE,
                            abs_tol=TOLERANCE), f"{where}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{where}: {ours!r} != {theirs!r}"


def main():
    executable, args = sys.argv[1], sys.argv[2:]
    model, logs, keywords = to_keywords(executable, args)
    output = keywords.pop("output", None)
    if output is None:
        stem = os.path.splitext(logs[0])[0]
        output = stem + "_identification"
    with open(os.path.join(output, "report.json")) as f:
        cli = json.load(f)
    ours = ident.identify(model, logs, **keywords)
    compare(ours, cli)


if __name__ == "__main__":
    main()
