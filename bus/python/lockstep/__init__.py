"""The lockstep bus from Python: participants on the bus's C ABI (`serve`, `context`),
a run directory and live subscriptions to its topics (`open_run`), and a run's MCAP record
as numpy arrays (`load_record`). Installed with `pip install ./bus/python` (distribution
`lockstep-bus`).

A participant needs only the standard library: `run` (iceoryx2) and `record` (numpy,
mcap) are imported when first used, so a participant process starts without them."""

from .participant import ABI_VERSION, ABORTED, FAULTED, SETUP, STOPPED, context, library, serve, structure

_LAZY = {
    "Record": "record",
    "layout": "record",
    "load_record": "record",
    "Run": "run",
    "RunError": "run",
    "open_run": "run",
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'lockstep' has no attribute '{name}'")


__all__ = ["ABI_VERSION", "STOPPED", "SETUP", "FAULTED", "ABORTED", "context", "library", "serve", "structure", *_LAZY]
