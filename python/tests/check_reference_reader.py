"""Decodes every channel of a run's record/run.mcap with a reader nobody here wrote (the
`mcap` package with `mcap-ros2-support`'s CDR decoder, from PyPI) and checks every value
equals the CSV export bit for bit (floats compared as IEEE 754 bit patterns).

The scene's protobuf channels (`/tf/...`, `/scene/...`) are not bus topics: left to
check_scene.py.

Usage: python check_reference_reader.py RUN_DIR   (prints one line per channel; exit 1 on
any difference, naming topic, row and column)."""

import csv
import re
import struct
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def bits(x):
    return struct.pack("<d", x)


def main(run):
    run = Path(run)
    decoded, schemas, facts = {}, {}, {}
    with open(run / "record" / "run.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for m in reader.iter_metadata():
            if m.name == "run":
                facts = dict(m.metadata)
        cdr = [c.topic for c in reader.get_summary().channels.values() if c.message_encoding == "cdr"]
        for schema, channel, message, ros in reader.iter_decoded_messages(topics=cdr):
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
            schemas[channel.topic] = schema.data.decode()
            decoded.setdefault(channel.topic, []).append((message.log_time, ros))
    dt = float(facts["dt_s"])
    failures = 0
    csvs = {p.stem for p in (run / "record").glob("*.csv")}
    unread = csvs - {t.replace("/", "_") for t in decoded}
    if not decoded or unread:
        print(f"no channel decoded for the CSV export's {sorted(unread) or 'topics'}")
        failures += 1
    for topic, msgs in decoded.items():
        topic_failures = 0
        arrays = {
            m.group(2)
            for m in re.finditer(r"^(float64|uint8)\[\d+\]\s+(\w+)", schemas[topic], re.M)
        }
        ints = {m.group(2) for m in re.finditer(r"^(uint64|uint32)\s+(\w+)", schemas[topic], re.M)}
        with open(run / "record" / (topic.replace("/", "_") + ".csv"), newline="") as f:
            rows = list(csv.reader(f))
        header, rows = rows[0], rows[1:]
        if len(rows) != len(msgs):
            print(f"{topic}: {len(msgs)} messages, {len(rows)} CSV rows")
            failures += 1
            continue
        for r, (row, (log_time, msg)) in enumerate(zip(rows, msgs), 2):
            step = msg.step
            if log_time != round(step * dt * 1e9):
                print(f"{topic} row {r}: log time {log_time} for step {step}")
                topic_failures += 1
            if len(row) != len(header):
                print(f"{topic} row {r}: {len(row)} cells, {len(header)} columns")
                topic_failures += 1
            for col, cell in zip(header, row):
                if col == "t":
                    ok = bits(float(cell)) == bits(step * dt)
                elif col in ints:
                    ok = int(cell) == getattr(msg, col)
                else:
                    name, _, i = col.rpartition("_")
                    if name in arrays and i.isdigit():
                        v = getattr(msg, name)[int(i)]
                    else:
                        v = getattr(msg, col)
                    ok = bits(float(cell)) == bits(float(v))
                if not ok:
                    topic_failures += 1
                    if topic_failures < 20:
                        print(f"{topic} row {r} column {col}: CSV {cell}, decoded differs")
        failures += topic_failures
        if topic_failures:
            print(f"{topic}: {len(msgs)} messages, {len(header)} columns, {topic_failures} values differ from the CSV export")
        else:
            print(f"{topic}: {len(msgs)} messages, {len(header)} columns, every value equal to the CSV export")
    print(f"checked {sum(len(m) for m in decoded.values())} messages on {len(decoded)} channels")
    if failures:
        print(f"FAILED: {failures} differences")
    return 1 if failures else 0

if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
