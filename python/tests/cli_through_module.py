"""Runs a command line of identify, excite, simulate or robot through the
Python module and compares what the module gives with what the CLI just
wrote or printed: reports and JSON number by number to 1e-12 (relative,
with an absolute floor of 1e-12), CSV files byte for byte. For identify,
also that the options which only add outputs (a report folder, an
exported model, the consistent fit beside the linear one) leave the
linear estimate's values and std as they are, to 1e-12.

scripts/check_docs.sh puts shims named like the executables first on PATH:
each runs the real executable, keeps what it printed, and then calls this,
so that every CLI example of the README and docs/ also runs through the
module.

Usage: cli_through_module.py PROGRAM EXECUTABLE STDOUT_FILE ARGS...
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import ident

TOLERANCE = 1e-12  # both sides run the same task: only the last bits may move


def cli_options(executable):
    """An executable's options from its --help: name -> the type of its
    value ("" for a flag, "FLOAT..." for a comma-separated list)."""
    text = subprocess.run([executable, "--help"], check=True,
                          capture_output=True, text=True).stdout
    options = {}
    for line in text.splitlines():
        match = re.match(r"\s+(-\w,)?--([\w-]+)((\s+(TEXT|FLOAT|INT|UINT)\S*)"
                         r"(\s+(\.\.\.|x \d+))?)?", line)
        if match:
            options[match.group(2)] = (match.group(5) or "") + (
                "..." if match.group(6) else "")
    return options


# Options whose one value may hold several comma-separated numbers though
# --help shows one (CLI11's expected(1, 3)).
LISTS = {"time-gaps"}


def to_keywords(executable, args):
    """The positional words and the keywords of a command line."""
    options = cli_options(executable)
    positional, keywords = [], {}
    i = 0
    while i < len(args):
        word = args[i]
        if word == "-o":
            word = "--output"
        if not word.startswith("--"):
            positional.append(word)
            i += 1
            continue
        name, _, inline = word[2:].partition("=")
        kind = options[name]
        if not kind:
            value = True
        else:
            if not inline:
                i += 1
            text = inline or args[i]
            if kind.endswith("...") or name in LISTS:
                value = [float(x) for x in text.split(",")]
            elif kind in ("INT", "UINT"):
                value = int(text)
            elif kind == "FLOAT":
                value = float(text)
            else:
                value = text
        keywords[name.replace("-", "_")] = value
        i += 1
    return positional, keywords


def compare(ours, theirs, where):
    if isinstance(theirs, dict):
        assert isinstance(ours, dict) and set(ours) == set(theirs), (
            f"{where}: keys {sorted(set(ours) ^ set(theirs))} differ")
        for key in theirs:
            compare(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(theirs, list):
        assert isinstance(ours, list) and len(ours) == len(theirs), (
            f"{where}: lengths {len(ours)} and {len(theirs)}")
        for k, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            compare(a, b, f"{where}[{k}]")
    elif isinstance(theirs, float) or isinstance(ours, float):
        assert math.isclose(ours, theirs, rel_tol=TOLERANCE,
                            abs_tol=TOLERANCE), f"{where}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{where}: {ours!r} != {theirs!r}"


def same_bytes(a, b):
    with open(a, "rb") as x, open(b, "rb") as y:
        assert x.read() == y.read(), f"{b} differs from {a}"


def beside(path, suffix):
    """A path beside `path` for the module's own output (same folder, so
    that relative paths written into it are the same)."""
    stem, ext = os.path.splitext(path)
    return f"{stem}.module{suffix}{ext}"


def same_estimate(ours, theirs, where):
    """The linear estimate's base parameters: values and std to 1e-12."""
    compare([(p["value"], p["std"]) for p in ours["base_parameters"]],
            [(p["value"], p["std"]) for p in theirs["base_parameters"]],
            where)


# Options that only add outputs (or a fit beside the linear one): the linear
# estimate must not move with them.
def output_variants(keywords, folder):
    if (keywords.get("method", "wls") not in ("ols", "wls") or
            any(k in keywords for k in ("payload", "known_payload_mass",
                                        "friction", "export_model",
                                        "export_urdf", "export_mjcf",
                                        "physically_consistent"))):
        return []
    return [{"output": os.path.join(folder, "report")},
            {"export_model": os.path.join(folder, "exported.yaml")},
            {"physically_consistent": True}]


def identify(executable, printed, args):
    logs, keywords = to_keywords(executable, args)
    keywords.pop("json", None)
    model = keywords.pop("model", "")
    output = keywords.pop("output", None)
    if output is None:
        output = os.path.splitext(logs[0])[0] + "_identification"
    with open(os.path.join(output, "report.json")) as f:
        cli = json.load(f)
    report = ident.identify(model, logs, **keywords)
    compare(report, cli, "report")
    with tempfile.TemporaryDirectory() as folder:
        for variant in output_variants(keywords, folder):
            same_estimate(ident.identify(model, logs, **keywords, **variant),
                          report, f"with {sorted(variant)}")


def excite(executable, printed, args):
    (model,), keywords = to_keywords(executable, args)
    if "evaluate" in keywords:
        compare(ident.excite(model, **keywords), json.loads(printed), "quality")
        return
    output = keywords.pop("output")
    ours = beside(output, "")
    try:
        ident.excite(model, output=ours, **keywords)
        same_bytes(output, ours)
        for ext in [".json"] + ([".html"] if keywords.get("html") else []):
            same_bytes(os.path.splitext(output)[0] + ext,
                       os.path.splitext(ours)[0] + ext)
    finally:
        for ext in (".csv", ".json", ".html"):
            path = os.path.splitext(ours)[0] + ext
            if os.path.exists(path):
                os.remove(path)


def simulate(executable, printed, args):
    (model, trajectory), keywords = to_keywords(executable, args)
    output = keywords.pop("output")
    ours = beside(output, "")
    try:
        ident.simulate(model, trajectory, output=ours, **keywords)
        same_bytes(output, ours)
        with open(os.path.splitext(output)[0] + ".json") as a, \
                open(os.path.splitext(ours)[0] + ".json") as b:
            compare(json.load(b), json.load(a), "sidecar")
    finally:
        for ext in (".csv", ".json"):
            path = os.path.splitext(ours)[0] + ext
            if os.path.exists(path):
                os.remove(path)


def robot(executable, printed, args):
    (model,), keywords = to_keywords(executable, args)
    if not keywords.pop("json", False):
        printed = subprocess.run([executable] + args + ["--json"], check=True,
                                 capture_output=True, text=True).stdout
    compare(ident.inspect(model, **keywords), json.loads(printed), "robot")


def main():
    program, executable, stdout_file, args = (sys.argv[1], sys.argv[2],
                                              sys.argv[3], sys.argv[4:])
    with open(stdout_file) as f:
        printed = f.read()
    {"identify": identify, "excite": excite, "simulate": simulate,
     "robot": robot}[program](executable, printed, args)


if __name__ == "__main__":
    main()
