#!/usr/bin/env python3
"""Check the CSV outputs of a tlsph run with nothing but the standard library.

Usage: check_csv.py OUT_DIR

Loads OUT_DIR/gauges.csv, energy.csv and final.csv with the csv module and
checks them against the run itself (case.toml, the case as run, and
summary.json):
  * gauges.csv: header `time` + the gauge names of the case, in order; one row
    per history_interval of the simulated time (when the mean step is shorter
    than the interval), time increasing from 0;
  * energy.csv: header time,kinetic,internal,total; as many rows as gauges.csv,
    total = kinetic + internal;
  * final.csv: header id,body,X,[Y,Z,]x,[y,z,]vx,[vy,vz,]stress_xx,pressure,
    plastic_strain,damage for the run's dimension; one row per particle of
    summary.json, ids 0..n-1, bodies named in the case, damage in [0, 1].
Every number must be finite. Prints one summary line on success; exits non-zero
with a message naming the file and the problem otherwise.
"""

import csv
import json
import math
import sys
import tomllib
from pathlib import Path


class CheckError(Exception):
    """A problem with the output, reported as one line."""


def read(path):
    """Header and rows of a CSV file."""
    if not path.is_file():
        raise CheckError(f"{path} does not exist")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise CheckError(f"{path} is empty")
    return rows[0], rows[1:]


def numbers(path, header, rows, skip=()):
    """The rows as floats (columns named in `skip` kept as text)."""
    out = []
    for n, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise CheckError(f"{path} line {n}: {len(row)} fields, header has {len(header)}")
        values = {}
        for name, text in zip(header, row):
            if name in skip:
                values[name] = text
                continue
            try:
                v = float(text)
            except ValueError:
                raise CheckError(f"{path} line {n}: `{name}` = {text!r} is not a number")
            if not math.isfinite(v):
                raise CheckError(f"{path} line {n}: `{name}` = {text} is not finite")
            values[name] = v
        out.append(values)
    return out


def expect_header(path, header, expected):
    if header != expected:
        raise CheckError(f"{path}: header {','.join(header)!r}, expected {','.join(expected)!r}")


def final_columns(d):
    axes = "xyz"[:d]
    return (
        ["id", "body"]
        + [a.upper() for a in axes]
        + list(axes)
        + [f"v{a}" for a in axes]
        + ["stress_xx", "pressure", "plastic_strain", "damage"]
    )


def check(out):
    case = tomllib.loads((out / "case.toml").read_text())
    summary = json.loads((out / "summary.json").read_text())
    d = summary["dimension"]
    if d != case["dimension"]:
        raise CheckError(f"summary.json dimension {d}, case.toml {case['dimension']}")

    path = out / "gauges.csv"
    header, rows = read(path)
    expect_header(path, header, ["time"] + [g["name"] for g in case.get("gauge", [])])
    gauges = numbers(path, header, rows)
    interval = case["output"]["history_interval"]
    t_end, steps = summary["simulated_time"], summary["steps"]
    expected = math.floor(t_end / interval * (1 + 1e-9)) + 1
    short_steps = steps > 0 and t_end / steps <= interval
    if (short_steps and len(gauges) != expected) or not 1 < len(gauges) <= expected:
        raise CheckError(
            f"{path}: {len(gauges)} rows, expected {expected} "
            f"({t_end:g} s at one row per {interval:g} s, plus t = 0)"
        )
    times = [r["time"] for r in gauges]
    if times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        raise CheckError(f"{path}: time does not increase from 0")

    path = out / "energy.csv"
    header, rows = read(path)
    expect_header(path, header, ["time", "kinetic", "internal", "total"])
    energy = numbers(path, header, rows)
    if len(energy) != len(gauges):
        raise CheckError(f"{path}: {len(energy)} rows, gauges.csv has {len(gauges)}")
    for n, r in enumerate(energy, start=2):
        if abs(r["kinetic"] + r["internal"] - r["total"]) > 1e-9 * max(abs(r["total"]), 1e-300):
            raise CheckError(f"{path} line {n}: total is not kinetic + internal")

    path = out / "final.csv"
    header, rows = read(path)
    expect_header(path, header, final_columns(d))
    final = numbers(path, header, rows, skip={"body"})
    if len(final) != summary["particles"]:
        raise CheckError(f"{path}: {len(final)} rows, summary.json has {summary['particles']} particles")
    if [r["id"] for r in final] != list(range(len(final))):
        raise CheckError(f"{path}: ids are not 0..{len(final) - 1} in order")
    bodies = {b["name"] for b in case["body"]}
    for n, r in enumerate(final, start=2):
        if r["body"] not in bodies:
            raise CheckError(f"{path} line {n}: body {r['body']!r} is not a body of the case")
        if not 0.0 <= r["damage"] <= 1.0:
            raise CheckError(f"{path} line {n}: damage {r['damage']} outside [0, 1]")
    return len(gauges), len(final)


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        rows, particles = check(Path(sys.argv[1]))
    except CheckError as e:
        print(f"csv check FAILED: {e}", file=sys.stderr)
        return 1
    except (KeyError, OSError, ValueError) as e:
        print(f"csv check FAILED: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    print(f"csv check: gauges.csv {rows} rows, final.csv {particles} particles")
    return 0


if __name__ == "__main__":
    sys.exit(main())
