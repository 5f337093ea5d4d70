"""Mutation check: do the tests catch small, realistic bugs?

Every mutation in ``benchmarks/mutations.py`` is one small bug (an off-by-one, a wrong sign, a
dropped term, a missing check, ...) in one Python or C source file. The script copies the
repository once into a scratch folder (``git ls-files -co --exclude-standard``: tracked files and
untracked ones that are not ignored, i.e. the working tree as it is), builds it there once with
CMake / Ninja and then, one mutation at a time, writes the bug into the scratch copy, rebuilds
(incremental: only a mutated C file recompiles), runs the mutation's own selection of tests and
restores the file. A mutation is *caught* when at least one selected test fails; the goal is at
least two failing test *functions* per mutation (the parametrisations ``test_x[2]`` and
``test_x[3]`` count once), so that no single test is the only guard of a behaviour.

The scratch copy is what is tested, never the installed package:

* Python imports ``ris_predictive_control`` from a tree of symbolic links
  (``<scratch>/site/ris_predictive_control/{physics,controller,plant,cosim}`` -> the scratch
  copy's folders) put first on ``PYTHONPATH``;
* the FMUs come from the scratch build (``RIS_FMU_DIR=<scratch>/build/fmu_src``);
* the batch engine's kernel and the benchmark driver are looked up in ``cosim/native/`` next to
  the modules (``cosim/engines/batch.py``, ``cosim/bench.py``): the scratch copy's
  ``cosim/native/`` holds links to the scratch build's ``libris_batch.so`` and ``fmu_bench``.

The tests run with the suite's reproducible fuzz profile (``RIS_FUZZ_PROFILE=ci``, the default
``RIS_FUZZ_STEPS`` and seeds: the property tests make the same calls in every run),
``RIS_REQUIRE_FMUS=1`` (a test skipped for want of an FMU fails) and a small plugin that turns
off Hypothesis' shrinking (a failing property test stops at its first failure instead of
minimising it for minutes).

Before the mutations the script checks that (a module's ``__file__``, the kernel, the FMUs and the
C harness all lie in the scratch folder), runs every selected test once without a mutation (it
must pass: else the script stops, naming the failures) and plants two sanity mutations, one in
Python and one in C, that must be caught.

Run it from a virtual environment that has the test dependencies (the Python that runs this
script, ``sys.executable``, runs the tests)::

    python3 -m venv .venv && . .venv/bin/activate && pip install ".[test]"
    python benchmarks/mutation_check.py                      # every mutation (~20 min, 2 cores)
    python benchmarks/mutation_check.py --list               # the list, checked against the sources
    python benchmarks/mutation_check.py --only lut-clamp-second-last,whole-drops-first-step
    python benchmarks/mutation_check.py --markdown out/mutations.md --keep

Exit status: 0 when every mutation is caught by at least two test functions, 1 when one is
caught by only one or survives, 2 when the check itself cannot run (a snippet missing or ambiguous, a
failing baseline, a build error, a sanity mutation not caught).
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.dont_write_bytecode = True          # no __pycache__ in benchmarks/
from mutations import MUTATIONS, SANITY  # noqa: E402  (the data file next to this script)

REPO = HERE.parent
PACKAGE = "ris_predictive_control"
PACKAGES = ("physics", "controller", "plant", "cosim")     # pyproject: wheel.packages
NATIVE = {"libris_batch.so": "libris_batch.so", "fmu_bench": "fmu_bench"}   # cosim/native/
HARNESS_STEPS = "2000"
# Loaded into every pytest run (-p): after the suite's conftest has loaded its hypothesis profile
# (tests/conftest.py: "ci", reproducible), the same profile without shrinking, so that a failing
# property test reports its first failure instead of minimising it for minutes; which mutations
# are caught does not change.
PLUGIN = "mutation_check_plugin"
PLUGIN_SOURCE = """import pytest
from hypothesis import Phase, settings


@pytest.hookimpl(trylast=True)
def pytest_configure(config):
    settings.register_profile("mutation-check", parent=settings.default, print_blob=False,
                              phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target])
    settings.load_profile("mutation-check")
