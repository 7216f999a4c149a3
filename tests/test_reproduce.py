"""`wavegrity reproduce --quick`, end to end: files, rows, notes, figures."""

import csv
import re

import pytest
from _quick_report import quick_report

FIGURES = ["2-4", "3-4", "3-5", "3-6", "4-2", "4-3", "4-4", "4-5", "4-6", "4-7", "4-8", "4-9A", "4-9B"]

# Every table and number the issue names, by CSV and (published value, unit).
REQUIRED = {
    "section_2_5.csv": [
        ("14.0367", "m"),
        ("0.4476", "rad/m"),
        ("4.6789", "m/s"),
        ("2.0944", "rad/s"),
        ("70.8471", "kJ/m"),
        ("11.8078", "kW/m"),
    ],
    "section_4_2_1.csv": [
        ("56.1081", "m"),
        ("0.112", "rad/m"),
        ("9.3514", "m/s"),
        ("1.0472", "rad/s"),
        ("2.125", "kW/m"),
    ],
    "table_3_2.csv": [
        ("3.4482", "m"),
        ("5.0155", "m"),
        ("30.2969", "deg"),
        ("5.1428", "m"),
        ("4.4267", "m"),
        ("39.3445", "deg"),
    ],
    "table_4_1.csv": [
        ("515.0", "kg"),
        ("1090.0", "kg"),
        ("2040.0", "N·s/m"),
        ("695.09", "N·s/m"),
        ("11900.0", "N"),
        ("3.55", "rad/s"),
        ("0.209", "rad"),
        ("0.6327", "m"),
    ],
    "table_4_2.csv": [
        ("50.56", "kg"),
        ("240.45", "kg·m²"),
        ("182.4", "kg·m²"),
        ("7150.0", "N·m/rad"),
        ("4.32", "m"),
        ("679.24", "N·m·s/rad"),
        ("6.95", "N·s/m"),
        ("445.0", "N·m"),
    ],
    "power_results.csv": [
        ("0.82", "kW"),
        ("38.6", "%"),
        ("1.3", "kW"),
        ("0.6231", "kW"),
        ("29.31", "%"),
        ("1.5", "kW"),
        ("9.29", "points of P"),
    ],
}


#: With `make test`'s two pytest-xdist workers, this module and the other user of the quick report
#: are one work unit, so the report is built once (tests/_quick_report.py; tests/conftest.py).
pytestmark = pytest.mark.xdist_group("quick_report")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return quick_report(tmp_path_factory)  # one build per session, shared with test_report.py


def read(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_every_required_row_is_present(report):
    for name, wanted in REQUIRED.items():
        rows = read(report / name)
        assert rows, name
        assert list(rows[0].keys()) == [
            "quantity",
            "symbol",
            "unit",
            "published",
            "computed",
            "relative_difference",
            "status",
            "note",
        ]
        have = {(r["published"], r["unit"]) for r in rows}
        for item in wanted:
            assert item in have, (name, item)


def test_no_differs_row_without_a_note_and_statuses_valid(report):
    rows = read(report / "all_numbers.csv")
    assert len(rows) > 60
    for r in rows:
        assert r["status"] in ("match", "differs", "computed")
        if r["status"] == "differs":
            assert r["note"].strip(), r["quantity"]
        assert r["computed"] not in ("", "nan", "inf")
    # Published-value rows whose status was decided by rounding: matches exist and so do differences.
    assert sum(r["status"] == "match" for r in rows) > 40
    assert any(r["status"] == "differs" and r["published"] == "0.6327" for r in rows)


def test_figures_exist_and_are_not_empty(report):
    for fig in FIGURES:
        p = report / f"figure_{fig}.png"
        assert p.exists() and p.stat().st_size > 10_000, fig
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_html_is_self_contained_and_markdown_twin(report):
    page = (report / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= len(FIGURES)
    assert not re.search(r"(src|href)=['\"]?(https?:)?//", page)
    assert "Consistency audit" in page
    md = (report / "report.md").read_text()
    for fig in FIGURES:
        assert f"(figure_{fig}.png)" in md
    assert "does not hold" in md  # the audit states whether the inference of §4.3 holds


def test_absorbed_power_section(report):
    rows = read(report / "absorbed_power.csv")
    names = " ".join(r["quantity"] for r in rows)
    assert "heaving float (b_pz): mean absorbed power" in names and "one damping per generator" in names
    assert "Budal" in names
    assert (report / "absorbed_power_vs_damping.png").stat().st_size > 10_000
    md = (report / "report.md").read_text()
    assert md.index("Consistency audit") < md.index("§4.5 redone on absorbed power")


def test_audit_rows(report):
    rows = read(report / "audit.csv")
    names = " ".join(r["quantity"] for r in rows)
    assert "quadratic drag" in names and "own amplitude" in names and "b_vx" in " ".join(r["symbol"] for r in rows)
