"""A newcomer's first hour (issue 27): no mistake takes the machine, messages that point at the mistake, Ctrl-C,
summaries and plots that say what they show, the kernel cache, and one meaning per flag."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

import fleet
import fleet.api
from fleet.cli import app
from tests.conftest import ROOT, SCENARIOS

runner = CliRunner()
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _one_line(r, status: int = 2) -> str:
    assert r.exit_code == status, r.output
    out = r.output.strip()
    assert "Traceback" not in out and len(out.splitlines()) == 1, out
    return out


def _fleet(*args: str, timeout: float = 600, env: dict | None = None, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fleet", *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT, env=env or ENV, **kw)  # fmt: skip


# ---------------------------------------------------------------- 1. no mistake takes the machine


@pytest.mark.parametrize("name", ["thesis/basic_kinematic", "fleet/row_of_8_staggered"])
def test_a_count_mistake_is_refused_in_one_line_before_anything_runs(name, tmp_path):
    """100,000 gliders: on one point with collisions on (the study's file), or a row released a minute apart
    (160 days of drops): one line, status 2, at once (the kernel never starts: nothing is compiled)."""
    cache = tmp_path / "cache"
    env = {**ENV, "NUMBA_CACHE_DIR": str(cache)}
    start = time.monotonic()
    r = _fleet("run", name, "--trials", "2", "--set", "fleet.glider.count=100000", "-o", str(tmp_path / "o"),
               env=env, timeout=120)  # fmt: skip
    took = time.monotonic() - start
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    if name.startswith("thesis"):  # the fix is named
        assert all(k in lines[0] for k in ("deployment.drop_interval_s", "deployment.targets", "collisions.enabled"))
    else:
        assert "--yes" in lines[0] and "would take about" in lines[0]
    assert not (tmp_path / "o").exists()
    assert not any(cache.rglob("*.nbi")), "refused before compiling"
    assert took < 120  # a hang guard; the note measures the time (within 10 s)


def test_bodies_released_together_warn_when_the_run_stays_small(tmp_path):
    r = runner.invoke(app, ["run", "-n", "2", "-q", "--set", "fleet.glider.count=3", "--set", "ocean.depth_m=100",
                            "-o", str(tmp_path)])  # fmt: skip
    assert r.exit_code == 0, r.output
    warning = [ln for ln in r.stderr.splitlines() if ln.startswith("warning:")]
    assert len(warning) == 1 and "3 bodies of fleet.glider" in warning[0] and "collisions.enabled" in warning[0]
    assert (tmp_path / "summary.json").exists()


def test_a_long_run_is_refused_without_yes_when_not_interactive(tmp_path, monkeypatch):
    import fleet.engine.budget as budget

    monkeypatch.setattr(budget, "LONG_S", 1e-6)  # every run is "long"
    ran = []
    monkeypatch.setattr(fleet.api, "simulate", lambda *a, **k: ran.append(1))
    line = _one_line(runner.invoke(app, ["run", "-n", "5", "-o", str(tmp_path / "o")]))
    assert line.startswith("--yes: yes: the run would take about") and "add --yes" in line
    assert not ran and not (tmp_path / "o").exists()
    monkeypatch.undo()
    monkeypatch.setattr(budget, "LONG_S", 1e-6)
    r = runner.invoke(app, ["run", "-n", "5", "-q", "--yes", "--set", "ocean.depth_m=100", "-o", str(tmp_path / "y")])
    assert r.exit_code == 0, r.output


def test_memory_refusal_says_what_fits(tmp_path):
    line = _one_line(runner.invoke(app, ["run", "-q", "-n", "1000000000000", "-o", str(tmp_path)]))
    assert line.startswith("--trials: trials:") and "GiB" in line and "use --trials" in line
    fit = int(re.search(r"use --trials ([\d,]+)", line)[1].replace(",", ""))
    from fleet.engine.budget import MEMORY_SHARE, available_bytes, estimate

    sc = fleet.load_scenario(fleet.api.default_scenario_path())
    assert estimate(sc, fit, check_cache=False).bytes <= MEMORY_SHARE * available_bytes() * 1.01


#: a small launcher: a child's ru_maxrss counts the pages it was forked with, so the fleet command is started
#: from a fresh interpreter (a few MiB), not from the test process (hundreds of MiB once torch is imported)
_LAUNCH = ("import os, subprocess, sys; p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL); "
           "_, status, usage = os.wait4(p.pid, 0); print(usage.ru_maxrss, os.waitstatus_to_exitcode(status))")


def _peak_rss_bytes(args: list[str], env: dict) -> tuple[int, str]:
    """A fleet command's peak resident memory (its children's included, as the kernel counts them)."""
    proc = subprocess.run([sys.executable, "-c", _LAUNCH, sys.executable, "-m", "fleet", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, check=True)  # fmt: skip
    maxrss_kb, code = (int(x) for x in proc.stdout.split())
    assert code == 0, proc.stderr
    return maxrss_kb * 1024, proc.stderr


@pytest.mark.parametrize("args", [
    ["thesis/basic_kinematic", "--trials", "20000"],
    ["fleet/row_drop_5s", "--trials", "50"],
    ["fleet/row_of_8_staggered", "--trials", "20", "--plots"],
])  # fmt: skip
def test_memory_stays_under_the_estimate(args, tmp_path):
    from fleet.engine.budget import estimate
    from fleet.scenario import load_scenario

    sc = load_scenario(fleet.api.resolve_scenario_path(args[0]))
    n = int(args[2])
    logged = 5 if "--plots" in args else 0
    said = estimate(sc, n, logged=logged, plots="--plots" in args, check_cache=False).bytes
    peak, _ = _peak_rss_bytes(["run", *args, "-q", "-o", str(tmp_path / "o")], ENV)
    assert peak < said, (peak / 2**20, said / 2**20)


def test_a_first_run_compiling_its_kernel_stays_inside_the_guard(tmp_path):
    """From empty caches, compiling (LLVM) adds to the process's peak: the estimate counts it, so the guard lets
    a small shipped run with collisions and the channel finish (it stopped such first runs at 0.39 GiB)."""
    from fleet.engine.budget import COMPILE_B, HELPER_B, estimate
    from fleet.engine.precompile import will_help
    from fleet.scenario import load_scenario

    env = {**ENV, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    sc = load_scenario(fleet.api.resolve_scenario_path("fleet/row_of_8_staggered"))
    said = estimate(sc, 2, cached=False)
    # and a compile helper's process beside it where one runs (fleet.engine.precompile), which the guard counts
    assert said.parts_b["compile"] == COMPILE_B + (HELPER_B if will_help(sc) else 0)
    peak, err = _peak_rss_bytes(["run", "fleet/row_of_8_staggered", "-n", "2", "-o", str(tmp_path / "o")], env)
    assert "compiling kernels" in err and "stopped" not in err, err
    assert peak < said.bytes, (peak / 2**20, said.bytes / 2**20)


def test_too_many_vehicles_for_even_one_trial_say_so(tmp_path):
    """100,000 gliders 5 s apart onto one target: one trial's contacts alone pass the machine (85 GiB), so the
    line asks for fewer vehicles, not for "--trials 1"."""
    from fleet.engine.budget import MEMORY_SHARE, available_bytes, estimate
    from fleet.scenario import load_scenario

    sc = load_scenario(fleet.api.resolve_scenario_path("fleet/row_drop_5s"), overrides={"fleet.glider.count": 100000})
    if estimate(sc, 1, cached=True).bytes <= MEMORY_SHARE * available_bytes():
        pytest.skip("one such trial fits this machine")
    line = _one_line(runner.invoke(app, ["run", "fleet/row_drop_5s", "-q", "-n", "2", "--set",
                                         "fleet.glider.count=100000", "-o", str(tmp_path / "o")]))  # fmt: skip
    assert "not even one trial fits" in line and "fleet.<group>.count" in line and "--trials 1 " not in line


def test_the_memory_guard_stops_a_run_past_its_estimate(tmp_path, monkeypatch):
    """Whatever the estimate missed, the run stops when the process passes it (here: an estimate of 1 byte)."""
    import fleet.cli.run as run_cli

    monkeypatch.setattr(run_cli, "_limit", lambda budget: 1)
    r = runner.invoke(app, ["run", "-n", "20000", "-q", "-o", str(tmp_path / "o")])  # about 1 s of kernel
    assert r.exit_code == 2, r.output
    assert r.stderr.strip().startswith("stopped: fleet's memory reached") and "estimate" in r.stderr
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- 3. estimates and the compile notice


def test_the_estimate_counts_compiling_only_when_the_kernel_is_not_cached(tmp_path):
    env = {**ENV, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    args = ["run", "thesis/basic_kinematic", "--trials", "5", "--set", "ocean.depth_m=200"]
    cold = _fleet(*args, "--dry-run", env=env)
    assert cold.returncode == 0, cold.stderr
    assert re.search(r"estimated time: \d+ s on \d+ worker\(s\), compiling \d+ s included", cold.stdout), cold.stdout
    assert _fleet(*args, "-q", "-o", str(tmp_path / "o"), env=env).returncode == 0
    warm = _fleet(*args, "--dry-run", env=env)
    assert "kernel cached" in warm.stdout and "compiling" not in warm.stdout, warm.stdout


def test_remaining_time_leaves_compiling_out_and_counts_units_in_flight():
    from fleet.io.terminal import Remaining

    compiled = [0.0]
    left = Remaining(estimate_s=100.0, workers=2, compiling=lambda: compiled[0], compile_s=10.0)
    t0 = left.began
    assert left(0, 10, now=t0) == pytest.approx(110.0)  # nothing done: the estimate, compiling included
    compiled[0] = 10.0  # the first 10 s were compiling; then the first of two blocks took 5 s
    # 1 of 10 done, its twin about as far: 2 of 10 seen in 5 s of running: 20 s left measured; trusted for half
    # of the half at most of the first wave (of 2 blocks), the rest the prior's 95 s
    assert left(1, 10, now=t0 + 15.0) == pytest.approx(20.0 / 4 + 95.0 * 3 / 4)
    # past the first wave: the rate since the first block done, the other block in flight half done on average
    # (6.5 of 10 seen at 40 s, 2 of 10 at 15 s)
    assert left(6, 10, now=t0 + 40.0) == pytest.approx(25.0 * 3.5 / 4.5)
    no_prior = Remaining(estimate_s=None, workers=2, tail_s=3.0)
    assert no_prior(5, 10, now=no_prior.began + 10.0) == pytest.approx(10.0 * 4.5 / 5.5 + 3.0)  # and the tail
    assert no_prior(10, 10) == 3.0


def test_the_compile_watch_fires_at_a_fleet_compile_in_any_thread_and_not_at_others():
    import threading
    import types

    from numba import njit

    from fleet.engine.compiling import watch

    w = watch()
    fired = []
    w.on_first(lambda: fired.append(threading.get_ident()))

    def other(x):
        return x + 1

    njit(other)(1)  # not fleet's: nothing
    assert not fired
    mod = types.ModuleType("fleet._probe_for_the_compile_watch")
    exec("def mine(x):\n    return x * 2\n", mod.__dict__)
    before = w.count
    t = threading.Thread(target=lambda: njit(mod.mine)(2.0))
    t.start()
    t.join()
    assert fired == [t.ident] and w.count == before + 1 and w.seconds > 0


def test_the_first_run_says_it_is_compiling_once_and_the_second_does_not(tmp_path):
    env = {**ENV, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    args = ["run", "fleet/row_drop_120s", "--trials", "2", "--set", "ocean.depth_m=100"]
    first = _fleet(*args, "-o", str(tmp_path / "a"), env=env)
    assert first.returncode == 0, first.stderr
    assert first.stderr.count("compiling kernels, once per install") == 1, first.stderr
    again = _fleet(*args, "-o", str(tmp_path / "b"), env=env)
    assert again.returncode == 0 and "compiling" not in again.stderr, again.stderr


# ---------------------------------------------------------------- 4. messages that point at the mistake


def test_a_misspelled_override_says_from_set_and_the_nearest_key():
    line = _one_line(runner.invoke(app, ["validate", "thesis/basic_kinematic", "--set", "fleet.glider.contrl.gain=2"]))
    assert line.endswith("fleet.glider.contrl: unknown field; did you mean fleet.glider.control? (from --set)")
    assert ".yaml: fleet" in line  # the file it was applied to, without a line of it: the key is not there


def test_the_python_api_names_the_overrides_mapping():
    with pytest.raises(fleet.scenario.InputError) as err:
        fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides={"ocean.depht_m": 3})
    assert "did you mean ocean.depth_m?" in str(err.value) and "(from overrides)" in str(err.value)
    assert "--set" not in str(err.value)


def test_a_misspelled_group_is_named_as_a_group_with_the_groups_there_are():
    line = _one_line(runner.invoke(app, ["validate", "thesis/basic_kinematic", "--set", "fleet.glidr.count=2"]))
    assert "fleet.glidr: unknown group 'glidr': the scenario's groups are glider; did you mean 'glider'?" in line
    assert "required field" not in line


@pytest.mark.parametrize(("command", "name", "kind", "right"), [
    ("sweep", "thesis/basic_kinematic", "a scenario", "fleet run"),
    ("trade", "sweeps/thesis_fig_3_16", "a sweep", "fleet sweep"),
    ("run", "sweeps/thesis_fig_3_16", "a sweep", "fleet sweep"),
    ("run", "trade/table_2_1", "a trade", "fleet trade"),
    ("evaluate", "trade/table_2_1", "a trade", "fleet trade"),
    ("sweep", "trade/table_2_1", "a trade", "fleet trade"),
    ("trade", "thesis/basic_kinematic", "a scenario", "fleet run"),
])  # fmt: skip
def test_a_file_of_the_wrong_kind_names_its_kind_and_command(command, name, kind, right, tmp_path):
    args = [command, *(["kalman"] if command == "evaluate" else []), name, "-o", str(tmp_path / "o")]
    line = _one_line(runner.invoke(app, args))
    assert f"this is {kind} file, not" in line and f"run it with {right} {name}" in line
    assert "required field" not in line and not (tmp_path / "o").exists()


def test_a_fragment_given_to_run_says_what_it_is(tmp_path):
    line = _one_line(runner.invoke(app, ["run", "seas/study", "-o", str(tmp_path / "o")]))
    assert "a fragment (a sea or a site)" in line


def test_the_migration_note_is_printed_once(tmp_path):
    text = (SCENARIOS / "thesis" / "basic_kinematic.yaml").read_text()
    old = tmp_path / "v1.yaml"
    old.write_text(text.replace("schema_version: 2", "schema_version: 1").replace("sigma_m_per_sqrt_s", "sigma_mps"))
    r = runner.invoke(app, ["validate", str(old)])
    assert r.exit_code == 0, r.output
    assert r.stderr.count("note:") == 1 and "schema_version 1 read as 2" in r.stderr


# ---------------------------------------------------------------- 5. Ctrl-C


def test_ctrl_c_ends_a_sweep_within_seconds_keeping_its_finished_cells(tmp_path):
    sweep = tmp_path / "sw.yaml"
    sweep.write_text(f"schema_version: 2\nname: sw\nbase: {SCENARIOS / 'thesis' / 'basic_kinematic.yaml'}\n"
                     "trials: 2000\nseed: 1\ngrid:\n  fleet.glider.control.gain: {linspace: [1, 4, 40]}\n")  # fmt: skip
    out = tmp_path / "out"
    # Ctrl-C at its default, as in a terminal: a test suite run as a background job inherits it ignored
    proc = subprocess.Popen([sys.executable, "-m", "fleet", "sweep", str(sweep), "-o", str(out), "-w", "2", "-q"],
                            cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # fmt: skip
    deadline = time.monotonic() + 300
    while not list((out / "cells").glob("*.json")) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert list((out / "cells").glob("*.json")), "no cell finished"
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    sent = time.monotonic()
    _, err = proc.communicate(timeout=60)
    took = time.monotonic() - sent
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1].startswith("interrupted: the finished cells are kept in"), err
    assert "Traceback" not in err
    kept = len(list((out / "cells").glob("*.json")))
    assert 0 < kept < 40 and not (out / "results.parquet").exists()
    assert took < 30  # a hang guard: the note measures it (within 2 s)
    rerun = _fleet("sweep", str(sweep), "-o", str(out), "--dry-run")
    assert f"finished already: {kept}" in rerun.stdout, rerun.stdout


def test_an_interrupted_run_leaves_no_folder_it_created(tmp_path, monkeypatch):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(fleet.api, "simulate", interrupted)
    out = tmp_path / "new" / "deeper"
    r = runner.invoke(app, ["run", "-n", "5", "-q", "-o", str(out)])
    assert r.exit_code == 130 and r.output.strip().startswith("interrupted: nothing written")
    assert not (tmp_path / "new").exists()


# ---------------------------------------------------------------- 6. summaries


def test_the_summary_leads_with_radial_rms_then_bias_and_spread_and_shows_what_the_scenario_uses():
    from fleet.cli import summary_rows
    from fleet.env.core import load

    cases = {  # path: (rows present, rows absent)
        None: ([], ["replies lost", "contacts per trial", "P(upright)", "ship hours"]),
        SCENARIOS / "fleet" / "row_of_8_staggered.yaml": (["replies lost", "contacts per trial"], ["ship hours"]),
        SCENARIOS / "concepts" / "01_tracking.yaml": (["ship hours", "knowledge error"], []),
    }
    for path, (present, absent) in cases.items():
        sc = load(path, {"ocean.depth_m": 200.0} if path is None else {"trials": 3})
        s = fleet.api.simulate(sc, trials=3, seed=1).summary
        _, rows = summary_rows(s, sc)
        names = [r[0] for r in rows]
        assert names[:4] == ["radial RMS error (m) [95% CI]", "bias east / north (m)",
                             "spread per axis about the bias (m) [95% CI]",
                             "sigma_E, the study's figure (m) [95% CI]"]  # fmt: skip
        assert f"{s['radial_rmse_m']:.3f}" in rows[0][1] and f"{s['spread_m']:.3f}" in rows[2][1]
        assert all(any(n.startswith(p) for n in names) for p in present), (path, names)
        assert not any(n.startswith(a) for n in names for a in absent), (path, names)


def test_the_radial_rms_interval_covers_at_its_level():
    """Rayleigh landing errors (unit sigma per axis: RMS sqrt(2)), 100 per run, 2,000 runs: the 95 % interval
    covers sqrt(2) in 95 % of runs, within 3 binomial sigmas (+-1.5 %)."""
    import numpy as np

    from fleet.metrics.scoring import rms_ci

    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(2000):
        e = rng.standard_normal((100, 2))
        lo, hi = rms_ci(np.hypot(e[:, 0], e[:, 1]))
        hits += lo <= np.sqrt(2.0) <= hi
    assert abs(hits / 2000 - 0.95) < 3 * np.sqrt(0.95 * 0.05 / 2000)


# ---------------------------------------------------------------- 8. plots, the cache command, the scenarios list


def test_plot_says_what_it_cannot_draw_from_what_the_run_kept(tmp_path):
    out = tmp_path / "run"
    r = runner.invoke(app, ["run", "-n", "20", "-q", "--set", "ocean.depth_m=200", "-o", str(out)])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["plot", str(out)])
    assert r.exit_code == 0, r.output
    assert "wrote" in r.stdout and "landings.png" in r.stdout
    missing = [ln for ln in r.stdout.splitlines() if ln.startswith("not drawn:")]
    assert len(missing) == 2 and all("--plots" in ln for ln in missing)
    assert {"trajectories.png", "channel_timeline.png"} == {ln.split()[2] for ln in missing}


def test_the_cache_command_shows_and_clears_other_versions(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    from fleet.engine.cache import cache_dir

    here = cache_dir()
    here.mkdir(parents=True, exist_ok=True)
    old = tmp_path / "fleet-0123456789abcdef"
    old.mkdir()
    (old / "k.nbc").write_bytes(b"x" * 4096)
    r = runner.invoke(app, ["cache"])
    assert r.exit_code == 0 and str(here) in r.stdout and str(old) in r.stdout and "--clear" in r.stdout
    r = runner.invoke(app, ["cache", "--clear"])
    assert r.exit_code == 0 and "removed 1 directory" in r.stdout
    assert not old.exists() and here.exists()


def test_scenarios_show_each_file_s_whole_first_sentence():
    from fleet.api import first_sentence, shipped_scenarios

    rows = shipped_scenarios()
    texts = [t for _, kind, t in rows if kind != "broken"]
    assert len(texts) == len(rows)
    rows8 = [t for n, _, t in rows if n.startswith("fleet/row_of_8")]
    assert len(set(rows8)) == len(rows8) == 3  # the three rows of 8 read apart
    assert all(t.endswith((".", ")")) for t in texts), [t for t in texts if not t.endswith((".", ")"))]
    assert first_sentence("Figures 3-8 (e.g. Fig. 2) at 0.5 m/s. Then more.") == "Figures 3-8 (e.g. Fig. 2) at 0.5 m/s."


def test_the_readme_lists_exactly_the_shipped_scenarios():
    from fleet.api import shipped_scenarios
    from fleet.cli.files import scenarios_markdown

    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- fleet scenarios --markdown -->\n(.*?)\n<!-- end -->", text, re.S)
    assert block, "the README's generated list is missing"
    assert block[1].strip() == scenarios_markdown(shipped_scenarios()).strip(), (
        "README.md's list of shipped scenarios is stale: paste `fleet scenarios --markdown` between its markers")


def _options() -> set[str]:
    import typer.main

    cmd = typer.main.get_command(app)
    flags = set()
    for sub in [cmd, *cmd.commands.values()]:
        for p in sub.params:
            flags.update(o for o in p.opts if o.startswith("--"))
    return flags


def _script_options() -> set[str]:
    """The flags of the repository's scripts (benchmarks, analysis, examples), which the README names too."""
    flags = set()
    for folder in ("benchmarks", "analysis", "examples"):
        for f in (ROOT / folder).rglob("*.py"):
            flags |= set(re.findall(r"add_argument\(\s*[\"'](--[a-z][a-z-]*)", f.read_text()))
    return flags


