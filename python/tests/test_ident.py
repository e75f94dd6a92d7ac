"""The Python module against the C++ toolkit: the same numbers, the same
report as `identify --json`, the same one-line errors."""
import json
import re
import os
import subprocess
import tempfile

import numpy as np
import pytest

import ident

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATASETS = os.path.join(ROOT, "datasets")
BUILD = os.environ.get("IDENT_BUILD_DIR", os.path.join(ROOT, "build"))


def dataset(*parts):
    return os.path.join(DATASETS, *parts)


@pytest.fixture(scope="module")
def puma():
    return ident.load_model(dataset("puma560", "model.yaml"))


def random_states(model, count, seed):
    rng = np.random.default_rng(seed)
    n = model.num_joints
    return (rng.uniform(-1, 1, (count, n)), rng.uniform(-1, 1, (count, n)),
            rng.uniform(-1, 1, (count, n)))


def test_regressor_times_parameters_is_the_inverse_dynamics(puma):
    q, qd, qdd = random_states(puma, 50, 1)
    W = puma.regressor(q, qd, qdd)
    assert W.shape == (50 * puma.num_joints, puma.num_parameters)
    tau = puma.inverse_dynamics(q, qd, qdd)
    assert tau.shape == (50, puma.num_joints)
    np.testing.assert_allclose(W @ puma.parameters, tau.reshape(-1),
                               rtol=0, atol=1e-10 * np.abs(tau).max())


def test_one_state_is_a_row_of_many(puma):
    q, qd, qdd = random_states(puma, 3, 2)
    W = puma.regressor(q, qd, qdd)
    n = puma.num_joints
    np.testing.assert_array_equal(puma.regressor(q[1], qd[1], qdd[1]),
                                  W[n:2 * n])
    np.testing.assert_array_equal(puma.inverse_dynamics(q[2], qd[2], qdd[2]),
                                  puma.inverse_dynamics(q, qd, qdd)[2])


def test_forward_dynamics_inverts_inverse_dynamics(puma):
    q, qd, qdd = random_states(puma, 20, 3)
    tau = puma.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(puma.forward_dynamics(q, qd, tau), qdd,
                               rtol=0, atol=1e-8)


def test_base_parameters_match_the_cli(puma):
    base = puma.base_parameters()
    out = subprocess.run(
        [os.path.join(BUILD, "ident", "robot"), dataset("puma560", "model.yaml"),
         "--base", "--json"], check=True, capture_output=True, text=True).stdout
    cli = json.loads(out)
    assert base["rank"] == 52 == cli["rank"]
    assert base["combinations"] == [p["expression"] for p in cli["base_parameters"]]
    assert base["num_standard_parameters"] == 78
    assert len(base["combinations"]) == base["rank"]
    assert base["K"].shape == (52, 78)


def test_identify_gives_the_report_of_the_cli(puma):
    log = dataset("puma560", "log.csv")
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([os.path.join(BUILD, "ident", "identify"), log, "-o", out],
                       check=True, capture_output=True)
        with open(os.path.join(out, "report.json")) as f:
            cli = json.load(f)
    report = ident.identify(puma, log)
    assert set(report) == set(cli)
    assert report["rank"] == cli["rank"]
    for ours, theirs in zip(report["base_parameters"], cli["base_parameters"], strict=True):
        assert ours["name"] == theirs["name"]
        assert ours["value"] == pytest.approx(theirs["value"], rel=1e-9, abs=1e-12)
        assert ours["std"] == pytest.approx(theirs["std"], rel=1e-9, abs=1e-12)
    assert report["relative_error"] == pytest.approx(cli["relative_error"], rel=1e-9)


def test_identify_from_arrays_equals_identify_from_the_file(puma):
    log = dataset("puma560", "log.csv")
    data = np.loadtxt(log, delimiter=",", skiprows=1)
    n = puma.num_joints
    arrays = {"t": data[:, 0], "q": data[:, 1:1 + n],
              "qd": data[:, 1 + n:1 + 2 * n], "qdd": data[:, 1 + 2 * n:1 + 3 * n],
              "tau": data[:, 1 + 3 * n:1 + 4 * n]}
    from_file = ident.identify(puma, log)
    from_arrays = ident.identify(puma, arrays)
    for a, b in zip(from_file["base_parameters"], from_arrays["base_parameters"], strict=True):
        assert a["value"] == pytest.approx(b["value"], rel=1e-9, abs=1e-12)


