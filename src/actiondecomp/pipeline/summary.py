"""The run summary: what a researcher must see before trusting a results folder.

`run_summary` gathers, from one dataset's results folder
(``results/<dataset>/``), the lines that otherwise sit in per-job logs and
report pages: trials imported, cuts at a recording's edge, lines after the
data that the OpenSim reader ignored, jump-type warnings, trials and
populations left out by ``populations.order``, ambiguous ST-1 fits, and the
design warnings of the class tests, Fig. 7 and the SPM.  `summary_markdown`
renders them as ``results/<dataset>/summary.md`` (the workflow prints it to the
console at the end of a run and puts it at the top of the report).

The summary names the decomposition setting it shows (k spatial basis vectors,
N Gaussians): the workflow writes it as ``results/<dataset>/summary_k{k}_N{n}.md``
beside the other settings' summaries.

Sources, all optional but the bundle (a missing file gives a line saying so):
``ingest/bundle`` (trials.csv, bundle.json), the decomposition table
(``ambiguity_1``), the setting's ``tests.md`` and the dataset's ``spm.md`` (lines
starting "Warning"), the setting's ``fig7_st1_caption.rst`` (its notes on strips
of values); the workflow's paths: ``stats/k{k}_N{n}/tests.md``,
``stats/spm.md``, ``figures/k{k}_N{n}/fig7_st1_caption.rst``.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..bundle import read_trials_table
from ..gaussians.fit import AMBIGUOUS
from .io import read_table

__all__ = ["RunSummary", "run_summary", "summary_markdown", "summary_rst"]


@dataclass
class RunSummary:
    """Sections of the run summary, each a list of one-line findings."""

    dataset: str
    setting: str = ""
    decomposition: list[str] = field(default_factory=list)
    imported: list[str] = field(default_factory=list)
    cuts: list[str] = field(default_factory=list)
    jump_types: list[str] = field(default_factory=list)
    left_out: list[str] = field(default_factory=list)
    fits: list[str] = field(default_factory=list)
    design: list[str] = field(default_factory=list)

    def sections(self) -> list[tuple[str, list[str]]]:
        return [("Decomposition setting", self.decomposition), ("Trials imported", self.imported), ("Cuts and file contents", self.cuts),
                ("Jump types", self.jump_types), ("Left out", self.left_out),
                ("ST-1 fits", self.fits), ("Design warnings", self.design)]

    @property
    def n_warnings(self) -> int:
        return sum(1 for _, lines in self.sections() for line in lines if line.startswith("Warning"))


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _warning_lines(path: Path, where: str) -> list[str]:
    if not path.exists():
        return [f"({where} not written: {path.name} missing)"]
    out = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if line.startswith("Warning") or line.startswith("Reliability:"):
            out.append(f"{line} [{where}]")
    return out


def run_summary(results: str | os.PathLike, populations: dict | None = None, *,
                table: str | os.PathLike | None = None, ambiguity_threshold: float = AMBIGUOUS,
                setting: tuple[int, int] | None = None, tests: str | os.PathLike | None = None,
                spm: str | os.PathLike | None = None,
                fig7_caption: str | os.PathLike | None = None) -> RunSummary:
    """The run summary of one results folder and decomposition setting.

    results: ``results/<dataset>``; populations: the workflow's grouping
    ({'order', 'classes'}); table: the decomposition table (params.csv) for
    the ST-1 ambiguity count (trials of ``populations['order']`` only, those
    the study analyses); ambiguity_threshold: config
    tests.ambiguity_threshold (a fit with ``ambiguity_1`` below it is ambiguous);
    setting: (k, N) of the decomposition the summary shows; tests, spm,
    fig7_caption: ``tests.md``, ``spm.md`` and Fig. 7's caption (default: under
    ``results``, ``stats/k{k}_N{n}/``, ``stats/`` and ``figures/k{k}_N{n}/``;
    without a setting, ``stats/`` and ``figures/``).
    """
    results = Path(results)
    bundle = results / "ingest" / "bundle"
    key = f"k{setting[0]}_N{setting[1]}" if setting is not None else ""
    s = RunSummary(results.name, key)
    if setting is not None:
        k, n = setting
        s.decomposition.append(f"{key}: k = {k} spatial basis vectors, N = {n} Gaussians "
                          f"per ST representation (decomposition/{key}/, figures/{key}/, stats/{key}/, "
                          f"qc/{key}/)")
    keyed = (lambda folder: results / folder / key) if key else (lambda folder: results / folder)
    tests = Path(tests) if tests is not None else keyed("stats") / "tests.md"
    spm = Path(spm) if spm is not None else results / "stats" / "spm.md"
    caption = Path(fig7_caption) if fig7_caption is not None else keyed("figures") / "fig7_st1_caption.rst"
    trials = read_trials_table(bundle)
    meta = json.loads((bundle / "bundle.json").read_text()) if (bundle / "bundle.json").exists() else {}
    per_trial = meta.get("trials", {})
    pops = trials["population"].astype(str)
    counts = ", ".join(f"{p} {n}" for p, n in pops.value_counts(sort=False).items())
    s.imported.append(f"{_plural(len(trials), 'trial')} of {_plural(trials['participant'].nunique(), 'participant')} "
                      f"({counts}) from {meta.get('manifest', meta.get('producer', 'the bundle'))}")
    per_participant = trials.groupby("participant").size()
    if len(trials) and per_participant.max() == 1:
        s.imported.append("Warning: one trial per participant: participant and residual variance cannot be "
                          "separated (see the design warnings of the class tests)")
    edges = meta.get("edge_cut_trials", [])
    for tid in edges:
        cut = per_trial.get(tid, {}).get("cut", {})
        ends = [e for e, k in (("start", "start_edge"), ("end", "end_edge")) if cut.get(k)]
        s.cuts.append(f"Warning: trial {tid} cut at the recording's {' and '.join(ends)} (a bounding knee peak "
                      f"lies beyond it; the trial may lack part of the jump) [{per_trial.get(tid, {}).get('source', '')}]")
    for tid, d in per_trial.items():
        for note in d.get("notes", []):
            if "after them from line" in note:
                s.cuts.append(f"Warning: trial {tid}: {note}")
    if not s.cuts:
        s.cuts.append("every trial cut inside its recording" if per_trial else
                      "no import record (simulated trials)")
    for tid, suggested in meta.get("jump_type_warnings", {}).items():
        given = per_trial.get(tid, {}).get("jump_type", "?")
        s.jump_types.append(f"Warning: trial {tid}: the knee curve fits a {suggested} jump better than the "
                            f"{given} jump it was cut as (jump_type); its notes say why")
    types = (trials["jump_type"].fillna("countermovement").replace("", "countermovement")
             if "jump_type" in trials.columns else pd.Series("countermovement", index=trials.index))
    s.jump_types.append("cut as: " + ", ".join(f"{t} {n}" for t, n in types.value_counts(sort=False).items()))
    if populations and "jump_type" in trials.columns:
        from ..stats.class_tests import jump_type_warnings

        from .trials import study_rows

        if pops.isin(list(populations.get("order", []))).any():
            pooled = study_rows(trials, populations, bundle)
            s.jump_types += jump_type_warnings(pooled, list(dict.fromkeys(pooled["dev_class"])))
    if populations:
        order = list(populations.get("order", []))
        out = ~pops.isin(order)
        if out.any():
            left = sorted(set(pops[out]))
            s.left_out.append(f"Warning: {_plural(int(out.sum()), 'trial')} of populations {left} are left out: "
                              f"not in config populations.order {order}")
        classes = populations.get("classes", {})
        s.left_out.append("classes: " + ", ".join(f"{p} -> {classes.get(p, '(none)')}" for p in order))
    if not any(line.startswith("Warning") for line in s.left_out):
        s.left_out.insert(0, "no trial left out")
    if table is not None and Path(table).exists():
        dec = read_table(table)
        if populations and "population" in dec.columns:
            dec = dec[dec["population"].isin(list(populations.get("order", [])))]
        if "ambiguity_1" in dec.columns:
            amb = dec["ambiguity_1"].to_numpy(float) < ambiguity_threshold
            n = int(amb.sum())
            line = (f"{n} of {len(dec)} ST-1 fits ambiguous (ambiguity_1 < {ambiguity_threshold:g}: another "
                    f"minimum with different weights within {100 * (ambiguity_threshold - 1):g} % of the residual)")
            s.fits.append(("Warning: " + line + f": {', '.join(dec.loc[amb, 'trial_id'].astype(str)[:10])}"
                           + (" ..." if n > 10 else "")) if n else line)
        if "ambiguity_1" not in dec.columns:
            s.fits.append("fitted by the cohort estimator: every trial toward one template and prior of the "
                          "whole cohort (docs/method.md, \"The cohort estimator\"); no per-trial ambiguity flag")
        if "r2_trial" in dec.columns:
            r2 = dec["r2_trial"].to_numpy(float)
            s.fits.append(f"reconstruction R^2 per trial: median {np.nanmedian(r2):.3f}, lowest {np.nanmin(r2):.3f}")
    else:
        s.fits.append("(decomposition table not found)")
    # a class's mixed jump types are said once, under Jump types (tests.md says it too)
    s.design += [line for line in _warning_lines(tests, "tests.md")
                 if line.removesuffix(" [tests.md]") not in s.jump_types]
    s.design += _warning_lines(spm, "spm.md")
    if caption.exists():
        for para in re.split(r"\n\s*\n", caption.read_text()):
            para = " ".join(para.split())
            if para.startswith("Fewer than"):
                s.design.append(f"Warning: {para} [Fig. 7]")
    if not s.design:
        s.design.append("none")
    return s


def summary_markdown(summary: RunSummary) -> str:
    """``summary.md``: one bulleted section per kind of finding, warnings first in each."""
    title = summary.dataset + (f", {summary.setting}" if summary.setting else "")
    lines = [f"# Run summary: {title}", "",
             f"{_plural(summary.n_warnings, 'warning')}; each line below says where to look.", ""]
    for title, items in _ordered_sections(summary):
        lines += [f"## {title}", ""] + [f"- {i}" for i in items] + [""]
    return "\n".join(lines)


def _ordered_sections(summary: RunSummary) -> list[tuple[str, list[str]]]:
    """The non-empty sections, warnings first in each."""
    return [(title, [i for i in items if i.startswith("Warning")] + [i for i in items if not i.startswith("Warning")])
            for title, items in summary.sections() if items]


def _rst_text(text: str) -> str:
    """Text as reStructuredText shows it and Jinja (Snakemake's report renders every
    caption as a Jinja template) leaves it: every character that is neither a letter,
    a digit nor a space backslash-escaped (no name is read as rst markup), and every
    brace written as a Jinja expression of itself."""
    def escape(m):
        c = m.group(0)
        return "\\" + ('{{ "%s" }}' % c if c in "{}" else c)

    return re.sub(r"[^\w\s]|_", escape, " ".join(str(text).split()))


def summary_rst(summary: RunSummary, intro: str = "") -> str:
    """The HTML report's landing page (reStructuredText): the run summary, the same
    lines as `summary_markdown`, then ``intro`` (the workflow's own description, a
    Snakemake report caption, kept as it is)."""
    title = f"Run summary: {summary.dataset}" + (f", {summary.setting}" if summary.setting else "")
    lines = [_rst_text(title), "=" * (2 * len(title) + 8), "",
             _rst_text(f"{_plural(summary.n_warnings, 'warning')}; each line below says where to look."), ""]
    for head, items in _ordered_sections(summary):
        lines += [_rst_text(head), "-" * (2 * len(head) + 8), ""]
        lines += [f"- {'**Warning**' + _rst_text(i[len('Warning'):]) if i.startswith('Warning') else _rst_text(i)}"
                  for i in items] + [""]
    if intro.strip():
        lines += ["About this run", "-" * 14, "", intro.strip(), ""]
    return "\n".join(lines)
