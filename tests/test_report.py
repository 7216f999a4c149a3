"""The reproduction report as a document, checked in Debian's headless Chromium through Playwright
(as tests/test_explore.py does): the page renders without console errors, every image loads, the
table of contents resolves, the CSV links point at files beside the report, Table 3-2 is the
thesis's matrix, and the legends of the figures stay readable at the page's width. The screenshot
is written to tests/artifacts/report.png."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from _browser import ARTIFACTS, CHROMIUM, CHROMIUM_ARGS
from _quick_report import quick_report

from wavegrity.plots.dynamics import run_figures
from wavegrity.plots.mechanism import figure_3_5, figure_3_6
from wavegrity.studies.mechanism_examples import TABLE_3_2_FRAME, circle_example

PAGE_WIDTH_PX = 1100  # the report's text column (body max-width, content box)


#: With `make test`'s two pytest-xdist workers, this module and the other user of the quick report
#: are one work unit, so the report is built once (tests/_quick_report.py; tests/conftest.py).
pytestmark = pytest.mark.xdist_group("quick_report")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return quick_report(tmp_path_factory)


@pytest.fixture(scope="module")
def loaded(report):
    """The report opened in Chromium: console messages, page errors, and the facts the tests read."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is absent: run `make chromium` (Debian's chromium package) to run the browser tests")
    from playwright.sync_api import sync_playwright

    messages, errors = [], []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.on("console", lambda m: messages.append((m.type, m.text)))
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto((report / "report.html").as_uri(), wait_until="load")
            page.evaluate(
                "() => Promise.all([...document.images].map(i => { i.loading = 'eager'; return i.decode().catch(() => null); }))"
            )
            images = page.evaluate(
                "() => [...document.images].map(i => ({alt: i.alt, complete: i.complete, w: i.naturalWidth, h: i.naturalHeight, shown: i.getBoundingClientRect().width}))"
            )
            toc = page.evaluate(
                "() => [...document.querySelectorAll('nav#contents a')].map(a => a.getAttribute('href'))"
            )
            targets = page.evaluate("(ids) => ids.map(id => !!document.getElementById(id))", [h[1:] for h in toc])
            csv_links = page.evaluate(
                "() => [...document.querySelectorAll('a[href$=\".csv\"]')].map(a => a.getAttribute('href'))"
            )
            viewport = page.evaluate("() => document.querySelector('meta[name=viewport]')?.content")
            title = page.evaluate(
                "() => document.querySelector('h1').textContent + ' ' + document.querySelector('header').textContent"
            )
            matrix = page.evaluate(
                "() => { const t = document.querySelector('#table_3_2 table.matrix'); return t ? {head: [...t.querySelectorAll('thead tr')].map(r => [...r.cells].map(c => c.textContent.trim())), rows: [...t.querySelectorAll('tbody tr')].map(r => [...r.cells].map(c => c.textContent.trim()))} : null; }"
            )
            footer = page.evaluate(
                "() => Object.fromEntries([...document.querySelectorAll('footer dt')].map(dt => [dt.textContent, dt.nextElementSibling.textContent]))"
            )
            captions = page.evaluate(
                "() => [...document.querySelectorAll('figure figcaption')].map(c => c.textContent)"
            )
            page.click("nav#contents a[href='#absorbed_power']")
            jumped = page.evaluate(
                "() => Math.abs(document.getElementById('absorbed_power').getBoundingClientRect().top) < 5"
            )
            page.evaluate("() => window.scrollTo(0, 0)")
            ARTIFACTS.mkdir(exist_ok=True)
            shot = ARTIFACTS / "report.png"
            page.screenshot(path=str(shot), full_page=False)
            narrow = browser.new_page(viewport={"width": 400, "height": 800})
            narrow.goto((report / "report.html").as_uri(), wait_until="load")
            overflow = narrow.evaluate(
                "() => document.documentElement.scrollWidth - document.documentElement.clientWidth"
            )
        finally:
            browser.close()
    return dict(
        messages=messages,
        errors=errors,
        images=images,
        toc=toc,
        targets=targets,
        csv_links=csv_links,
        viewport=viewport,
        title=title,
        matrix=matrix,
        footer=footer,
        captions=captions,
        jumped=jumped,
        shot=shot,
        overflow=overflow,
    )


