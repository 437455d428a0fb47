"""refuel on the lockstep bus, from Python: the bus samples (`refuel.schema`), live
subscriptions to a running run (`open_run`), and a run's MCAP record as numpy arrays
(`load_record`)."""

from . import schema
from .record import Record, load_record
from .run import Run, RunError, open_run

#: Sample type by iceoryx2 type name.
TYPES = {cls.type_name(): cls for cls in schema.SERVICES.values()}

__all__ = ["schema", "TYPES", "Record", "load_record", "Run", "RunError", "open_run"]