"""
SHOWN_NAMES = 3          # failing tests named in the table


class CheckError(Exception):
    """The check itself cannot run (exit status 2)."""


@dataclass
class Outcome:
    mutation: dict
    failed: list = field(default_factory=list)      # names of the failing tests (and harnesses)
    ran: int = 0                                    # tests run
    seconds: float = 0.0
    note: str = ""                                  # build failure, timeout

    @property
    def functions(self):
        """The distinct test functions among the failures (``test_x[2]`` and ``test_x[3]`` are
        one function): the verdict counts these, so that two parametrisations of one test do
        not pass for two guards."""
        return list(dict.fromkeys(function_of(name) for name in self.failed))

    @property
    def verdict(self):
        if self.note.startswith("build failed"):
            return "BUILD FAILED"
        n = len(self.functions)
        return "caught by >= 2" if n >= 2 else "caught by 1" if n == 1 else "SURVIVED"


def function_of(name):
    """``test_x.py::test_y[a-b]`` -> ``test_x.py::test_y``; ``fmu_harness (FMI 2)`` ->
    ``fmu_harness``."""
    return re.sub(r"\[.*\]$| \(FMI \d\)$", "", name)


def log(message):
    print(message, flush=True)


def elapsed(start):
    s = int(time.monotonic() - start)
    return f"{s // 60}:{s % 60:02d}"


# --- the list -------------------------------------------------------------------------------

def check_list(mutations, root):
    """Every mutation well-formed, ids unique, and its snippet found exactly once in its file
    (CheckError naming every problem otherwise: the list must not rot silently)."""
    problems, seen = [], set()
    for m in mutations:
        for key in ("id", "file", "original", "mutated", "bug", "tests"):
            if not m.get(key):
                problems.append(f"{m.get('id', '?')}: no {key!r}")
        if m.get("id") in seen:
            problems.append(f"{m['id']}: id used twice")
        seen.add(m.get("id"))
        path = root / m.get("file", "")
        if not path.is_file():
            problems.append(f"{m['id']}: {m.get('file')} does not exist")
            continue
        count = path.read_text().count(m.get("original") or "\0")
        if count != 1:
            problems.append(f"{m['id']}: the original snippet occurs {count} times in "
                            f"{m['file']} (must be exactly once): {m.get('original')!r}")
        if m.get("original") == m.get("mutated"):
            problems.append(f"{m['id']}: the mutation changes nothing")
    if problems:
        raise CheckError("the mutation list does not match the sources:\n  "
                         + "\n  ".join(problems))


def where(m):
    """``file:line`` of the snippet in the original repository."""
    text = (REPO / m["file"]).read_text()
    return f"{m['file']}:{text[:text.find(m['original'])].count(chr(10)) + 1}"


# --- the scratch copy -------------------------------------------------------------------------

def run(cmd, cwd, env=None, timeout=None, check=True):
    result = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=timeout)
    if check and result.returncode != 0:
        raise CheckError(f"`{' '.join(map(str, cmd))}` failed (status {result.returncode}):\n"
                         + (result.stdout + result.stderr)[-4000:])
    return result


def copy_repository(dest):
    """The working tree (tracked and untracked, not ignored files) copied into ``dest``."""
    listed = run(["git", "ls-files", "-co", "--exclude-standard", "-z"], REPO).stdout
    count = 0
    for name in sorted(set(filter(None, listed.split("\0")))):
        source = REPO / name
        if not source.is_file():         # deleted in the working tree, or a submodule
            continue
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source, target)
        count += 1
    return count


class Scratch:
    """The scratch copy, its build and the environment the tests run in."""

    def __init__(self, base):
        self.base = base
        self.repo = base / "repo"
        self.build_dir = base / "build"
        self.site = base / "site"
        self.results = base / "results"
        self.dirty_c = False            # a C file changed since the last build
        self.pytest_extra = []          # e.g. --deselect NODEID

    def create(self):
        files = copy_repository(self.repo)
        for d in (self.site / PACKAGE, self.results):
            d.mkdir(parents=True)
        (self.site / f"{PLUGIN}.py").write_text(PLUGIN_SOURCE)
        for name in PACKAGES:
            (self.site / PACKAGE / name).symlink_to(self.repo / name, target_is_directory=True)
        native = self.repo / "cosim" / "native"
        native.mkdir(exist_ok=True)
        for link, built in NATIVE.items():
            (native / link).symlink_to(self.build_dir / built)
        return files

    def configure(self):
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        run(["cmake", "-S", str(self.repo), "-B", str(self.build_dir), *generator,
             "-DCMAKE_BUILD_TYPE=Release", "-DRIS_FMU_BUILD_TESTS=ON"], self.base)

    def build(self):
        result = run(["cmake", "--build", str(self.build_dir), "-j", "2"], self.base,
                     check=False)
        self.dirty_c = False
        return result

    @property
    def fmu_dir(self):
        return self.build_dir / "fmu_src"

    def env(self):
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(self.site)] + (
            [env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        env["RIS_FMU_DIR"] = str(self.fmu_dir)
        env["PYTHONDONTWRITEBYTECODE"] = "1"     # a restored file is never shadowed by a .pyc
        env.pop("RIS_FUZZ_STEPS", None)          # the suite's defaults: reproducible fuzzing
        env.pop("RIS_FUZZ_SEED", None)
        env["RIS_FUZZ_PROFILE"] = "ci"
        env["RIS_REQUIRE_FMUS"] = "1"            # a test skipped for want of an FMU fails
        return env


SANITY_SCRIPT = f"""
import json, sys
import {PACKAGE}
from {PACKAGE}.physics import constants
from {PACKAGE}.controller import fmu, observer
from {PACKAGE}.plant import delay
from {PACKAGE}.cosim import run
from {PACKAGE}.cosim.engines import batch
from {PACKAGE}.cosim import bench
print(json.dumps({{"path": list({PACKAGE}.__path__), "files": [m.__file__ for m in
    (constants, observer, delay, run, batch)], "kernel": str(batch.KERNEL_FILE.resolve()),
    "bench": str(bench.BENCH_BINARY.resolve()),
    "fmus": [str(fmu.fmu_path(v).resolve()) for v in (2, 3)]}}))
