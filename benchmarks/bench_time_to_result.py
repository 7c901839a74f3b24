"""Time to first result: compile, first fit, the study, its rules, calibration, tests.

Each part runs in fresh subprocesses and prints one markdown table row per number:
wall seconds, CPU seconds of the process and its children (user + system: the
number that stays meaningful when other work shares the machine) and the load
average before and after, with the git commit of the checkout measured.

    python benchmarks/bench_time_to_result.py compile [--checkout DIR]
    python benchmarks/bench_time_to_result.py study --checkout DIR     # snakemake -j2 cold (as found), then warm
    python benchmarks/bench_time_to_result.py rules --checkout DIR     # per-rule wall times of the last run
    python benchmarks/bench_time_to_result.py target --checkout DIR -- make test

``compile``: src/ of the checkout copied without any numba cache, the first
`fit_gaussians` timed (cold), then again in a new process (warm). ``study`` removes
results/ first; run it on a fresh clone (``git clone . /tmp/fresh``) for the cold
number. Results go to benchmarks/results/time_to_result.md by hand.
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FIRST_FIT = ("import time; t = time.perf_counter(); import numpy as np, actiondecomp as ad; "
             "ad.fit_gaussians(np.sin(np.linspace(0, 3, 80))); print(time.perf_counter() - t)")


def _commit(checkout: Path) -> str:
    out = subprocess.run(["git", "-C", str(checkout), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(checkout), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    return out.stdout.strip() + ("+dirty" if dirty else "")


def timed(cmd, cwd=None, env=None) -> tuple[float, float, str]:
    """(wall s, CPU s of the children, stdout) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{proc.stdout[-3000:]}"
                         f"\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout


def row(what: str, command: str, wall: float, cpu: float, load0, load1, commit: str) -> None:
    print(f"| {what} | {wall:.1f} | {cpu:.1f} | {load0[0]:.1f} / {load1[0]:.1f} | {commit} | `{command}` |",
          flush=True)


def bench_compile(checkout: Path) -> None:
    commit = _commit(checkout)
    tmp = Path(tempfile.mkdtemp(prefix="ttr_src_"))
    try:
        src = tmp / "src"
        shutil.copytree(checkout / "src", src, ignore=shutil.ignore_patterns("__pycache__"))
        env = {**os.environ, "PYTHONPATH": str(src)}
        env.pop("NUMBA_CACHE_DIR", None)
        for what in ("cold compile + first fit", "warm process, first fit"):
            load0 = os.getloadavg()
            wall, cpu, _ = timed([sys.executable, "-c", FIRST_FIT], cwd=tmp, env=env)
            row(what, "python -c 'import actiondecomp as ad; ad.fit_gaussians(...)'", wall, cpu, load0,
                os.getloadavg(), commit)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _snakemake() -> str:
    return str(Path(sys.executable).with_name("snakemake"))


def bench_study(checkout: Path) -> None:
    commit = _commit(checkout)
    env = {**os.environ, "PYTHONPATH": str(checkout / "src")}
    for what in ("snakemake -j2 (cache as found)", "snakemake -j2 (warm cache)"):
        shutil.rmtree(checkout / "results", ignore_errors=True)
        shutil.rmtree(checkout / ".snakemake", ignore_errors=True)
        load0 = os.getloadavg()
        wall, cpu, _ = timed([_snakemake(), "-j2"], cwd=checkout, env=env)
        row(what, "snakemake -j2", wall, cpu, load0, os.getloadavg(), commit)


def bench_rules(checkout: Path) -> None:
    """Wall seconds per rule (sum over its jobs, the longest job) and CPU seconds, from the last run's benchmark files."""
    per_rule: dict[str, list[float]] = {}
    for bench in sorted((checkout / "results").glob("*/benchmarks")):
        for tsv in sorted(bench.rglob("*.tsv")):
            rel = tsv.relative_to(bench)
            # sweep/N4.tsv, decompose/...: one rule per folder; compare/<model>_N<n>.tsv: one row per job
            rule = rel.stem if len(rel.parts) == 1 else (str(rel.with_suffix("")) if rel.parts[0] == "compare"
                                                          else rel.parts[0])
            with open(tsv) as fh:
                rows = list(csv.DictReader(fh, delimiter="\t"))
            per_rule.setdefault(rule, []).append((float(rows[0]["s"]), float(rows[0]["cpu_time"])))
    print("| rule | jobs | wall s (sum) | longest job wall s | CPU s (sum) |\n|---|---|---|---|---|")
    for rule, secs in sorted(per_rule.items(), key=lambda kv: -sum(w for w, _ in kv[1])):
        walls = [w for w, _ in secs]
        print(f"| {rule} | {len(secs)} | {sum(walls):.1f} | {max(walls):.1f} | {sum(c for _, c in secs):.1f} |")


def bench_target(checkout: Path, command: list[str]) -> None:
    commit = _commit(checkout)
    load0 = os.getloadavg()
    wall, cpu, _ = timed(command, cwd=checkout)
    row(" ".join(command), " ".join(command), wall, cpu, load0, os.getloadavg(), commit)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("compile", "study", "rules", "target"))
    ap.add_argument("--checkout", type=Path, default=REPO)
    argv = list(sys.argv[1:] if argv is None else argv)
    # what follows "--" is the target's command, taken apart by hand: argparse gives a
    # positional nargs="*" its (empty) value before it reaches an option such as --checkout
    command = argv[argv.index("--") + 1:] if "--" in argv else []
    a = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    a.command = command
    if a.part == "target" and not command:
        ap.error("target needs a command after --")
    checkout = a.checkout.resolve()
    if a.part != "rules":
        print("| what | wall s | CPU s | load before / after | commit | command |\n|---|---|---|---|---|---|")
    if a.part == "compile":
        bench_compile(checkout)
    elif a.part == "study":
        bench_study(checkout)
    elif a.part == "rules":
        bench_rules(checkout)
    else:
        bench_target(checkout, a.command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
