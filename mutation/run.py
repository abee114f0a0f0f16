"""Mutation testing of the ROS-free core with mutmut (``make mutation``; not part of ``make test``).

mutmut 3 injects one small change at a time into a copy of the code (a flipped comparison, a changed
number, a dropped argument, ...) and runs the tests that cover the mutated function; a mutant the
tests do not notice *survives*. Run over the core modules below with the fast test files only (no DDS,
no report regeneration, no subprocess CLI tests: a ``hopper`` subprocess would import the unmutated
package, so it could never kill a mutant).

Layout: mutmut derives the module name of a file from its path under ``src/`` (``src/pkg/mod.py`` is
``pkg.mod``), while this workspace keeps each package one level deeper (``src/hopper_sim/hopper_sim``).
So the script stages a flat copy under ``out/mutation/`` (``src/hopper_sim``, ``src/hopper_controller``,
``src/hopper_msgs`` and the selected test files), writes mutmut's settings there and runs mutmut in it;
the work tree is never mutated. mutmut puts its mutated copy first on ``sys.path``, ahead of the
editable installs, and forks a worker per mutant that runs only the tests that reached the mutated
function (``-x``, a CPU-time limit of 5x their clean duration plus 2 s: over it the mutant is a timeout).

Surviving mutants that are equivalent (no observable behaviour changes) or accepted (listed with a
reason) are in ``mutation/accepted.toml``; each entry names the mutant and the exact changed lines,
and the script counts it only if ``mutmut show`` still gives those lines. The exit code is 1 when a
survivor is not listed, or when more than ``TARGET`` of the non-equivalent mutants of a target module
survive (listed or not), else 0.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STAGE = ROOT / "out" / "mutation"
ACCEPTED = Path(__file__).resolve().with_name("accepted.toml")
MUTMUT = Path(sys.executable).with_name("mutmut")

PACKAGES = ("hopper_msgs", "hopper_controller", "hopper_sim")
MODULES = (
    "hopper_controller/controller.py",
    "hopper_controller/force_limit.py",
    "hopper_controller/impedance.py",
    "hopper_controller/alpha.py",
    "hopper_controller/reference.py",
    "hopper_sim/physics/plant.py",
    "hopper_sim/physics/dynamics.py",
    "hopper_sim/analysis/metrics.py",
    "hopper_sim/nodes/command_gate.py",
)
"""Mutated files, relative to the staged ``src/``."""
TARGET_MODULES = {
    "hopper_controller/controller.py",
    "hopper_controller/force_limit.py",
    "hopper_sim/physics/plant.py",
    "hopper_sim/physics/dynamics.py",
    "hopper_sim/analysis/metrics.py",
    "hopper_sim/nodes/command_gate.py",
}
TARGET = 0.05
"""Largest share of non-equivalent mutants allowed to survive in a target module."""

FAST_TESTS = (
    "test_plant.py",
    "test_dynamics.py",
    "test_ball.py",
    "test_controller_core.py",
    "test_admittance.py",
    "test_force_limit.py",
    "test_closed_loop.py",
    "test_physics_paths.py",
    "test_controller_modes.py",
    "test_force_limit_details.py",
    "test_metrics_limiters.py",
    "test_nodes_interface.py",
)
"""Fast, in-process test files (DDS, bag, CLI-subprocess and report tests are left out)."""
HELPERS = ("reference_motion.py",)
"""Modules of test/ that the selected test files import."""

KILLED = {1: "killed", 3: "killed"}
TIMEOUT = {24, -24, 36, 152, 255}


def stage(tests: tuple[str, ...]) -> None:
    """A fresh flat copy of the packages and the selected test files, with mutmut's settings."""
    shutil.rmtree(STAGE, ignore_errors=True)
    (STAGE / "test").mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    for pkg in PACKAGES:
        shutil.copytree(ROOT / "src" / pkg / pkg, STAGE / "src" / pkg, ignore=ignore)
    present = [name for name in tests if (ROOT / "test" / name).is_file()]
    for name in (*present, *HELPERS):
        shutil.copy2(ROOT / "test" / name, STAGE / "test" / name)
    only = ", ".join(f'"src/{m}"' for m in MODULES)
    selection = ", ".join(f'"test/{name}"' for name in present)
    (STAGE / "pyproject.toml").write_text(
        "[tool.pytest.ini_options]\n"
        'testpaths = ["test"]\n\n'
        "[tool.mutmut]\n"
        'source_paths = ["src"]\n'
        f"only_mutate = [{only}]\n"
        f"pytest_add_cli_args_test_selection = [{selection}]\n"
        'pytest_add_cli_args = ["-p", "no:cacheprovider"]\n'
        "timeout_multiplier = 5.0\n"
        "timeout_constant = 2.0\n"
    )
    print(f"staged {len(MODULES)} modules and {len(present)} test files in {STAGE.relative_to(ROOT)}")


def run_mutmut(children: int) -> None:
    """``mutmut run`` in the stage (its progress spinner goes to out/mutation/mutmut.log)."""
    env = os.environ | {"PYTHONDONTWRITEBYTECODE": "1"}
    log = STAGE / "mutmut.log"
    with log.open("w") as out:
        proc = subprocess.run(
            ["nice", "-n", "10", str(MUTMUT), "run", "--max-children", str(children)],
            cwd=STAGE, stdout=out, stderr=subprocess.STDOUT, env=env, check=False,
        )
    if proc.returncode != 0:
        tail = log.read_text(errors="replace").splitlines()[-15:]
        sys.exit("mutmut run failed:\n" + "\n".join(tail))