def test_page_loads_without_console_errors_and_screenshot_taken(loaded):
    assert loaded["errors"] == []
    assert [m for m in loaded["messages"] if m[0] in ("error", "warning")] == []
    assert loaded["shot"].exists() and loaded["shot"].stat().st_size > 20_000
    assert loaded["viewport"] == "width=device-width, initial-scale=1"
    assert loaded["overflow"] <= 0  # no sideways scrolling of the page on a phone (wide tables scroll in their own box)


def test_every_image_loads(loaded):
    imgs = loaded["images"]
    assert len(imgs) >= 17  # 13 thesis figures, audit, absorbed power, BEM, animation
    for im in imgs:
        assert im["complete"] and im["w"] > 0 and im["h"] > 0, im["alt"]
        assert im["shown"] <= PAGE_WIDTH_PX + 2, im["alt"]  # + its 1-px border
    assert any(im["alt"].startswith("Animation.") for im in imgs)


def test_table_of_contents_resolves(loaded):
    toc = loaded["toc"]
    assert len(toc) >= 12 and all(h.startswith("#") for h in toc)
    assert all(loaded["targets"]), [h for h, ok in zip(toc, loaded["targets"]) if not ok]
    assert loaded["jumped"]


def test_csv_links_point_at_files(loaded, report):
    links = set(loaded["csv_links"])
    assert {
        "table_3_2.csv",
        "power_results.csv",
        "absorbed_power.csv",
        "all_numbers.csv",
        "thesis_vs_bem_table.csv",
    } <= links
    for href in links:
        assert (report / href).is_file(), href


def test_captions_say_what_and_which_thesis_figure(loaded):
    caps = loaded["captions"]
    assert not any(re.fullmatch(r"\s*[\w-]+\.png\s*", c) for c in caps)
    for number in ("2-4", "3-4", "3-5", "3-6", "4-2", "4-3", "4-4", "4-5", "4-6", "4-7", "4-8", "4-9A", "4-9B"):
        cap = next(c for c in caps if c.startswith(f"Figure {number}."))
        assert f"thesis's Figure {number[:3]}" in cap and len(cap) > 80, cap
    assert sum("No counterpart in the thesis" in c or "no counterpart in the thesis" in c for c in caps) >= 4


def test_title_has_no_literal_markdown_and_footer_has_provenance(loaded):
    assert "*" not in loaded["title"]
    foot = loaded["footer"]
    assert set(foot) >= {"wavegrity", "commit", "date", "machine", "input cases"}
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", foot["wavegrity"])
    assert re.match(r"([0-9a-f]{12}|unknown)", foot["commit"])
    assert re.match(r"\d{4}-\d{2}-\d{2}", foot["date"])
    assert "thesis_tensegrity.toml (sha256 " in foot["input cases"] and "thesis_heave.toml" in foot["input cases"]


def test_table_3_2_is_the_thesis_matrix(loaded, report):
    m = loaded["matrix"]
    assert m is not None
    assert m["head"][0] == ["Original path", "Reverse kinematics", "Forward kinematics"]
    assert m["head"][1] == [
        "xmd (m)",
        "zmd (m)",
        "φd (deg)",
        "1S2 (m)",
        "4S5 (m)",
        "0θ1 (deg)",
        "xm (m)",
        "zm (m)",
        "φ (deg)",
    ]
    assert len(m["rows"]) == 5 and all(len(r) == 9 for r in m["rows"])
    assert m["rows"][0][:6] == ["1.50", "2.00", "170", "3.4482", "5.0155", "30.2969"]  # thesis Table 3-2, first row
    assert m["rows"][4][3:6] == ["5.1428", "4.4267", "39.3445"]
    assert "point 1: generator 1S2" not in (report / "report.html").read_text()  # not the 30-row list
    assert "| Original path: xmd (m) |" in (report / "report.md").read_text()


def test_markdown_twin_has_contents_captions_and_provenance(report):
    md = (report / "report.md").read_text()
    assert "## Contents" in md and "(#absorbed_power)" in md and '<a id="absorbed_power"></a>' in md
    assert "*Figure 4-8.* Tensegrity" in md and "(animation_tensegrity.gif)" in md
    assert "- **commit:**" in md and "[`absorbed_power.csv`](absorbed_power.csv)" in md