def test_every_flag_the_readme_names_exists():
    text = (ROOT / "README.md").read_text()
    named = set(re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", text))
    pip = {"--upgrade", "--quiet"} & set(re.findall(r"pip install (--[a-z-]+)", text))  # pip's own
    unknown = sorted(n for n in named - pip if n not in _options() | _script_options())
    assert not unknown, f"README.md names flags no command has: {unknown}"


def test_every_flag_means_one_thing_in_every_command():
    import typer.main

    cmd = typer.main.get_command(app)
    helps: dict[str, set[str]] = {}
    for name, sub in cmd.commands.items():
        for p in sub.params:
            assert getattr(p, "help", "x"), f"fleet {name} {p.opts} has no help text"
            for o in p.opts:
                if o in ("--workers", "--seed", "--quiet", "--yes", "--dry-run", "--set", "--trials", "--out"):
                    helps.setdefault(o, set()).add(p.help)
    for opt in ("--workers", "--quiet", "--yes", "--dry-run"):
        assert len(helps[opt]) == 1, (opt, helps[opt])
    assert all(t.startswith("Seed of the random streams") for t in helps["--seed"]), helps["--seed"]
    assert all(t.startswith("Trials per") for t in helps["--trials"]), helps["--trials"]
    assert all(t.startswith("Output directory") for t in helps["--out"]), helps["--out"]
    for name in ("run", "evaluate", "sweep", "trade", "reproduce"):
        opts = {o for p in cmd.commands[name].params for o in p.opts}
        assert {"--trials", "--seed", "--out", "--workers", "--quiet", "--yes", "--dry-run"} <= opts, name


def _schema_paths() -> set[str]:
    """Every dotted field path of the scenario schema, ``*`` for a group's name (list items folded in)."""
    import typing

    from pydantic import BaseModel

    from fleet.scenario import Scenario
    from fleet.scenario import _unwrap as unwrap

    out: set[str] = set()

    def walk(node, prefix: tuple) -> None:
        if isinstance(node, type) and issubclass(node, BaseModel):
            for name, info in node.model_fields.items():
                out.add(".".join((*prefix, name)))
                walk(unwrap(info.annotation), (*prefix, name))
            return
        args = typing.get_args(node)
        if typing.get_origin(node) is dict and len(args) == 2:
            out.add(".".join((*prefix, "*")))
            walk(unwrap(args[1]), (*prefix, "*"))
        elif typing.get_origin(node) in (list, tuple) and args:
            walk(unwrap(args[0]), prefix)

    walk(Scenario, ())
    return out


SECTIONS = ("time", "ocean", "navigation", "ship", "deployment", "fleet", "collisions", "scoring", "faults",
            "operations")  # fmt: skip


def _exists(dotted: str, paths: set[str]) -> bool:
    parts = dotted.split(".")
    if parts[0] == "fleet" and len(parts) > 1:
        parts[1] = "*"
    return ".".join(parts) in paths


def _python_name(dotted: str) -> bool:
    """``fleet.engine``, ``fleet.io.read_mcap``: the package's own names, not scenario keys."""
    import importlib

    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:n]))
        except ImportError:
            continue
        for attr in parts[n:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return n > 1 or len(parts) > 1 and hasattr(obj, "__name__")
    return False


def _yaml_keys(node, prefix: tuple = ()):
    """Dotted key paths of a YAML example (list items folded in)."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield ".".join((*prefix, str(k)))
            yield from _yaml_keys(v, (*prefix, str(k)))
    elif isinstance(node, list):
        for v in node:
            yield from _yaml_keys(v, prefix)


def test_every_scenario_key_the_readme_names_exists():
    import yaml

    text = (ROOT / "README.md").read_text()
    paths = _schema_paths()
    named = {m for m in re.findall(r"`([a-z_]+(?:\.[a-z_0-9]+)+)", text) if m.split(".")[0] in SECTIONS
             and not _python_name(m)}
    for block in re.findall(r"```yaml\n(.*?)```", text, re.S):
        data = yaml.safe_load(block)
        if isinstance(data, dict) and "grid" in data:  # a sweep: its axes are scenario paths
            named |= set(data["grid"]) | set(data.get("set") or {})
        elif isinstance(data, dict):
            named |= {k for k in _yaml_keys(data) if k.split(".")[0] in SECTIONS}
    missing = sorted(n for n in named if not _exists(n, paths))
    assert not missing, f"README.md names scenario keys the schema does not have: {missing}"
