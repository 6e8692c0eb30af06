#!/usr/bin/env python3
"""Prints docs/mill.md's tables of the sweep and of the closed chamber's grid study, in Markdown,
from the CSVs bench/mill_sweep.sh and bench/mill_grid_study.sh write, so that the page quotes
what the benches measured.

    bench/mill_tables.py [SWEEP_DIR] [GRID_DIR]   (default docs/bench/mill_sweep docs/bench/mill_grid)
"""
import csv
import math
import os
import sys


def sig(x, n=3):
    """x to n significant figures, without an exponent (1072, 53.6, 9.20)."""
    if x == 0 or not math.isfinite(x):
        return f"{x}"
    digits = max(0, n - 1 - int(math.floor(math.log10(abs(x)))))
    return f"{x:.{digits}f}"


def pct(x, digits=1, sign=False):
    return f"{100 * x:{'+' if sign else ''}.{digits}f} %"


def numbers(row, text):
    """The row's numeric columns as floats (the columns in `text` and empty ones left out)."""
    return {k: float(v) for k, v in row.items() if k not in text and v not in ("", "nan")}


def failed(label, row, columns):
    """The table row of a run that did not finish: its exit status, the other cells empty."""
    return f"| {label} | exit {row['exit']} |" + " |" * (columns - 3)


def sweep_table(path):
    rows = sorted(csv.DictReader(open(path)), key=lambda r: (float(r["rpm"]), float(r["throughput_kg_h"])))
    head = ("| rpm | kg/h | power [W] | state's tractions [W] | specific energy [kWh/t] | Np | balance residual | "
            "beyond the schemes' losses | heat withheld | beyond all booked losses | through empty | power's drift | "
            "ρ at the screen / ρ_cp (max, mean) | fed, passed [g] | residence time [s] | its spread σ [s] | "
            "tanks in series (τ/σ)² | wall [s] |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        if r["exit"] != "0":
            out.append(failed(f"{r['rpm']} | {r['throughput_kg_h']}", r, head.count("|") - 1))
            continue
        f = numbers(r, ("grid", "machine"))
        tau, sd = f["residence_time_s"], f["residence_time_std_s"]
        out.append(
            f"| {r['rpm']} | {r['throughput_kg_h']} | {f['power_W']:.0f} | {f['power_state_tractions_W']:.0f} | "
            f"{sig(f['specific_energy_kWh_t'])} | {f['power_number']:.2f} | {pct(f['energy_balance_residual'])} | "
            f"{pct(f['residual_beyond_scheme_losses'])} | {pct(f['heat_withheld'])} | {pct(f['residual_beyond_booked_losses'], 2)} | "
            f"{pct(f['partly_empty_work_share'])} | {pct(f['power_drift'], sign=True)} | "
            f"{f['screen_rho_max_over_rho_cp']:.2f}, {f['screen_rho_mean_over_rho_cp']:.2f} | "
            f"{1000 * f['mass_in_kg']:.2f}, {1000 * f['mass_out_kg']:.2f} | {tau:.0f} | {sd:.0f} | {(tau / sd) ** 2:.1f} | "
            f"{f['wall_s']:.0f} |")
    return "\n".join(out)


def grid_table(path):
    rows = [r for r in csv.DictReader(open(path))]
    head = ("| grid | h [mm] | power [W] | state's tractions [W] | residual | the schemes' losses: fluid's transport, beads', "
            "`cells_from_faces` | beyond them | heat withheld | beyond all booked losses | angular momentum residual | "
            "work through partly empty cells | drift of the power | wall [s] |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        if r["exit"] != "0":
            out.append(failed(f"{r['nr']} × {r['nz']} | {r['h_mm']}", r, head.count("|") - 1))
            continue
        f = numbers(r, ("machine",))
        out.append(
            f"| {r['nr']} × {r['nz']} | {r['h_mm']} | {f['power_W']:.1f} | {f['power_state_tractions_W']:.1f} | "
            f"{pct(f['energy_balance_residual'])} | {100 * f['loss_transport_fluid']:.2f}, {100 * f['loss_transport_beads']:.2f}, "
            f"{100 * f['loss_cells_from_faces']:.2f} % | {pct(f['residual_beyond_scheme_losses'])} | {pct(f['heat_withheld'], 2)} | "
            f"{pct(f['residual_beyond_booked_losses'], 2)} | {pct(f['angular_momentum_residual'], 2)} | "
            f"{pct(f['partly_empty_work_share'])} | {pct(f['power_drift'], sign=True)} | {f['wall_s']:.0f} |")
    return "\n".join(out)


def main():
    sweep = sys.argv[1] if len(sys.argv) > 1 else "docs/bench/mill_sweep"
    grid = sys.argv[2] if len(sys.argv) > 2 else "docs/bench/mill_grid"
    print(sweep_table(os.path.join(sweep, "mill_sweep.csv")))
    print()
    print(grid_table(os.path.join(grid, "mill_grid.csv")))


if __name__ == "__main__":
    main()