def test_bad_inputs_raise_the_one_line_errors():
    with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
        f.write("name: broken\ndh: standard\njoints: 3\n")
        f.flush()
        with pytest.raises(ident.InputError) as error:
            ident.load_model(f.name)
    assert f.name in str(error.value)
    assert "\n" not in str(error.value)
    model = ident.load_model(dataset("uarm2", "model.yaml"))
    with pytest.raises(ident.InputError, match="expected 3 joints, got 2"):
        model.regressor(np.zeros(2), np.zeros(2), np.zeros(2))


def test_identify_options_act_as_on_the_cli(puma):
    log = dataset("puma560", "log.csv")
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([os.path.join(BUILD, "ident", "identify"), log, "-o", out,
                        "--method", "ols", "--cutoff", "5", "--derive",
                        "--decimate", "2"], check=True, capture_output=True)
        with open(os.path.join(out, "report.json")) as f:
            cli = json.load(f)
    report = ident.identify(puma, log, method="ols", cutoff=5, derive=True,
                            decimate=2)
    assert report["samples"] == cli["samples"]
    for ours, theirs in zip(report["base_parameters"], cli["base_parameters"], strict=True):
        assert ours["value"] == pytest.approx(theirs["value"], rel=1e-9, abs=1e-12)
    with pytest.raises(ident.InputError, match="expected ols, wls"):
        ident.identify(puma, log, method="lasso")


def test_regressor_into_a_preallocated_array(puma):
    q, qd, qdd = random_states(puma, 40, 4)
    out = np.full((40 * puma.num_joints, puma.num_parameters), np.nan, order="F")
    assert puma.regressor(q, qd, qdd, out=out) is out
    np.testing.assert_array_equal(out, puma.regressor(q, qd, qdd))
    with pytest.raises(ident.InputError, match="Fortran-ordered float64"):
        puma.regressor(q, qd, qdd, out=np.empty(out.shape))  # C order


def test_excitation_design_and_evaluation_match_the_cli():
    model_path = dataset("uarm2", "model.yaml")
    model = ident.load_model(model_path)
    design = ident.design_excitation(model, random=True, seed=3, period=5,
                                     rate=100)
    with tempfile.TemporaryDirectory() as out:
        csv = os.path.join(out, "traj.csv")
        subprocess.run([os.path.join(BUILD, "ident", "excite"), model_path,
                        "--random", "--seed", "3", "-o", csv],
                       check=True, capture_output=True)
        with open(os.path.join(out, "traj.json")) as f:
            cli = json.load(f)
        data = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(np.array(design["a"]), np.array(cli["a"]), rtol=1e-12)
    assert design["quality"]["condition_number"] == pytest.approx(
        cli["quality"]["condition_number"], rel=1e-9)
    np.testing.assert_allclose(design["q"], data[:, 1:4], rtol=0, atol=1e-12)
    quality = ident.evaluate_trajectory(model, design["q"], design["qd"],
                                        design["qdd"])
    assert quality["condition_number"] == pytest.approx(
        cli["quality"]["condition_number"], rel=1e-9)
    still = np.zeros_like(design["q"])
    with pytest.raises(ident.InputError, match="does not excite the robot"):
        ident.evaluate_trajectory(model, still, still, still)
    with pytest.raises(ident.InputError, match="Nyquist"):
        ident.design_excitation(model, random=True, harmonics=400, rate=100)


def test_identify_reads_a_log_format(puma):
    # The franka preset's spellings (q, dq, tau_J) on the shipped log.
    log = dataset("puma560", "log.csv")
    with open(log) as f:
        header, rest = f.readline(), f.read()
    n = puma.num_joints
    names = (["time"] + [f"q{i}" for i in range(1, n + 1)]
             + [f"dq{i}" for i in range(1, n + 1)]
             + [f"ddq{i}" for i in range(1, n + 1)]
             + [f"tau_J{i}" for i in range(1, n + 1)])
    with tempfile.TemporaryDirectory() as out:
        renamed = os.path.join(out, "franka.csv")
        with open(renamed, "w") as f:
            f.write(",".join(names) + "\n" + rest)
        fmt = os.path.join(out, "format.yaml")
        with open(fmt, "w") as f:
            f.write("time: time\nposition: q{i}\nvelocity: dq{i}\n"
                    "acceleration: ddq{i}\ntorque: tau_J{i}\n")
        ours = ident.identify(puma, renamed, log_format=fmt)
    plain = ident.identify(puma, log)
    for a, b in zip(ours["base_parameters"], plain["base_parameters"], strict=True):
        assert a["value"] == pytest.approx(b["value"], rel=1e-12, abs=1e-12)


