"""`testbench run --mcap` writes run.mcap (docs/testbench.md#mcap-for-foxglove-and-rerun): read
back with the `mcap` package's reader, every channel is there with its schema and encodings,
each channel has one message per control step (per robot for /tf), the numeric channels hold
exactly trajectory.csv's doubles at each t_k (JSON and the CSV both print the shortest
round-trip decimal, so == is the test), the timestamps are t_k in ns, the scene's tubes have
summary.json's certified bound as their radius, and /contacts is summary.json's collisions.
Without --mcap the other outputs are the same bytes, and no run.mcap is left."""

import csv
import json
import math
import os
import pathlib
import subprocess
import tomllib

import pytest
from mcap.reader import make_reader

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = pathlib.Path(os.environ.get("FORMATION_FMU", ROOT / "target" / "fmu" / "FormationFollower.fmu"))
TESTBENCH = pathlib.Path(os.environ.get("TESTBENCH", ROOT / "target" / "release" / "testbench"))

PER_ROBOT = {
    "pose": "foxglove.PoseInFrame",
    "state": "testbench.State",
    "command": "testbench.Command",
    "error": "testbench.Error",
}
SHARED = {
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/contacts": "testbench.Contact",
}
STATE = ["t", "x", "y", "theta", "v", "vx", "vy", "omega"]
COMMAND = ["t", "a", "omega_cmd", "u1", "u2"]
FLAGS = ["limited", "v_guard", "wheel_sat"]
ERROR = ["t", "e_px", "e_py", "e_vx", "e_vy", "m_e_px", "m_e_py", "m_e_vx", "m_e_vy"]
# Rust's f64::hypot is the C library's hypot, Python's math.hypot its own algorithm: both are
# within an ulp of the exact value, so ||e_p|| is compared to 2 ulps.
HYPOT_RTOL = 4.5e-16
# sin and cos of theta / 2: the C library's in both (glibc), to 1e-15 in case another libm.
TRIG_ATOL = 1e-15


