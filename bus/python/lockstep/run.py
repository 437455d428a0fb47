"""A run directory and live subscriptions to its topics."""

import ctypes
import json
import os
import time
from pathlib import Path

import iceoryx2 as iox2


class RunError(Exception):
    """A run directory or topic that cannot be used, with the file or key named."""


class Run:
    """A run directory (`manifest.json` beside `record/`), and a read-only iceoryx2 node
    with the run's prefix and root path."""

    def __init__(self, run_dir, types=None):
        self.dir = Path(run_dir)
        self.types = dict(types or {})
        self._node = None
        self.manifest = self.read_manifest()
        iox = self.manifest.get("iceoryx2")
        if not isinstance(iox, dict) or "prefix" not in iox or "root_path" not in iox:
            raise RunError(f"{self.dir / 'manifest.json'}: no iceoryx2.prefix / iceoryx2.root_path")
        self.prefix = iox["prefix"]
        self.root_path = iox["root_path"]

    def read_manifest(self):
        """The manifest as it is now (its `result` is `running` while the run steps)."""
        path = self.dir / "manifest.json"
        try:
            return json.loads(path.read_text())
        except FileNotFoundError:
            raise RunError(f"{path}: no such file (not a run directory)") from None
        except json.JSONDecodeError as e:
            raise RunError(f"{path}: not JSON: {e}") from None

    @property
    def topics(self):
        """Topic name -> {"writer": role, "type_name": iceoryx2 type name}."""
        return {
            t["name"]: {"writer": t["writer"], "type_name": t["type_name"]}
            for t in self.manifest.get("topics", [])
        }

    def is_running(self):
        """Whether the run still steps (its manifest says `running`)."""
        try:
            return self.read_manifest().get("result") == "running"
        except RunError:
            return False

    def config(self):
        """The iceoryx2 config of the run: the default config with its prefix and root."""
        cfg = iox2.config.default()
        cfg.global_cfg.prefix = iox2.FileName.new(self.prefix)
        root = self.root_path if self.root_path.endswith("/") else self.root_path + "/"
        cfg.global_cfg.root_path = iox2.Path.new(root)
        return cfg

    def node(self):
        """An iceoryx2 node on the run's bus (created once, only while the run steps: a
        node made after the run's teardown would leave a file in /dev/shm)."""
        if self._node is None:
            if not self.is_running():
                raise RunError(f"{self.dir}: the run is not running (manifest result: {self.read_manifest().get('result')!r})")
            name = iox2.NodeName.new(f"py-viewer-{os.getpid()}")
            self._node = (
                iox2.NodeBuilder.new()
                .name(name)
                .config(self.config())
                .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
                .create(iox2.ServiceType.Ipc)
            )
        return self._node

    def sample_type(self, topic):
        """The ctypes Structure of `topic` (from its type name in the manifest, looked up in
        the `types` the run was opened with: the application's generated schema)."""
        info = self.topics.get(topic)
        if info is None:
            raise RunError(f"{self.dir / 'manifest.json'}: no topic `{topic}` (topics: {', '.join(self.topics)})")
        cls = self.types.get(info["type_name"])
        if cls is None:
            raise RunError(f"topic `{topic}` has type {info['type_name']}, which the types given to open_run do not hold (pass type=)")
        return cls

    def subscribe(self, topic, type=None, count=None, timeout=None, buffer=8, poll_s=0.0005):
        """Iterates copies of `topic`'s samples as they are published, until `count`
        samples, `timeout` seconds, or the end of the run. A subscriber that falls behind
        loses samples (its buffer holds `buffer`); the run never waits for it."""
        cls = type or self.sample_type(topic)
        service = (
            self.node()
            .service_builder(iox2.ServiceName.new(topic))
            .publish_subscribe(cls)
            .open()
        )
        sub = service.subscriber_builder().buffer_size(buffer).create()
        start = time.monotonic()
        checked = start
        n = 0
        try:
            while count is None or n < count:
                sample = sub.receive()
                if sample is None:
                    now = time.monotonic()
                    if timeout is not None and now - start > timeout:
                        return
                    if now - checked > 0.2:
                        checked = now
                        if not self.is_running():
                            return
                    time.sleep(poll_s)
                    continue
                copy = cls()
                ctypes.memmove(ctypes.addressof(copy), sample.payload_ptr, ctypes.sizeof(cls))
                sample.delete()
                n += 1
                yield copy
        finally:
            sub.delete()
            self.close()

    def close(self):
        """Drops the node; if the run has ended meanwhile, removes what the node left of the
        run's files (the run's own teardown already removed the rest)."""
        self._node = None
        if not self.is_running():
            for p in Path("/dev/shm").glob(self.prefix + "*"):
                try:
                    p.unlink()
                except OSError:
                    pass


def open_run(run_dir, types=None):
    """The run in `run_dir` (its manifest read; the bus opened on first subscription);
    `types` maps iceoryx2 type names to ctypes Structures (`schema.TYPES` of a generated
    module)."""
    return Run(run_dir, types)
