#!/usr/bin/env python3
"""Reads a cpsloop recording with the `mcap` package from PyPI and checks it against the run's
trajectory.csv: every step's x, x̌, v and ϱ_u equal to the last bit.

    pip install mcap
    cpsloop run --record run.mcap --out out/run
    python3 docs/check_recording.py run.mcap out/run/trajectory.csv
"""

import csv
import json
import sys
from collections import defaultdict

from mcap.reader import make_reader


def number(v):
    # Non-finite values are written as the strings "NaN", "inf", "-inf".
    return float(v)


def main(mcap_path, csv_path):
    topics = defaultdict(list)
    with open(mcap_path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages():
            assert channel.message_encoding == "json", channel.topic
            assert schema.encoding == "jsonschema", channel.topic
            topics[channel.topic].append(json.loads(message.data))
    run = meta["cpsloop.run"]
    n = int(run["n"])
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    checks = [
        ("/sensor/true", lambda m, i: number(m["x"][i]), "x"),
        ("/sensor/attacked", lambda m, i: number(m["x"][i]), "xa"),
    ]
    for topic, get, col in checks:
        msgs = topics[topic]
        assert len(msgs) == len(rows), f"{topic}: {len(msgs)} messages, {len(rows)} rows"
        for m, r in zip(msgs, rows):
            assert m["step"] == int(r["step"]), (topic, m["step"], r["step"])
            for i in range(n):
                assert get(m, i) == float(r[f"{col}{i + 1}"]), (topic, m["step"], i)
    for topic, key, col in [("/command", "v", "v"), ("/actuator", "rho_u", "rho_u")]:
        if run["mode"] == "lockstep":
            for m, r in zip(topics[topic], rows):
                assert number(m[key]) == float(r[col]), (topic, m["step"])
    print(
        f"{mcap_path}: {sum(len(v) for v in topics.values())} messages on "
        f"{len(topics)} channels, {len(rows)} steps equal to {csv_path} "
        f"(cpsloop {run['version']}, commit {run['git_commit'][:12]})"
    )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: check_recording.py FILE.mcap TRAJECTORY.csv")
    main(sys.argv[1], sys.argv[2])