def run(scenario, out, *flags):
    for p, how in ((TESTBENCH, "cargo build --release -p testbench"), (FMU, "make fmu")):
        if not p.is_file():
            raise FileNotFoundError(f"{p} is missing: run `{how}` first")
    subprocess.run([str(TESTBENCH), "run", str(ROOT / "models" / f"{scenario}.toml"),
                    "--fmu", str(FMU), "--no-plots", "--out", str(out), *flags],
                   check=True, capture_output=True, text=True)
    rows = {}
    with open(out / "trajectory.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            rows.setdefault(r["robot"], []).append(r)
    return rows, json.loads((out / "summary.json").read_text())


def read_mcap(path):
    """(summary, {topic: [(log_time, publish_time, decoded JSON)]}) in log-time order."""
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        messages = {}
        for _schema, channel, m in reader.iter_messages(log_time_order=True):
            messages.setdefault(channel.topic, []).append(
                (m.log_time, m.publish_time, json.loads(m.data)))
    return summary, messages


def ns(t):
    return round(float(t) * 1e9)


def stamp(msg):
    return msg["timestamp"]["sec"] * 1_000_000_000 + msg["timestamp"]["nsec"]


@pytest.fixture(scope="module")
def example2(tmp_path_factory):
    out = tmp_path_factory.mktemp("mcap") / "example2"
    rows, summary = run("example2", out, "--mcap")
    return out, rows, summary, read_mcap(out / "run.mcap")


def test_every_channel_with_its_schema_and_count(example2):
    _out, rows, summary, (mc, _messages) = example2
    names = [r["name"] for r in summary["robots"]]
    steps = summary["steps"]
    expected = {f"/{n}/{k}": s for n in names for k, s in PER_ROBOT.items()} | SHARED
    topics = {c.topic: c for c in mc.channels.values()}
    assert set(topics) == set(expected)
    counts = mc.statistics.channel_message_counts
    for topic, schema_name in expected.items():
        c = topics[topic]
        schema = mc.schemas[c.schema_id]
        assert (schema.name, schema.encoding, c.message_encoding) == (
            schema_name, "jsonschema", "json"), topic
        assert json.loads(schema.data)["title"] == schema_name
        want = {"/tf": steps * len(names), "/contacts": len(summary["collisions"])}.get(
            topic, steps)
        assert counts.get(c.id, 0) == want, topic
    assert all(len(rows[n]) == steps for n in names)
    assert mc.statistics.message_start_time == 0
    assert mc.statistics.message_end_time == ns(rows[names[0]][-1]["t"])


def test_numeric_channels_equal_trajectory_csv(example2):
    _out, rows, summary, (_mc, messages) = example2
    bounds = {f["name"]: f["envelope"]["conditions"]["e_p_bound"] for f in summary["followers"]}
    for name, csv_rows in rows.items():
        state = messages[f"/{name}/state"]
        command = messages[f"/{name}/command"]
        error = messages[f"/{name}/error"]
        assert len(state) == len(command) == len(error) == len(csv_rows)
        for row, (ts, tp, s), (tc, _, c), (te, _, e) in zip(csv_rows, state, command, error):
            assert ts == tp == tc == te == ns(row["t"])
            assert [s[k] for k in STATE] == [float(row[k]) for k in STATE]
            assert [c[k] for k in COMMAND] == [float(row[k]) for k in COMMAND]
            assert [c[k] for k in FLAGS] == [int(row[k]) for k in FLAGS]
            assert [e[k] for k in ERROR] == [float(row[k]) for k in ERROR]
            e_px, e_py = float(row["e_px"]), float(row["e_py"])
            assert e["norm_e_p"] == pytest.approx(math.hypot(e_px, e_py), rel=HYPOT_RTOL, abs=0)
            assert (e["desired_x"], e["desired_y"]) == (
                float(row["x"]) - e_px, float(row["y"]) - e_py)
            assert e.get("bound") == bounds.get(name)


def test_poses_and_transforms_equal_trajectory_csv(example2):
    _out, rows, _summary, (_mc, messages) = example2
    names = list(rows)
    tf = messages["/tf"]
    assert len(tf) == len(names) * len(rows[names[0]])
    by_child = {}
    for log_time, _, m in tf:
        assert m["parent_frame_id"] == "world" and stamp(m) == log_time
        by_child.setdefault(m["child_frame_id"], []).append(m)
    assert set(by_child) == set(names)
    for name, csv_rows in rows.items():
        poses = messages[f"/{name}/pose"]
        for row, (log_time, _, p), t in zip(csv_rows, poses, by_child[name]):
            assert log_time == ns(row["t"]) == stamp(p) == stamp(t)
            assert p["frame_id"] == "world"
            pos, q = p["pose"]["position"], p["pose"]["orientation"]
            assert (pos["x"], pos["y"], pos["z"]) == (float(row["x"]), float(row["y"]), 0.0)
            theta = float(row["theta"])
            assert (q["x"], q["y"]) == (0.0, 0.0)
            assert q["z"] == pytest.approx(math.sin(theta / 2), abs=TRIG_ATOL)
            assert q["w"] == pytest.approx(math.cos(theta / 2), abs=TRIG_ATOL)
            assert t["translation"] == pos and t["rotation"] == q


def test_scene_footprints_and_tubes(example2):
    _out, rows, summary, (_mc, messages) = example2
    body = tomllib.loads((ROOT / "models" / "example2.toml").read_text())["body"]
    bounds = {f["name"]: f["envelope"]["conditions"]["e_p_bound"] for f in summary["followers"]}
    # The tube is the replay's: the sampled-loop bound, else the continuous one.
    for f in summary["followers"]:
        assert bounds[f["name"]] == (f["sampled_bound"] if f["sampled_bound"] is not None
                                     else f["bound"])
    assert bounds and all(b is not None and b > 0 for b in bounds.values())
    scene = messages["/scene"]
    names = list(rows)
    assert len(scene) == len(rows[names[0]])
    for k, (log_time, _, update) in enumerate(scene):
        assert update["deletions"] == []
        entities = {e["id"]: e for e in update["entities"]}
        assert set(entities) == ({f"{n}/footprint" for n in names}
                                 | {f"{n}/tube" for n in bounds})
        for name in names:
            row = rows[name][k]
            assert log_time == ns(row["t"])
            fp = entities[f"{name}/footprint"]
            assert fp["frame_id"] == "world" and stamp(fp) == log_time
            (cube,) = fp["cubes"]
            assert cube["pose"]["position"]["x"] == float(row["x"])
            assert cube["pose"]["position"]["y"] == float(row["y"])
            assert (cube["size"]["x"], cube["size"]["y"]) == (body["length"], body["width"])
            if name in bounds:
                (cyl,) = entities[f"{name}/tube"]["cylinders"]
                assert cyl["size"]["x"] / 2 == cyl["size"]["y"] / 2 == bounds[name]
                assert cyl["pose"]["position"]["x"] == float(row["x"]) - float(row["e_px"])
                assert cyl["pose"]["position"]["y"] == float(row["y"]) - float(row["e_py"])


def test_contacts_equal_summary_collisions(tmp_path):
    out = tmp_path / "crossing"
    _rows, summary = run("crossing", out, "--mcap")
    _mc, messages = read_mcap(out / "run.mcap")
    collisions = summary["collisions"]
    assert collisions, "the crossing scenario collides"
    contacts = sorted(messages.get("/contacts", []), key=lambda m: m[0])
    want = sorted(collisions, key=lambda c: c["time"])
    assert [(t, m) for t, _, m in contacts] == [(ns(c["time"]), c) for c in want]


def test_without_mcap_the_outputs_are_the_same_bytes(example2, tmp_path):
    out, _rows, _summary, _ = example2
    plain = tmp_path / "plain"
    run("example2", plain)
    assert not (plain / "run.mcap").exists()
    assert (plain / "trajectory.csv").read_bytes() == (out / "trajectory.csv").read_bytes()
    timing = ("wall_seconds", "real_time_factor")
    a = json.loads((plain / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in a.items() if k not in timing} == {
        k: v for k, v in b.items() if k not in timing}
    # A re-run without --mcap into a folder that has one removes it (like --no-plots' PNGs).
    again = tmp_path / "again"
    run("example2", again, "--mcap")
    assert (again / "run.mcap").is_file()
    run("example2", again)
    assert not (again / "run.mcap").exists()