batch._kernel()
"""


def check_environment(scratch):
    """The tests will use the scratch copy's modules, FMUs, kernel and harness (CheckError
    otherwise)."""
    import json
    out = run([sys.executable, "-c", SANITY_SCRIPT], scratch.base, scratch.env()).stdout
    info = json.loads(out.strip().splitlines()[-1])
    base = str(scratch.base.resolve())
    paths = info["files"] + [info["kernel"], info["bench"]] + info["fmus"]
    outside = [p for p in paths if not str(Path(p).resolve()).startswith(base)]
    if outside or not info["path"] or not info["path"][0].startswith(str(scratch.site)):
        raise CheckError("the tests would not use the scratch copy: "
                         f"{PACKAGE}.__path__ = {info['path']}, outside {base}: {outside}")
    return info


# --- running the tests ------------------------------------------------------------------------

def short_name(case):
    module = case.get("classname", "")
    name = case.get("name", "")
    parts = module.split(".")
    # "tests.fmu.test_fmu_lut_files.TestX" -> "test_fmu_lut_files.py::TestX::name"
    for i, part in enumerate(parts):
        if part.startswith("test_"):
            return "::".join([part + ".py"] + parts[i + 1:] + [name])
    return f"{module}::{name}" if module else name


def parse_junit(path):
    """(names of the failed or erroring tests, number of tests run) from a junit xml file."""
    failed, total = [], 0
    root = ET.parse(path).getroot()
    for case in root.iter("testcase"):
        total += 1
        if case.find("failure") is not None or case.find("error") is not None:
            name = short_name(case)
            if name not in failed:
                failed.append(name)
    return failed, total


def pytest_command(selection, junit, maxfail, extra=()):
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
           "-p", PLUGIN,
           "--junitxml", str(junit), "-o", "junit_family=xunit2", "--tb=no", "-rN"]
    if maxfail:
        cmd += ["--maxfail", str(maxfail)]
    return cmd + list(extra) + list(selection)


def run_tests(scratch, tests, tag, timeout, maxfail=None):
    """Run the selection ``tests``; returns (failed names, tests run, seconds, note)."""
    junit = scratch.results / f"{tag}.xml"
    junit.unlink(missing_ok=True)
    groups = split_groups(tests)
    failed, total, note = [], 0, ""
    start = time.monotonic()
    for i, (paths, expr) in enumerate(groups):
        part = junit.with_name(f"{tag}.{i}.xml")
        cmd = pytest_command(paths + (["-k", expr] if expr else []), part, maxfail,
                             scratch.pytest_extra)
        try:
            result = subprocess.run(cmd, cwd=scratch.repo, env=scratch.env(),
                                    capture_output=True, text=True,
                                    timeout=max(1.0, timeout - (time.monotonic() - start)))
        except subprocess.TimeoutExpired:
            note = f"timeout after {timeout:.0f} s"
            failed.append(f"(timeout: {' '.join(paths)})")
            break
        if part.is_file():
            f, n = parse_junit(part)
            failed += [x for x in f if x not in failed]
            total += n
        if result.returncode not in (0, 1, 5):       # 5: nothing collected
            tail = (result.stdout + result.stderr).strip().splitlines()[-5:]
            failed.append(f"(pytest status {result.returncode}: {' / '.join(tail)})")
    return failed, total, time.monotonic() - start, note


def split_groups(tests):
    """Group the selection by -k expression: [(paths, expr or None)]; consecutive entries with
    the same expression share one pytest run."""
    groups = []
    for item in tests:
        path, _, expr = item.partition(" -k ")
        expr = expr.strip() or None
        if groups and groups[-1][1] == expr:
            groups[-1][0].append(path.strip())
        else:
            groups.append(([path.strip()], expr))
    return groups


def run_harness(scratch, versions):
    """The C harness of the scratch build on the staged FMUs: names of the failing runs."""
    failed = []
    exe = scratch.fmu_dir / "fmu_harness"
    for v in versions:
        result = subprocess.run([str(exe), str(v), str(scratch.fmu_dir / f"fmi{v}"),
                                 HARNESS_STEPS], cwd=scratch.base, capture_output=True,
                                text=True, timeout=300)
        if result.returncode != 0 or "all checks passed" not in result.stdout:
            failed.append(f"fmu_harness (FMI {v})")
    return failed


# --- one mutation -----------------------------------------------------------------------------

def is_c(m):
    return m["file"].endswith((".c", ".h"))


def apply(scratch, m):
    path = scratch.repo / m["file"]
    text = path.read_text()
    if text.count(m["original"]) != 1:
        raise CheckError(f"{m['id']}: snippet not found exactly once in the scratch copy")
    path.write_text(text.replace(m["original"], m["mutated"]))
    return path, text


def restore(path, text):
    path.write_text(text)


def check_mutation(scratch, m, timeout, maxfail):
    outcome = Outcome(m)
    start = time.monotonic()
    path, text = apply(scratch, m)
    try:
        if is_c(m):
            result = scratch.build()
            scratch.dirty_c = True         # rebuilt again after the restore
            if result.returncode != 0:
                lines = [line for line in (result.stdout + result.stderr).splitlines()
                         if "error:" in line]
                outcome.note = "build failed: " + (lines[0] if lines else "see the build log")
                outcome.seconds = time.monotonic() - start
                return outcome
        failed, ran, _, note = run_tests(scratch, m["tests"], m["id"], timeout, maxfail)
        if m.get("harness"):
            failed += run_harness(scratch, m["harness"])
            ran += len(m["harness"])
        outcome.failed, outcome.ran, outcome.note = failed, ran, note
    finally:
        restore(path, text)
    if is_c(m):
        result = scratch.build()
        if result.returncode != 0:
            raise CheckError(f"the scratch build fails after restoring {m['file']}:\n"
                             + (result.stdout + result.stderr)[-3000:])
    outcome.seconds = time.monotonic() - start
    return outcome


# --- the table --------------------------------------------------------------------------------

def names_cell(outcome):
    """"N tests (F functions): the first few functions"."""
    failed, functions = outcome.failed, outcome.functions
    if not failed:
        return "0"
    shown = ", ".join(f"`{n}`" for n in functions[:SHOWN_NAMES])
    more = f", ... (+{len(functions) - SHOWN_NAMES})" if len(functions) > SHOWN_NAMES else ""
    return (f"{len(failed)} test{'s' * (len(failed) != 1)} in {len(functions)} "
            f"function{'s' * (len(functions) != 1)}: {shown}{more}")


def markdown_table(outcomes):
    rows = ["| id | where | bug | tests that failed | verdict |", "|---|---|---|---|---|"]
    for o in outcomes:
        m = o.mutation
        verdict = o.verdict if o.verdict != "SURVIVED" else "**SURVIVED**"
        note = f" ({o.note})" if o.note else ""
        rows.append(f"| `{m['id']}` | `{where(m)}` | {m['bug']} | {names_cell(o)} "
                    f"| {verdict}{note} |")
    return "\n".join(rows)


def plain_table(outcomes):
    lines = []
    for o in outcomes:
        m = o.mutation
        lines.append(f"{m['id']:<36} {o.verdict:<15} {len(o.functions):>3} fn {len(o.failed):>4} "
                     f"of {o.ran:<4} {o.seconds:5.0f} s  {where(m)}")
        for name in o.functions[:SHOWN_NAMES]:
            lines.append(f"{'':<36}- {name}")
    return "\n".join(lines)


# --- main -------------------------------------------------------------------------------------

def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", help="comma-separated mutation ids (default: all)")
    p.add_argument("--list", action="store_true",
                   help="check the list against the sources and print it, then stop")
    p.add_argument("--keep", action="store_true", help="keep the scratch folder")
    p.add_argument("--scratch", help="parent folder of the scratch copy (default: the system's "
                   "temporary folder)")
    p.add_argument("--markdown", help="also write the result table as Markdown to this file")
    p.add_argument("--timeout", type=float, default=900,
                   help="seconds of tests per mutation before it counts as a timeout (900)")
    p.add_argument("--maxfail", type=int, default=0,
                   help="stop a mutation's tests after this many failures (0: run them all)")
    p.add_argument("--deselect", action="append", default=[], metavar="NODEID",
                   help="leave this test out of every run (pytest's --deselect; repeatable): "
                   "for a test that is broken without any mutation, so that the baseline can "
                   "be green; the run says which were left out")
    p.add_argument("--skip-baseline", action="store_true",
                   help="do not run the unmutated baseline and the sanity mutations "
                   "(development only: a failing test would then count as a kill)")
    return p.parse_args(argv)


def select(mutations, only):
    if not only:
        return list(mutations)
    wanted = [s.strip() for s in only.split(",") if s.strip()]
    by_id = {m["id"]: m for m in mutations}
    unknown = [w for w in wanted if w not in by_id]
    if unknown:
        raise CheckError(f"unknown mutation id(s): {', '.join(unknown)} (see --list)")
    return [by_id[w] for w in wanted]


def union_selection(mutations):
    """Every test the mutations select, as (paths, -k) groups for the baseline run: a path
    with several -k expressions gets them or-ed."""
    exprs, order = {}, []
    for m in mutations:
        for path, expr in split_groups(m["tests"]):
            for p in path:
                if p not in exprs:
                    exprs[p] = set()
                    order.append(p)
                exprs[p].add(expr)
    items = []
    for p in order:
        e = exprs[p]
        items.append(p if None in e else f"{p} -k " + " or ".join(f"({x})" for x in sorted(e)))
    return items


def main(argv=None):
    args = parse_args(argv)
    # SIGTERM unwinds like Ctrl-C: the running tests are killed, the scratch folder removed
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    start = time.monotonic()
    try:
        check_list(MUTATIONS + SANITY, REPO)
        chosen = select(MUTATIONS, args.only)
        if args.list:
            for m in MUTATIONS:
                log(f"{m['id']:<34} {where(m):<48} {m['bug']}")
                log(f"{'':<34} tests: {' '.join(m['tests'])}"
                    + (f"; harness FMI {m['harness']}" if m.get("harness") else ""))
            log(f"{len(MUTATIONS)} mutations (+ {len(SANITY)} sanity), every snippet found "
                "exactly once")
            return 0
        base = Path(tempfile.mkdtemp(prefix="mutation-", dir=args.scratch))
        scratch = Scratch(base)
        for nodeid in args.deselect:
            scratch.pytest_extra += ["--deselect", nodeid]
        try:
            return check_all(scratch, chosen, args, start)
        finally:
            if args.keep:
                if scratch.dirty_c:
                    scratch.build()
                log(f"scratch copy kept in {base}")
            else:
                shutil.rmtree(base, ignore_errors=True)
    except CheckError as exc:
        log(f"mutation check: error: {exc}")
        return 2


def check_all(scratch, chosen, args, start):
    log(f"scratch copy: {scratch.base}")
    if args.deselect:
        log("left out of every run (--deselect): " + ", ".join(args.deselect))
    files = scratch.create()
    log(f"[{elapsed(start)}] copied {files} files; configuring and building (CMake)")
    scratch.configure()
    result = scratch.build()
    if result.returncode != 0:
        raise CheckError("the unmutated scratch copy does not build:\n"
                         + (result.stdout + result.stderr)[-3000:])
    info = check_environment(scratch)
    log(f"[{elapsed(start)}] built; the tests import {PACKAGE} from {info['path'][0]}, FMUs "
        f"from {scratch.fmu_dir}, the batch kernel {info['kernel']}")
    if not args.skip_baseline:
        selection = union_selection(chosen)
        log(f"[{elapsed(start)}] baseline (no mutation): {len(selection)} test files")
        failed, ran, seconds, note = run_tests(scratch, selection, "baseline",
                                               timeout=args.timeout * 4)
        harness = sorted({v for m in chosen for v in m.get("harness", ())})
        failed += run_harness(scratch, harness)
        if failed or note or ran == 0:
            raise CheckError(f"the baseline is not green ({ran} tests, {len(failed)} failed"
                             f"{', ' + note if note else ''}): " + ", ".join(failed[:20]))
        log(f"[{elapsed(start)}] baseline green: {ran} tests in {seconds:.0f} s"
            + (f", harness FMI {harness}" if harness else ""))
        for m in SANITY:
            o = check_mutation(scratch, m, args.timeout, maxfail=1)
            if not o.failed:
                raise CheckError(f"sanity mutation {m['id']} ({where(m)}) was not caught: the "
                                 f"tests do not run the scratch copy ({o.note})")
            log(f"[{elapsed(start)}] sanity mutation {m['id']} caught ({o.failed[0]})")
    outcomes = []
    for i, m in enumerate(chosen, 1):
        log(f"[{elapsed(start)}] {i}/{len(chosen)} {m['id']}: {m['bug']} ({where(m)})")
        o = check_mutation(scratch, m, args.timeout, args.maxfail)
        outcomes.append(o)
        log(f"    -> {o.verdict}: {len(o.failed)} of {o.ran} tests ({len(o.functions)} test "
            f"functions) failed in {o.seconds:.0f} s" + (f" ({o.note})" if o.note else "")
            + ("".join(f"\n       {n}" for n in o.functions[:SHOWN_NAMES])))
    log("")
    log(plain_table(outcomes))
    table = markdown_table(outcomes)
    if args.deselect:
        table += "\n\nLeft out of every run (`--deselect`): " + ", ".join(
            f"`{n}`" for n in args.deselect)
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(table + "\n")
        log(f"Markdown table written to {args.markdown}")
    counts = {v: sum(o.verdict == v for o in outcomes)
              for v in ("caught by >= 2", "caught by 1", "SURVIVED", "BUILD FAILED")}
    log(f"\n{len(outcomes)} mutations in {elapsed(start)}: "
        + ", ".join(f"{n} {v}" for v, n in counts.items() if n))
    if counts["BUILD FAILED"]:
        return 2
    return 0 if counts["caught by >= 2"] == len(outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
