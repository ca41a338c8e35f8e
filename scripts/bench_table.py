#!/usr/bin/env python3
"""Prints the medians of criterion benchmarks (target/criterion/**/new/estimates.json) as a table.

usage: bench_table.py [FILTER...]   (benchmark ids containing any FILTER; all when none)
"""
import json
import pathlib
import sys


def fmt(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3f} {unit}"
    return f"{ns:.1f} ns"


def main() -> None:
    root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion"
    filters = sys.argv[1:]
    rows = []
    for est in sorted(root.glob("**/new/estimates.json")):
        bench_id = str(est.parent.parent.relative_to(root))
        if filters and not any(f in bench_id for f in filters):
            continue
        data = json.loads(est.read_text())
        med = data["median"]
        rows.append((bench_id, med["point_estimate"], med["confidence_interval"]))
    if not rows:
        print("no criterion results found under target/criterion (run cargo bench first)")
        return
    width = max(len(r[0]) for r in rows)
    print(f"{'benchmark':<{width}}  {'median':>12}  {'95% CI of the median':>26}")
    for bench_id, med, ci in rows:
        print(f"{bench_id:<{width}}  {fmt(med):>12}  {fmt(ci['lower_bound']):>12} .. {fmt(ci['upper_bound']):<12}")


if __name__ == "__main__":
    main()
