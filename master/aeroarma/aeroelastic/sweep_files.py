"""The files of a density sweep that `flutter` and `sweep` both write (docs/results.md): sweep.csv,
rewritten as each density finishes, root_locus.csv and the result JSON. Their plots are
plots.flutter.sweep_plots."""

from __future__ import annotations

import csv
from pathlib import Path

from ..atomic import atomic_open, write_csv, write_json
from .flutter import SWEEP_HEADER

__all__ = ["sweep_csv_writer", "write_sweep_results", "write_locus"]


def sweep_csv_writer(out_dir: Path):
    """A callback that adds a row to out_dir/sweep.csv and rewrites it (atomically) as each density
    finishes; the rows by method (in the order they first came) and density, however they arrive
    (points finish in any order on an executor's workers).

    Parameters
    ----------
    out_dir : Path
        The run's folder.
    """
    rows: list = []
    methods: list = []

    def on_row(row):
        if row[0] not in methods:
            methods.append(row[0])
        rows.append(row)
        rows.sort(key=lambda r: (methods.index(r[0]), r[1]))
        write_csv(out_dir / "sweep.csv", SWEEP_HEADER((len(row) - 2) // 2), rows)
    return on_row


def write_sweep_results(out_dir: Path, name: str, result: dict, locus_densities, locus) -> None:
    """root_locus.csv and the result JSON of a sweep.

    Parameters
    ----------
    out_dir : Path
        The run's folder.
    name : str
        The JSON's file name (flutter.json, sweep.json).
    result : dict
        Its content.
    locus_densities, locus : sequence
        The densities of the root locus and the roots of G_sa at each.
    """
    write_locus(out_dir / "root_locus.csv", locus_densities, locus)
    write_json(out_dir / name, result)


def write_locus(path: Path, densities, roots) -> None:
    """root_locus.csv: each root (real, imaginary) of G_sa at each density, atomically.

    Parameters
    ----------
    path : Path
        The file.
    densities, roots : sequence
        The densities, and the roots at each.
    """
    with atomic_open(path, newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["density", "root", "real", "imag"])
        for rho, row in zip(densities, roots):
            for j, z in enumerate(row):
                writer.writerow([f"{rho:.9g}", j, f"{z.real:.15g}", f"{z.imag:.15g}"])
