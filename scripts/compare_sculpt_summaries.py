#!/usr/bin/env python3
"""Compares `anamorph sculpt` summaries made under different Embree ISAs.

Usage: compare_sculpt_summaries.py OUT_DIR ISA [ISA ...]
OUT_DIR/ISA/EXAMPLE/summary.json must exist for every ISA and example. The first ISA
is the reference. Results must not depend on Embree's instruction set: every hit is
refined in double precision, so vertex counts agree to 0.01 % of the vertices,
agreement to 0.001, pixel errors to 0.01 px and E to 0.1 % (or 5 pixels) (the tolerances of the examples'
published figures). Exits 1 and names every difference otherwise.
"""
import json
import pathlib
import sys


def figures(summary):
    v = summary["verification"]
    a = summary["artifacts"]
    return {
        "vertices.mapped": (summary["vertices"]["mapped"], "count"),
        "vertices.failed": (summary["vertices"]["failed"], "count"),
        "verification.agreement": (v["agreement"], 1e-3),
        "verification.error_px_median": (v["error_px_median"], 1e-2),
        "verification.error_px_p95": (v["error_px_p95"], 1e-2),
        "artifacts.E": (a.get("E", 0.0), "relative"),
    }


def main():
    out = pathlib.Path(sys.argv[1])
    isas = sys.argv[2:]
    reference, others = isas[0], isas[1:]
    failures = []
    examples = sorted(p.name for p in (out / reference).iterdir() if p.is_dir())
    if not examples:
        sys.exit(f"compare: no sculpt outputs under {out / reference}")
    for example in examples:
        ref = json.loads((out / reference / example / "summary.json").read_text())
        total = ref["vertices"]["total"]
        ref_figures = figures(ref)
        for isa in others:
            got = figures(json.loads((out / isa / example / "summary.json").read_text()))
            for name, (value, tol) in ref_figures.items():
                other = got[name][0]
                if tol == "count":
                    bad = abs(other - value) > max(1, 1e-4 * total)
                elif tol == "relative":
                    bad = abs(other - value) > max(5.0, 1e-3 * abs(value))  # pixel counts
                else:
                    bad = abs(other - value) > tol
                if bad:
                    failures.append(f"{example}: {name} = {other} with Embree {isa}, {value} with {reference}")
        print(f"compare: {example}: same figures under Embree {', '.join(isas)}")
    if failures:
        print("compare: results depend on Embree's instruction set:", file=sys.stderr)
        for f in failures:
            print("  " + f, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
