"""Every study's table as Parquet equals its CSV (and worst.parquet equals worst.json's
followers), read with pyarrow as a user would: the same columns in the same order, the same rows,
numbers as numbers (exactly: the CSV's shortest round-trip decimals read back to the same
doubles), nulls where the CSV has an empty field, and the column types a reader expects."""

from __future__ import annotations

import csv
import json
import math
import os
import pathlib
import subprocess

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))
DESIGNER = pathlib.Path(os.environ.get("DESIGNER", ROOT / "target" / "release" / "designer"))
FMU = pathlib.Path(os.environ.get("FORMATION_FMU", ROOT / "target" / "fmu" / "FormationFollower.fmu"))


def run(*args: str) -> None:
    for p in (TESTBENCH, DESIGNER, FMU):
        if not p.is_file():
            pytest.fail(f"{p} is missing: run `make fmu` (it builds the binaries and packs the FMU)")
    subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def studies(tmp_path_factory) -> pathlib.Path:
    d = tmp_path_factory.mktemp("studies")
    tb = (TESTBENCH,)
    fmu = ("--fmu", FMU, "--plant", "unicycle")
    run(*tb, "sweep", "models/example2.toml", "--seeds", "6", *fmu, "--out", d / "sweep")
    run(*tb, "platoon", "models/platoon.toml", "--seeds", "2", *fmu, "--out", d / "platoon")
    run(DESIGNER, "design", "models/example2.design.toml", "-o", d / "example2.gains.json")
    run(*tb, "sweep-gains", "models/example2.toml", "--gains", d / "example2.gains.json",
        "--seeds", "2", *fmu, "--out", d / "gains")
    run(*tb, "worst", "models/example2.toml", *fmu, "--out", d / "worst")
    return d


def csv_value(text: str, arrow_type: pa.DataType):
    """A CSV field as the value its Parquet column holds (empty: null)."""
    if text == "":
        return None
    if pa.types.is_floating(arrow_type):
        return float(text)
    if pa.types.is_integer(arrow_type):
        return int(text)
    if pa.types.is_boolean(arrow_type):
        assert text in ("true", "false"), text
        return text == "true"
    return text


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


@pytest.mark.parametrize(
    "folder, name",
    [("sweep", "sweep"), ("platoon", "platoon_study"), ("gains", "gains_sweep")],
)
def test_parquet_equals_its_csv(studies, folder, name):
    table = pq.read_table(studies / folder / f"{name}.parquet")
    with open(studies / folder / f"{name}.csv", newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames
        rows = list(reader)
    assert table.column_names == header
    assert table.num_rows == len(rows) > 0
    for col in header:
        t = table.schema.field(col).type
        values = table.column(col).to_pylist()
        expected = [csv_value(r[col], t) for r in rows]
        bad = [(i, e, v) for i, (e, v) in enumerate(zip(expected, values)) if not same(e, v)]
        assert not bad, f"{name}.{col}: (row, csv, parquet) {bad[:3]}"


def test_the_columns_are_typed(studies):
    s = pq.read_table(studies / "sweep" / "sweep.parquet").schema
    assert s.field("index").type == pa.int64() and not s.field("index").nullable
    assert s.field("seed").type == pa.int64()
    assert s.field("follower").type == pa.string()
    assert s.field("e_p_ss").type == pa.float64() and s.field("e_p_ss").nullable
    assert s.field("holds").type == pa.bool_()
    assert s.field("collisions").type == pa.int64()


def test_worst_parquet_equals_worst_json(studies):
    followers = json.loads((studies / "worst" / "worst.json").read_text())["followers"]
    rows = pq.read_table(studies / "worst" / "worst.parquet").to_pylist()
    assert len(rows) == len(followers) > 0
    channels = ("px", "py", "vx", "vy")
    for row, f in zip(rows, followers):
        flat = dict(f)
        for side in ("lo", "hi"):
            for ch, v in zip(channels, flat.pop(f"noise_{side}")):
                flat[f"noise_{side}_{ch}"] = v
        assert set(row) == set(flat)
        for k, v in flat.items():
            assert same(row[k], v), (k, row[k], v)