def test_absorbed_power_optima_on_their_curves_and_in_the_legend(report):
    import csv

    rows = {r["quantity"]: r for r in csv.DictReader(open(report / "absorbed_power.csv"))}
    per_gen = rows["tensegrity, one damping per generator: optimal PTO damping"]["note"]
    c2, c5 = (float(v) for v in per_gen.split(" N·s/m")[0].split(" / "))
    at_bound = any(abs(np.log(v / b)) < 1e-3 for v in (c2, c5) for b in (10.0, 2.0e5))
    assert ("AT SEARCH BOUND" in per_gen) == at_bound  # flagged exactly when it sits at a bound
    page = (report / "report.html").read_text()
    assert ("optimum at the search bound" in page) == (
        at_bound or "AT SEARCH BOUND" in rows["heaving float (b_pz): optimal PTO damping"]["note"]
    )


def test_absorbed_figure_markers_lie_on_their_curves():
    """The figure's own construction: a marker at the optimum of a refined search sits on the drawn line."""
    from types import SimpleNamespace

    from wavegrity.studies.reproduce.optimal_pto import absorbed_figure

    grid = np.geomspace(10, 2e5, 9)
    curve = 1000 * np.exp(-(np.log(grid / 3000) ** 2))
    bounds = SimpleNamespace(budal=900.0)
    res = {
        k: SimpleNamespace(
            curve_damping=grid,
            curve_power=curve * s,
            optimal_damping=3000.0,
            mean_power=1000.0 * s,
            mean_absorbed_power=1000.0 * s,
            bounds=bounds,
        )
        for k, s in (("heave", 1.0), ("tensegrity", 0.8))
    }
    res["tensegrity_per_generator"] = SimpleNamespace(
        optimal_damping=[2000.0, 2e5], mean_power=850.0, mean_absorbed_power=850.0, bounds=bounds
    )
    fig = absorbed_figure(res, {"heave": "heave", "tensegrity": "tens", "tensegrity_per_generator": "per gen"})
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    for label, power in (("heave", 1000.0), ("tens", 800.0)):
        x, y = lines[label].get_data()
        assert np.interp(3000.0, x, y) == pytest.approx(power)  # the optimum is a vertex of its curve
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert sum(t.startswith("optimum: 3000 N·s/m") for t in legend) == 2
    assert any("per gen" in t and "(at the search bound)" in t for t in legend)


def _legend_px(fig) -> float:
    """Smallest legend font of ``fig`` in CSS pixels when its PNG (150 dpi) is shown at most the page's width."""
    width_px = fig.get_figwidth() * 150
    scale = min(1.0, PAGE_WIDTH_PX / width_px)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    sizes = [t.get_fontsize() for lg in legends for t in lg.get_texts()]
    return min(sizes) * 150 / 72 * scale


def test_legends_readable_at_the_page_width():
    from wavegrity.cases import load_case
    from wavegrity.dynamics.run import simulate
    from wavegrity.studies.reproduce.common import examples_dir

    circle = circle_example()
    figs = {"figure_3-5": figure_3_5(circle, TABLE_3_2_FRAME), "figure_3-6": figure_3_6(circle)}
    for name in ("thesis_heave", "thesis_tensegrity"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a 6-s run has not settled, and says so
            ds = simulate(load_case(examples_dir() / f"{name}.toml", {"simulation.duration": 6.0}))
        figs.update(run_figures(ds, 6.0))
    for name, fig in figs.items():
        if any(ax.get_legend() for ax in fig.axes):
            assert _legend_px(fig) >= 10.0, (name, _legend_px(fig))


def test_figure_4_8_draws_the_free_lengths():
    from wavegrity.cases import load_case
    from wavegrity.dynamics.run import simulate
    from wavegrity.studies.reproduce.common import examples_dir

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = simulate(load_case(examples_dir() / "thesis_tensegrity.toml", {"simulation.duration": 6.0}))
    fig = run_figures(ds, 6.0)["figure_4-8"]  # no free lengths given: fitted from the tie tensions
    labels = {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}
    for key in ("$L_{A0}$ = 4.32 m (free length)", "$L_{B0}$ = 4.32 m (free length)"):
        assert key in labels
        assert labels[key].get_ydata()[0] == pytest.approx(4.32, abs=1e-9)
