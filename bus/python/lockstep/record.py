"""A run's MCAP record (`record/run.mcap`) as numpy arrays."""

import re
from pathlib import Path

import numpy as np
from mcap.reader import make_reader

_KINDS = {"float64": ("<f8", 8), "uint64": ("<u8", 8), "uint32": ("<u4", 4), "uint8": ("u1", 1)}
_DECL = re.compile(r"^(float64|uint64|uint32|uint8)(?:\[(\d+)\])?\s+([a-z][a-z0-9_]*)$")


def layout(ros2msg):
    """[(name, numpy type, count, offset)] of a record schema (plain CDR: each field
    aligned to its scalar size), and the end of the last field."""
    fields, at = [], 0
    for n, line in enumerate(ros2msg.splitlines(), 1):
        decl = line.split("#", 1)[0].strip()
        if not decl:
            continue
        m = _DECL.match(decl)
        if m is None:
            raise ValueError(f"schema line {n}: `{decl}` is not a bus sample field")
        kind, count, name = m.group(1), m.group(2), m.group(3)
        dtype, size = _KINDS[kind]
        at = (at + size - 1) // size * size
        count = int(count) if count else None
        fields.append((name, dtype, count, at))
        at += size * (count or 1)
    return fields, at


class Record:
    """The messages of every channel of a record, as numpy structured arrays."""

    def __init__(self, path):
        self.path = Path(path)
        self.channels = {}
        self.metadata = {}
        self.attachments = {}
        chunks = {}
        with open(self.path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            for schema, channel, message in reader.iter_messages():
                # Channels of another encoding (an application's protobuf channels, say) are not topics.
                if channel.message_encoding != "cdr":
                    continue
                if channel.topic not in self.channels:
                    self.channels[channel.topic] = (channel, schema, len(message.data) - 4)
                chunks.setdefault(channel.topic, []).append(message.data[4:])
            for ch in summary.channels.values():
                if ch.message_encoding == "cdr" and ch.topic not in self.channels:
                    self.channels[ch.topic] = (ch, summary.schemas[ch.schema_id], None)
            for m in reader.iter_metadata():
                self.metadata[m.name] = dict(m.metadata)
            for a in reader.iter_attachments():
                self.attachments[a.name] = bytes(a.data)
        self.dt_s = float(self.metadata.get("run", {}).get("dt_s", "nan"))
        self._arrays = {}
        for topic, (channel, schema, size) in self.channels.items():
            fields, end = layout(schema.data.decode())
            size = size if size is not None else (end + 7) // 8 * 8
            dtype = np.dtype(
                {
                    "names": [f[0] for f in fields],
                    "formats": [(f[1], (f[2],)) if f[2] else f[1] for f in fields],
                    "offsets": [f[3] for f in fields],
                    "itemsize": size,
                }
            )
            self._arrays[topic] = np.frombuffer(b"".join(chunks.get(topic, [])), dtype=dtype)

    @property
    def topics(self):
        """Topic names, in channel order."""
        return list(self.channels)

    def arrays(self, topic):
        """The samples of `topic` as a numpy structured array (one row per step)."""
        if topic not in self._arrays:
            raise KeyError(f"{self.path}: no channel `{topic}` (topics: {', '.join(self.topics)})")
        return self._arrays[topic]

    def columns(self, topic):
        """Named columns as in the CSV export: `step`, `t` (= step * dt), then every field,
        array element i of field `a` as `a_i` (text fields left out)."""
        a = self.arrays(topic)
        cols = {"step": a["step"], "t": a["step"].astype(np.float64) * self.dt_s}
        for name in a.dtype.names[1:]:
            v = a[name]
            if v.dtype == np.uint8 or (v.ndim == 2 and v.dtype == np.uint8):
                continue
            if v.ndim == 2:
                for i in range(v.shape[1]):
                    cols[f"{name}_{i}"] = v[:, i]
            else:
                cols[name] = v
        return cols

    def dataframe(self, topic):
        """`columns(topic)` as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.columns(topic))


def load_record(run):
    """The record of a run directory (`<run>/record/run.mcap`) or of an MCAP file."""
    p = Path(run)
    return Record(p if p.suffix == ".mcap" else p / "record" / "run.mcap")
