"""What every section of the report uses: :class:`Section`, the shipped thesis cases, quiet runs, mean powers."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

from ...cases import EXAMPLES, Case, load_case
from ...dynamics.run import NotSettledWarning

__all__ = [
    "Section",
    "examples_dir",
    "thesis_case",
    "quiet",
    "mean_excitation_power",
    "mean_excitation_power_per_period",
    "mean_absorbed_power",
]


def examples_dir() -> Path:
    """The folder of the shipped cases (package data, :data:`wavegrity.cases.EXAMPLES`).

    Returns
    -------
    pathlib.Path
        The folder holding ``thesis_heave.toml``, ``thesis_tensegrity.toml`` and the other examples.

    Raises
    ------
    FileNotFoundError
        When the thesis cases are missing from the installation.
    """
    if not (EXAMPLES / "thesis_heave.toml").exists():
        raise FileNotFoundError(f"the shipped thesis cases are not found in {EXAMPLES}; reinstall wavegrity")
    return EXAMPLES


def thesis_case(name: str, overrides: dict | None = None) -> Case:
    """A shipped case (``thesis_heave``, ``thesis_tensegrity``, ``bem_heave``, ...), with overrides.

    Parameters
    ----------
    name : str
        The case's file name in :func:`examples_dir`, without ``.toml``.
    overrides : dict, optional
        ``{"section.key": value}``, values in the case file's SI units (e.g.
        ``{"simulation.duration": 12.0}`` [s]).

    Returns
    -------
    wavegrity.cases.Case
        The validated case.
    """
    return load_case(examples_dir() / f"{name}.toml", overrides or {})


@dataclass
class Section:
    """One section of the report: prose (Markdown), optional comparison rows, figures (names of PNG files).

    Attributes
    ----------
    key : str
        Anchor of the section and stem of its CSVs (``<key>.csv``, ``<key>_table.csv``).
    title : str
        Heading.
    text : str
        Prose, Markdown.
    rows : list of dict, optional
        Comparison rows (:func:`wavegrity.studies.comparison.compare`), written to ``<key>.csv``.
    figures : list of str
        Names of the figures (PNG or GIF files in the output folder, without extension).
    after : str
        Unused by the templates; kept for callers that set it.
    table : list of dict, optional
        Free-form rows (any columns), written to ``<key>_table.csv``.
    matrix : dict, optional
        A table laid out as in the thesis (Table 3-2), shown in place of the rows.
    show_rows : bool
        Show the comparison rows in the report (they always go to ``<key>.csv``).
    """

    key: str
    title: str
    text: str = ""
    rows: list[dict] | None = None
    figures: list[str] = field(default_factory=list)
    after: str = ""
    table: list[dict] | None = None  # free-form rows (any columns), written to <key>_table.csv
    matrix: dict | None = None  # a table laid out as in the thesis (Table 3-2), shown in place of the rows
    show_rows: bool = True  # show the comparison rows in the report (they always go to <key>.csv)


def quiet(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with :class:`~wavegrity.dynamics.run.NotSettledWarning` silenced.

    The report states in its text which runs have not settled; the warning would only repeat it.

    Parameters
    ----------
    fn : callable
        A run of the dynamics layer (``simulate``, ``sweep``, ``optimize_pto``).
    *args, **kwargs
        Passed to ``fn``.

    Returns
    -------
    object
        What ``fn`` returns.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)
        return fn(*args, **kwargs)


def mean_excitation_power(ds):
    """Mean power of the wave forces of a run or sweep (4-2).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of ``simulate`` or ``sweep``.

    Returns
    -------
    xarray.DataArray
        ``ds["mean_excitation_power"]`` [W], over the last full wave period.
    """
    return ds["mean_excitation_power"]


def mean_excitation_power_per_period(ds):
    """Mean power of the wave forces in each wave period (4-2).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of ``simulate``.

    Returns
    -------
    xarray.DataArray
        ``ds["mean_excitation_power_per_period"]`` [W], over ``period_index``.
    """
    return ds["mean_excitation_power_per_period"]


def mean_absorbed_power(r) -> float:
    """Mean absorbed (PTO) power of an optimal-PTO result.

    Parameters
    ----------
    r : object
        A result of :func:`wavegrity.harvest.optimize_pto` (anything with ``mean_absorbed_power``).

    Returns
    -------
    float
        The mean power absorbed by the PTO [W].
    """
    return float(r.mean_absorbed_power)