def test_identify_keywords_are_the_cli_options():
    # The module's keywords are identify's options, none missing, none
    # added: what the CLI takes, the module takes under the same name.
    from cli_through_module import cli_options
    options = cli_options(os.path.join(BUILD, "ident", "identify"))
    cli = {name.replace("-", "_") for name in options} - {"help", "json", "model"}
    assert set(ident.identify_keywords()) == cli


def test_identify_refuses_what_the_cli_refuses(puma):
    log = dataset("puma560", "log.csv")
    with pytest.raises(ident.InputError, match="--order: has no effect"):
        ident.identify(puma, log, order=2)
    with pytest.raises(ident.InputError, match="cutoff: expected a number >= 0"):
        ident.identify(puma, log, cutoff=-1)
    with pytest.raises(ident.InputError, match="expected --reference"):
        ident.identify(puma, log, method="iv")
    with pytest.raises(ident.InputError, match="unknown one"):
        ident.identify(puma, log, cut_off=5)


def test_identify_writes_the_report_folder_when_asked(puma):
    log = dataset("puma560", "log.csv")
    with tempfile.TemporaryDirectory() as out:
        report = ident.identify(puma, log, output=os.path.join(out, "r"))
        with open(os.path.join(out, "r", "report.json")) as f:
            assert json.load(f) == report
        assert os.path.exists(os.path.join(out, "r", "report.html"))


def test_write_report_writes_the_page_of_the_report_folder(puma):
    log = dataset("puma560", "log.csv")
    with tempfile.TemporaryDirectory() as out:
        report = ident.identify(puma, log, output=os.path.join(out, "r"))
        page = os.path.join(out, "page.html")
        ident.write_report(report, page)
        with open(page) as mine, open(os.path.join(out, "r", "report.html")) as cli:
            assert mine.read() == cli.read()
        with pytest.raises(ident.InputError, match="expected a report as identify returns it"):
            ident.write_report({"samples": 3}, page)
        with pytest.raises(ident.InputError, match="the page cannot be made of"):
            ident.write_report({"model": "x"}, page)


def test_excite_keywords_are_the_cli_options():
    from cli_through_module import cli_options
    options = cli_options(os.path.join(BUILD, "ident", "excite"))
    cli = {name.replace("-", "_") for name in options} - {"help"}
    assert set(ident.excite_keywords()) == cli


def test_excite_with_constraints_writes_what_the_cli_writes():
    # A floor, a box and the torque limits: the module writes the CLI's
    # files, byte for byte, from the same keywords.
    model = dataset("uarm2", "model.yaml")
    args = ["--random", "--seed", "4", "--period", "4", "--floor", "-0.1",
            "--box", "-1,-1,-0.2,1,1,1", "--home", "0.1,0.2,0.3"]
    with tempfile.TemporaryDirectory() as out:
        cli_csv, py_csv = os.path.join(out, "cli.csv"), os.path.join(out, "py.csv")
        subprocess.run([os.path.join(BUILD, "ident", "excite"), model, "-o",
                        cli_csv] + args, check=True, capture_output=True)
        result = ident.excite(model, output=py_csv, random=True, seed=4,
                              period=4, floor=-0.1,
                              box=[-1, -1, -0.2, 1, 1, 1], home=[0.1, 0.2, 0.3])
        for ext in (".csv", ".json"):
            with open(cli_csv[:-4] + ext) as a, open(py_csv[:-4] + ext) as b:
                assert a.read() == b.read()
        evaluated = ident.excite(model, evaluate=cli_csv)
    assert "floor" in result["margins_dense_grid"]
    assert evaluated["samples"] == result["q"].shape[0]
    with pytest.raises(ident.InputError, match="box: expected"):
        ident.excite(model, random=True, box=[1, 2])


def test_simulate_keywords_are_the_cli_options():
    from cli_through_module import cli_options
    options = cli_options(os.path.join(BUILD, "ident", "simulate"))
    cli = {name.replace("-", "_") for name in options} - {"help"}
    assert set(ident.simulate_keywords()) == cli