def results() -> dict[str, dict[str, int | None]]:
    """{module: {mutant name: exit code}} from mutmut's .meta files."""
    out: dict[str, dict[str, int | None]] = {}
    for module in MODULES:
        meta = STAGE / "mutants" / "src" / (module + ".meta")
        out[module] = json.loads(meta.read_text())["exit_code_by_key"] if meta.is_file() else {}
    return out


def status(code: int | None) -> str:
    if code in KILLED:
        return "killed"
    if code in TIMEOUT:
        return "timeout"
    if code == 0:
        return "survived"
    if code in (5, 33):
        return "no tests"
    return "other"


DIFFS = """
import json, sys
from mutmut.mutation.diff_apply import get_diff_for_mutant
names = json.load(sys.stdin)
json.dump({n: get_diff_for_mutant(n, path=p) for n, p in names.items()}, sys.stdout)
"""


def diffs(names: dict[str, str]) -> dict[str, list[str]]:
    """{mutant: its removed and added lines, stripped of indentation}, for mutants given as {name: path}.

    One process for all of them through mutmut's own diff function (``mutmut show`` is one process a
    mutant); if that internal API moves, ``mutmut show`` per mutant."""
    proc = subprocess.run(
        [sys.executable, "-c", DIFFS], cwd=STAGE, input=json.dumps(names), capture_output=True, text=True, check=False
    )
    if proc.returncode == 0:
        texts = json.loads(proc.stdout)
    else:
        texts = {
            n: subprocess.run([str(MUTMUT), "show", n], cwd=STAGE, capture_output=True, text=True, check=True).stdout
            for n in names
        }
    return {
        n: [ln[0] + ln[1:].strip() for ln in text.splitlines() if ln[:1] in "+-" and not ln.startswith(("+++", "---"))]
        for n, text in texts.items()
    }


def load_accepted() -> dict[str, dict]:
    if not ACCEPTED.is_file():
        return {}
    return {entry["name"]: entry for entry in tomllib.loads(ACCEPTED.read_text()).get("mutant", [])}


def classify(res: dict[str, dict[str, int | None]]) -> tuple[dict[str, Counter], list[tuple[str, str, list[str]]]]:
    """Counts per module (survivors split into equivalent / accepted / survived) and the unlisted ones."""
    accepted = load_accepted()
    live = {
        name: f"src/{module}"
        for module, codes in res.items()
        for name, code in codes.items()
        if status(code) in ("survived", "no tests", "other")
    }
    changed = diffs(live) if live else {}
    counts: dict[str, Counter] = {}
    unlisted = []
    for module, codes in res.items():
        c = Counter()
        for name, code in codes.items():
            st = status(code)
            if name in changed:
                lines = changed[name]
                entry = accepted.get(name)
                if entry is not None and [ln.strip() for ln in entry["diff"]] == lines:
                    st = entry["kind"]
                else:
                    unlisted.append((name, st, lines))
            c[st] += 1
        counts[module] = c
    return counts, unlisted


def report(counts: dict[str, Counter], unlisted: list[tuple[str, str, list[str]]], seen: set[str]) -> int:
    cols = ("killed", "timeout", "equivalent", "accepted", "survived", "no tests", "other")
    print(f"\n{'module':<34} {'total':>5} " + " ".join(f"{c:>10}" for c in cols) + f" {'survive %':>9}")
    failed = False
    for module, c in counts.items():
        total = sum(c.values())
        live = total - c["equivalent"]
        surv = c["accepted"] + c["survived"] + c["no tests"] + c["other"]
        share = surv / live if live else 0.0
        over = module in TARGET_MODULES and share > TARGET
        failed |= over
        mark = " > target" if over else ""
        print(f"{module:<34} {total:>5} " + " ".join(f"{c[k]:>10}" for k in cols) + f" {100 * share:>8.1f}%{mark}")
    if unlisted:
        print(f"\n{len(unlisted)} surviving mutants not in {ACCEPTED.relative_to(ROOT)}:")
        for name, st, lines in unlisted:
            print(f"  [{st}] {name}")
            for line in lines:
                print(f"        {line}")
    stale = sorted(set(load_accepted()) - seen)
    if stale:
        print(f"\nentries of {ACCEPTED.name} that name no mutant (stale): {', '.join(stale)}")
    return 1 if unlisted or failed else 0


def try_mutant(name: str, tests: list[str]) -> int:
    """Run ``tests`` (pytest node ids under test/) against one mutant of the last run (exit code of pytest)."""
    mutants = STAGE / "mutants"
    env = os.environ | {"MUTANT_UNDER_TEST": name, "PYTHONPATH": str(mutants / "src"), "PYTHONDONTWRITEBYTECODE": "1"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests]
    return subprocess.run(cmd, cwd=mutants, env=env, check=False).returncode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-children", type=int, default=2, help="parallel mutant workers (default 2)")
    ap.add_argument("--tests", nargs="+", default=FAST_TESTS, help="test files of test/ to run (default: the fast set)")
    ap.add_argument("--report-only", action="store_true", help="re-read the last run in out/mutation, no new run")
    ap.add_argument("--try", dest="mutant", metavar="NAME", help="run --tests (node ids) on one mutant of the last run")
    args = ap.parse_args(argv)
    if args.mutant:
        return try_mutant(args.mutant, [t if t.startswith("test/") else f"test/{t}" for t in args.tests])
    if not args.report_only:
        stage(tuple(args.tests))
        run_mutmut(args.max_children)
    res = results()
    counts, unlisted = classify(res)
    return report(counts, unlisted, {name for codes in res.values() for name in codes})


if __name__ == "__main__":
    sys.exit(main())
