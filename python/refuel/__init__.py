"""refuel on the lockstep bus, from Python: refuel's bus samples (`refuel.schema`), and the
bus package's run and record access with refuel's types (`open_run`, `load_record`; the
generic parts are `lockstep`'s, distribution `lockstep-bus`)."""

from lockstep import Record, Run, RunError, load_record
from lockstep import open_run as _open_run

from . import schema

#: Sample type by iceoryx2 type name.
TYPES = {cls.type_name(): cls for cls in schema.SERVICES.values()}


def open_run(run_dir):
    """The refuel run in `run_dir`, its topics typed by `refuel.schema`."""
    return _open_run(run_dir, TYPES)


__all__ = ["schema", "TYPES", "Record", "load_record", "Run", "RunError", "open_run"]
