"""Figures 4-7: the tidy tables behind them and byte-stable PNG/SVG output."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from actiondecomp import figures
from actiondecomp.conventions import JOINTS, POPULATION_CLASS, POPULATIONS
from actiondecomp.plotting import rc_params, save_figure
from actiondecomp.stats.kde import class_densities

CLASSES = ["adult", "td_child", "dcd_child"]


def fake_table(seed=0, n_per_pop=6, k=3, n=6) -> pd.DataFrame:
    """A decomposition table (docs/architecture.md columns) with random values."""
    rng = np.random.default_rng(seed)
    rows = []
    for pop in POPULATIONS:
        for t in range(n_per_pop):
            row = {"trial_id": f"{pop}_{t}", "participant": f"{pop}_P{t % 2}", "population": pop,
                   "dev_class": POPULATION_CLASS[pop], "sex": "F", "age": 10.0}
            evr = np.sort(rng.dirichlet(np.ones(k + 1)))[::-1][:k]
            for i in range(k):
                row[f"evr_{i + 1}"] = evr[i]
            for i in range(k):
                for j in JOINTS:
                    row[f"sb_{i + 1}_{j}"] = rng.uniform(-1, 1)
            for i in range(k):
                for j in range(n):
                    row[f"tau_{i + 1}_{j + 1}"] = rng.uniform(0, 1)
            for i in range(k):
                for j in range(n):
                    row[f"c_{i + 1}_{j + 1}"] = rng.uniform(-1, 1)
            for j in JOINTS:
                row[f"r2_{j}"] = rng.uniform(0.95, 1)
            row["r2_trial"] = np.mean([row[f"r2_{j}"] for j in JOINTS])
            rows.append(row)
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def table():
    return fake_table()


@pytest.fixture(scope="module")
def kde_table():
    """Enough trials per class (DCD 16, the others 32) for kernel densities (at least
    stats.kde.MIN_KDE_VALUES values in every class and in its unambiguous fits)."""
    return fake_table(n_per_pop=16)


def test_r2_by_joint_table_is_mean_and_sd_per_population_and_joint(table):
    s = figures.r2_by_joint_table(table, POPULATIONS)
    assert list(s.columns) == list(figures.R2_BY_JOINT_COLUMNS)
    assert list(dict.fromkeys(s["population"])) == list(POPULATIONS)
    assert list(s["joint"][: len(JOINTS)]) == list(JOINTS)
    sub = table[table["population"] == "dcd_child"]["r2_l_knee"]
    row = s[(s["population"] == "dcd_child") & (s["joint"] == "l_knee")].iloc[0]
    assert row["mean"] == pytest.approx(sub.mean()) and row["sd"] == pytest.approx(sub.std(ddof=1))
    assert row["n_trials"] == len(sub)
    # a population left out of the order is left out of the table
    assert set(figures.r2_by_joint_table(table, ["adult_male"])["population"]) == {"adult_male"}


def test_r2_vs_n_table_marks_the_chosen_n(table):
    sweeps = [table.assign(n_gaussians=n, r2_trial=table["r2_trial"] - 0.1 / n) for n in (6, 2, 4)]
    s = figures.r2_vs_n_table(sweeps, chosen_n=4)
    assert list(s.columns) == list(figures.R2_VS_N_COLUMNS)
    assert list(s["n_gaussians"]) == [2, 4, 6] and list(s["chosen"]) == [False, True, False]
    assert s["mean"].is_monotonic_increasing and (s["n_trials"] == len(table)).all()


def test_spatial_basis_table_has_coefficients_and_explained_variance(table):
    s = figures.spatial_basis_table(table, POPULATIONS)
    assert list(s.columns) == list(figures.SPATIAL_BASIS_COLUMNS)
    coef = s[s["quantity"] == "coefficient"]
    ev = s[s["quantity"] == "explained_variance"]
    assert len(coef) == 3 * len(POPULATIONS) * len(JOINTS) and len(ev) == 3 * len(POPULATIONS)
    assert set(ev["joint"]) == {""} and set(s["vector"]) == {"SB-1", "SB-2", "SB-3"}
    r = ev[(ev["vector"] == "SB-2") & (ev["population"] == "adult_female")].iloc[0]
    assert r["mean"] == pytest.approx(table.loc[table["population"] == "adult_female", "evr_2"].mean())


def test_st1_gaussians_table_width_in_normalised_time(table):
    n_frames = pd.Series(81, index=table["trial_id"])
    g = figures.st1_gaussians_table(table, n_frames, CLASSES)
    assert list(g.columns) == list(figures.ST1_GAUSSIAN_COLUMNS) and len(g) == 18
    # sigma_j = T/(2j) samples = 81/(2j)/80 in normalised time
    assert np.allclose(g["width"], 81 / (2 * g["gaussian"]) / 80)
    adults = table[table["dev_class"] == "adult"]
    assert g.iloc[1]["tau_mean"] == pytest.approx(adults["tau_1_2"].mean())
    with pytest.raises(ValueError, match="not in the bundle"):
        figures.st1_gaussians_table(table, n_frames.iloc[1:], CLASSES)


def _save(fig, folder, name):
    save_figure(fig, folder / f"{name}.png", folder / f"{name}.svg", style="paper")


def _draw_all(table, folder):
    folder.mkdir(exist_ok=True)
    s4 = figures.r2_by_joint_table(table, POPULATIONS)
    _save(figures.plot_r2_by_joint(s4), folder, "f4")
    sweeps = [table.assign(n_gaussians=n) for n in (2, 4, 6)]
    _save(figures.plot_r2_vs_n(figures.r2_vs_n_table(sweeps, 6)), folder, "f5")
    _save(figures.plot_spatial_basis(figures.spatial_basis_table(table, POPULATIONS)), folder, "f6")
    g = figures.st1_gaussians_table(table, pd.Series(80, index=table["trial_id"]), CLASSES)
    _save(figures.plot_st1(g, class_densities(table, classes=CLASSES)), folder, "f7")


FILES = [f"{n}.{e}" for n in ("f4", "f5", "f6", "f7") for e in ("png", "svg")]


@pytest.fixture(scope="module")
def drawn(table, tmp_path_factory):
    """Figs. 4-7 drawn once in this process (PNG and SVG): their folder."""
    folder = tmp_path_factory.mktemp("drawn") / "a"
    _draw_all(table, folder)
    return folder


def test_figures_are_written_and_byte_stable(drawn, table, tmp_path):
    _draw_all(table, tmp_path / "b")
    for name in ("f4", "f5", "f6", "f7"):
        png_a, png_b = drawn / f"{name}.png", tmp_path / "b" / f"{name}.png"
        svg_a, svg_b = drawn / f"{name}.svg", tmp_path / "b" / f"{name}.svg"
        assert png_a.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png_a.read_bytes() == png_b.read_bytes(), name
        text = svg_a.read_text()
        assert "<svg" in text and "<dc:date>" not in text and "Matplotlib" not in text.split("<svg", 1)[1][:2000]
        assert svg_a.read_bytes() == svg_b.read_bytes(), name
    # only the final files: the temporary siblings were renamed away
    assert sorted(p.name for p in drawn.iterdir()) == sorted(FILES)


def test_figures_byte_stable_across_processes(drawn, tmp_path):
    """A fresh interpreter (fresh font cache state, another hash seed) draws the bytes this process drew."""
    code = ("import sys; sys.path.insert(0, {tests!r}); from test_figures import fake_table, _draw_all; "
            "from pathlib import Path; _draw_all(fake_table(), Path(sys.argv[1]))")
    code = code.format(tests=str(Path(__file__).parent))
    seed = "2" if os.environ.get("PYTHONHASHSEED") == "1" else "1"  # not this process's
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "p")], check=True,
                   env={**os.environ, "PYTHONHASHSEED": seed}, timeout=300)
    for name in FILES:
        assert (tmp_path / "p" / name).read_bytes() == (drawn / name).read_bytes(), name


def test_fig7_footer_names_rule_and_bandwidth_range(kde_table, tmp_path):
    table = kde_table
    d = class_densities(table, classes=CLASSES, bandwidth=0.05)
    g = figures.st1_gaussians_table(table, pd.Series(80, index=table["trial_id"]), CLASSES)
    fig = figures.plot_st1(g, d)
    footer = fig.get_supxlabel()
    assert "bandwidth rule: fixed" in footer and "[0.050, 0.050]" in footer, footer
    bw = figures.bandwidth_table(d)
    assert list(bw.columns) == list(figures.BANDWIDTH_COLUMNS) and len(bw) == 12 * 3
    assert set(bw["bandwidth_rule"]) == {"fixed"} and np.allclose(bw["bandwidth"], 0.05)


def test_bandwidth_caption_lists_rule_and_every_value(kde_table):
    table = kde_table
    d = class_densities(table, classes=CLASSES)
    bw = figures.bandwidth_table(d)
    text = figures.bandwidth_caption("**Fig. 7.** Template {{ snakemake.config }}.", bw)
    assert text.startswith("**Fig. 7.** Template {{ snakemake.config }}.")
    assert "``normal_reference``" in text
    for v in bw["bandwidth"]:
        assert f"{v:.4f}" in text
    lines = text.splitlines()
    assert sum(1 for ln in lines if ln.startswith("tau_1_") or ln.startswith("c_1_")) == 12
    from docutils.core import publish_parts

    html = publish_parts(text, writer="html")["body"]
    assert "<table" in html and "DCD children" in html


def test_figures_return_a_figure_and_import_no_plumbing(table):
    from matplotlib.figure import Figure

    assert isinstance(figures.plot_r2_by_joint(figures.r2_by_joint_table(table, POPULATIONS)), Figure)
    code = ("import sys, actiondecomp.figures; "
            "sys.exit(any(m.startswith('actiondecomp.pipeline') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0


def test_fig7_draws_the_unambiguous_subset_dashed_and_says_what_is_missing(kde_table):
    table = kde_table
    from actiondecomp.stats.kde import subset_densities

    g = figures.st1_gaussians_table(table, pd.Series(80, index=table["trial_id"]), CLASSES)
    amb = table.assign(ambiguity_1=np.where(np.arange(len(table)) % 3 == 0, 1.001, np.inf))
    d, missing = subset_densities(amb, classes=CLASSES)
    fig = figures.plot_st1(g, d, figures.fig7_notes(CLASSES, missing, 1.01))
    ax_c = fig.axes[2]
    styles = [ln.get_linestyle() for ln in ax_c.get_lines()]
    assert styles.count("-") == 3 and styles.count("--") == 3  # three classes, two subsets
    assert "Dashed: trials whose ST-1 fit is unambiguous (ambiguity_1 >= 1.01)" in fig.get_supxlabel()
    d0, missing0 = subset_densities(table, classes=CLASSES)
    fig0 = figures.plot_st1(g, d0, figures.fig7_notes(CLASSES, missing0, 1.01))
    assert [ln.get_linestyle() for ln in fig0.axes[2].get_lines()] == ["-"] * 3
    assert "Densities of unambiguous ST-1 fits not drawn: the decomposition table has no ambiguity_1" \
        in fig0.get_supxlabel()


# ------------------------------------------------ Fig. 5 at the study's own fit

def test_fig5_marks_the_chosen_n_at_the_decompositions_fit(table):
    # a lighter sweep search: its R^2 at the chosen N below the decomposition's
    sweeps = [table.assign(n_gaussians=n, r2_trial=table["r2_trial"] - 0.02 / n) for n in (2, 4, 6, 8)]
    s = figures.r2_vs_n_table(sweeps, chosen_n=6, study=table)
    assert list(s.columns) == list(figures.R2_VS_N_COLUMNS)
    assert list(zip(s["n_gaussians"], s["fit"])) == [(2, "sweep"), (4, "sweep"), (6, "sweep"),
                                                      (6, "decomposition"), (8, "sweep")]
    chosen = s[s["chosen"]]
    assert list(chosen["fit"]) == ["decomposition"]
    assert chosen["mean"].iloc[0] == pytest.approx(table["r2_trial"].mean())
    assert chosen["sd"].iloc[0] == pytest.approx(table["r2_trial"].std(ddof=1))
    # the figure circles the decomposition's value, not the sweep's
    fig = figures.plot_r2_vs_n(s, "Sweep: lighter")
    ax = fig.axes[0]
    circled = [ln for ln in ax.get_lines() if ln.get_markersize() == 16]
    assert len(circled) == 1 and circled[0].get_ydata()[0] == pytest.approx(table["r2_trial"].mean())
    texts = " ".join(t.get_text() for t in ax.texts)
    assert f"{table['r2_trial'].mean():.3f}" in texts and "chosen N = 6" in texts
    assert fig.get_supxlabel() == "Sweep: lighter"


def test_sweep_note_names_the_options_in_which_the_searches_differ():
    from actiondecomp.gaussians import FitOptions

    study = FitOptions.from_dict({}).to_dict()
    sweep = FitOptions.from_dict({"n_random_starts": 2, "n_polish": 1, "cohort_rounds": 0}).to_dict()
    note = figures.sweep_search_note(sweep, study)
    flat = " ".join(note.split())
    assert "lighter search" in flat and "n_polish 1 (study" in flat and "cohort_rounds 0 (study" in flat
    assert "n_random_starts 2 (study auto)" in flat  # None: the library's own choice
    assert all(len(line) <= 110 for line in note.splitlines())
    assert "decomposition's own search" in figures.sweep_search_note(study, study)


# ------------------------------------------------ Fig. 7 legible

def _drawn_boxes(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    with __import__("matplotlib").rc_context(rc_params("paper")):
        FigureCanvasAgg(fig).draw()
        return fig.canvas.get_renderer()


def test_fig7_legend_and_bandwidths_do_not_cover_each_other_or_the_curves(kde_table):
    d = class_densities(kde_table, classes=CLASSES)
    g = figures.st1_gaussians_table(kde_table, pd.Series(80, index=kde_table["trial_id"]), CLASSES)
    fig = figures.plot_st1(g, d)
    renderer = _drawn_boxes(fig)
    # the legend is the figure's, outside every axes
    assert not any(ax.get_legend() for ax in fig.axes) and len(fig.legends) == 1
    legend = fig.legends[0].get_window_extent(renderer)
    for ax in fig.axes:
        assert not legend.overlaps(ax.get_window_extent(renderer))
    # each density panel's bandwidths sit above its axes (its right title), clear of the legend
    bandwidths = [ax._right_title for ax in fig.axes if ax._right_title.get_text().startswith("h = ")]
    assert len(bandwidths) == 12
    for text in bandwidths:
        box = text.get_window_extent(renderer)
        assert not box.overlaps(legend)
        assert box.y0 >= text.axes.get_window_extent(renderer).y1 - 1


def test_fig7_footer_fits_the_figure_and_strips_have_no_density_scale():
    # 6 trials a class: every class a strip of values, no kernel density
    small = fake_table(n_per_pop=2)
    d = class_densities(small, classes=CLASSES)
    g = figures.st1_gaussians_table(small, pd.Series(80, index=small["trial_id"]), CLASSES)
    notes = figures.fig7_notes(CLASSES, {}, densities=d)
    fig = figures.plot_st1(g, d, notes)
    renderer = _drawn_boxes(fig)
    page = fig.bbox
    footer = fig._supxlabel.get_window_extent(renderer)
    assert footer.x0 >= page.x0 and footer.x1 <= page.x1 and footer.y0 >= page.y0, (footer, page)
    assert "strip of the values" in " ".join(fig.get_supxlabel().split())
    for ax in fig.axes[1::3] + fig.axes[2::3]:
        assert ax.get_ylabel() == "values (strip)" and len(ax.get_yticks()) == 0