def test_simulate_writes_what_the_cli_writes():
    model = dataset("puma560", "model.yaml")
    trajectory = dataset("puma560", "trajectory.csv")
    with tempfile.TemporaryDirectory() as out:
        cli_log, py_log = os.path.join(out, "cli.csv"), os.path.join(out, "py.csv")
        subprocess.run([os.path.join(BUILD, "ident", "simulate"), model,
                        trajectory, "-o", cli_log, "--tau-noise", "0.05",
                        "--time-jitter", "0.0001", "--time-gaps", "0.01,1,4",
                        "--seed", "3"], check=True, capture_output=True)
        log = ident.simulate(model, trajectory, output=py_log, tau_noise=[0.05],
                             time_jitter=1e-4, time_gaps=[0.01, 1, 4], seed=3)
        with open(cli_log) as a, open(py_log) as b:
            assert a.read() == b.read()
        data = np.loadtxt(cli_log, delimiter=",", skiprows=1)
    np.testing.assert_allclose(log["tau"], data[:, -6:], rtol=1e-9, atol=1e-9)
    assert log["sidecar"]["seed"] == 3
    with pytest.raises(ident.InputError, match="time-gaps: expected FRACTION"):
        ident.simulate(model, trajectory, time_gaps=[0.1, 2])


def test_inspect_keywords_are_the_cli_options():
    from cli_through_module import cli_options
    options = cli_options(os.path.join(BUILD, "ident", "robot"))
    cli = {name.replace("-", "_") for name in options} - {"help", "json"}
    assert set(ident.inspect_keywords()) == cli


def test_inspect_prints_what_robot_prints():
    model = dataset("uarm2", "model.yaml")
    for args, keywords in [
            (["--q", "0.3,0.5,-0.4", "--qd", "0.2,-0.1,0.3"],
             {"q": [0.3, 0.5, -0.4], "qd": [0.2, -0.1, 0.3]}),
            (["--base", "--seed", "5"], {"base": True, "seed": 5})]:
        cli = json.loads(subprocess.run(
            [os.path.join(BUILD, "ident", "robot"), model, "--json"] + args,
            check=True, capture_output=True, text=True).stdout)
        assert ident.inspect(model, **keywords) == cli


@pytest.mark.parametrize("program,call", [
    ("identify", lambda **kw: ident.identify(dataset("puma560", "model.yaml"),
                                             dataset("puma560", "log.csv"), **kw)),
    ("simulate", lambda **kw: ident.simulate(dataset("puma560", "model.yaml"),
                                             dataset("puma560", "trajectory.csv"),
                                             **kw)),
])
def test_keywords_check_values_as_the_cli_does(program, call):
    # Every option whose --help says NUMBER>=0 or NUMBER>0 is refused by
    # the module below that bound, naming the keyword, as the CLI refuses it.
    text = subprocess.run([os.path.join(BUILD, "ident", program), "--help"],
                          check=True, capture_output=True, text=True).stdout
    bounded = re.findall(r"--([\w-]+) (?:FLOAT|INT):NUMBER(>=?)0", text)
    assert bounded
    for name, bound in bounded:
        keyword = name.replace("-", "_")
        value = -1 if bound == ">=" else 0
        with pytest.raises(ident.InputError, match=f"^{keyword}: expected a number"):
            call(**{keyword: value})


def test_simulate_without_output_returns_the_log_and_writes_nothing(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = ident.simulate(dataset("uarm2", "model.yaml"),
                         dataset("uarm2", "trajectory.csv"), tau_noise=0.01)
    assert log["q"].shape == (len(log["t"]), 3)
    assert log["tau"].shape == (len(log["t"]), 3)
    # Paths in the sidecar are relative to the current folder.
    assert os.path.normpath(os.path.join(tmp_path, log["sidecar"]["model"])) == \
        os.path.normpath(dataset("uarm2", "model.yaml"))
    assert os.listdir(tmp_path) == []


def test_a_regressor_too_large_for_memory_is_refused_before_any_copy(puma):
    # 1e8 states: 389 GB with the matrix; a view, so nothing is allocated
    # here, and the call must not allocate either.
    states = np.broadcast_to(np.zeros(6), (10**8, 6))
    with pytest.raises(ident.InputError, match="expected arrays that fit in memory"):
        puma.regressor(states, states, states)


def test_a_tree_loads_with_its_joints_and_its_regressor_is_exact():
    # The URDF tree of datasets/two_arms: all eight moving joints, or those
    # a pattern picks (the others held), as the CLIs' --joints.
    tree = ident.load_model(dataset("two_arms", "model.yaml"))
    assert tree.num_joints == 8
    q, qd, qdd = random_states(tree, 20, 3)
    W = tree.regressor(q, qd, qdd)
    assert np.allclose(W @ tree.parameters,
                       tree.inverse_dynamics(q, qd, qdd).ravel(),
                       rtol=1e-12, atol=1e-12)
    left = ident.load_model(dataset("two_arms", "arm.urdf"), joints="left_*")
    assert left.num_joints == 4
    with pytest.raises(ValueError, match="--joints 'lft_\\*': expected a name"):
        ident.load_model(dataset("two_arms", "arm.urdf"), joints="lft_*")
