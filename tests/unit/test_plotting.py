"""The one figure saver, actiondecomp.plotting.save_figure (atomic, reproducible bytes, one place for figure
metadata), and its styles."""

from __future__ import annotations

import sys

import pytest

from actiondecomp.plotting import FIGURE_METADATA, STYLES, rc_params, save_figure


def _figure(title="t"):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1, 2], [1, 3, 2], "o-")
    ax.set_title(title)
    return fig


def test_same_figure_gives_the_same_bytes(tmp_path):
    # two builds of one figure, saved at different moments: identical files
    # (no date, no software version, a fixed SVG hash salt instead of random ids)
    for d in ("a", "b"):
        save_figure(_figure(), tmp_path / d / "f.png", tmp_path / d / "f.svg", tmp_path / d / "f.pdf")
    for name in ("f.png", "f.svg", "f.pdf"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    png = (tmp_path / "a" / "f.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and b"Software" not in png
    svg = (tmp_path / "a" / "f.svg").read_text()
    assert "<dc:date>" not in svg and "Matplotlib v" not in svg
    assert b"CreationDate" not in (tmp_path / "a" / "f.pdf").read_bytes()
    # one figure to two PNGs in one call: the same bytes too
    save_figure(_figure(), tmp_path / "c1.png", tmp_path / "c2.png")
    assert (tmp_path / "c1.png").read_bytes() == (tmp_path / "c2.png").read_bytes()


def test_dpi_applies_to_png(tmp_path):
    save_figure(_figure(), tmp_path / "lo.png", dpi=50)
    save_figure(_figure(), tmp_path / "hi.png", dpi=200)
    assert len((tmp_path / "lo.png").read_bytes()) < len((tmp_path / "hi.png").read_bytes())


def test_error_while_drawing_leaves_no_file(tmp_path):
    fig = _figure()
    fig.text(0.5, 0.5, r"$\frac{$")  # mathtext that fails to parse when drawn
    with pytest.raises(ValueError):
        save_figure(fig, tmp_path / "f.svg", tmp_path / "f.png")  # the SVG writer streams as it draws
    assert list(tmp_path.iterdir()) == []


def test_error_in_a_later_output_leaves_no_earlier_one(tmp_path):
    # the PNG is drawn, then the SVG fails: neither file, nor a temporary one, remains
    fig = _figure()
    calls = []
    savefig = fig.savefig

    def failing_second(path, **kw):
        calls.append(path)
        if len(calls) == 2:
            raise OSError("disk full")
        return savefig(path, **kw)

    fig.savefig = failing_second
    with pytest.raises(OSError, match="disk full"):
        save_figure(fig, tmp_path / "f.png", tmp_path / "f.svg")
    assert len(calls) == 2 and list(tmp_path.iterdir()) == []


def test_unsupported_format_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="unsupported figure format"):
        save_figure(_figure(), tmp_path / "f.png", tmp_path / "f.jpg")
    assert list(tmp_path.iterdir()) == []
    assert set(FIGURE_METADATA) == {".png", ".svg", ".pdf"}


def test_existing_file_is_replaced_only_on_success(tmp_path):
    target = tmp_path / "f.svg"
    target.write_bytes(b"old")
    fig = _figure()
    fig.text(0.5, 0.5, r"$\frac{$")
    with pytest.raises(ValueError):
        save_figure(fig, target)
    assert target.read_bytes() == b"old"
    save_figure(_figure(), target)
    assert b"<svg" in target.read_bytes() and sorted(tmp_path.iterdir()) == [target]


def test_pyplot_figure_is_closed(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1])
    assert plt.fignum_exists(fig.number)
    save_figure(fig, tmp_path / "f.png")
    assert not plt.fignum_exists(fig.number)
    assert "matplotlib.pyplot" in sys.modules


def test_every_style_is_the_base_and_its_own_settings():
    for name, settings in STYLES.items():
        rc = rc_params(name)
        assert rc["svg.fonttype"] == "path"
        assert rc["svg.hashsalt"] == settings.get("svg.hashsalt", "actiondecomp"), name
        assert rc["axes.grid"] is True  # seaborn's whitegrid
    assert rc_params(None) == {"svg.hashsalt": "actiondecomp", "svg.fonttype": "path"}
    with pytest.raises(ValueError, match="style must be one of 'paper'"):
        rc_params("poster")


def test_the_style_is_in_force_while_saving(tmp_path):
    # the SVG's ids come from the salt of the style named when saving
    save_figure(_figure(), tmp_path / "paper.svg", style="paper")
    save_figure(_figure(), tmp_path / "base.svg")
    assert (tmp_path / "paper.svg").read_bytes() != (tmp_path / "base.svg").read_bytes()
