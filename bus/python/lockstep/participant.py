"""Participants of a lockstep run written in Python, on the bus's C ABI (``lockstep.h``).

A Python participant serves a role exactly as a Rust service does: the bus releases it step
by step, hands it its inputs stamped k, publishes what it writes stamped k, acknowledges, and
keeps its output in the role's mailbox so that another process can take the role over. It
needs no compiler: the application's C ABI library (a ``cdylib`` the launcher names in
``LOCKSTEP_CDYLIB``) is loaded with ``ctypes``.

    import lockstep                          # pip install ./bus/python (lockstep-bus)
    from my_schema import Force, MassState   # generated: `APP schema python`

    class Pd:
        def __init__(self, params):
            self.kp = params["kp"]
        def step(self, k, inputs, out):        # inputs: a tuple of the input Structures
            (state,) = inputs
            out.force_n = -self.kp * state.pos_m
        def restore(self, last):                # the last published output (a takeover)
            pass

    ctx = lockstep.context()
    raise SystemExit(lockstep.serve(Pd(ctx["params"]), inputs=(MassState,), output=Force))

On topics declared in the scenario (``[topics.<name>]``) no generated module is needed:
``serve(participant)`` lays the samples out from the tables the context gives
(``structure(table)``), and ``inputs``/``output`` may be left out.

An exception in a callback becomes the participant's fault (the run stops naming the role,
the step and the exception); the exit code of ``serve`` tells the launcher how it ended.
"""

import ctypes
import json
import os
import traceback

ABI_VERSION = 1
STOPPED, SETUP, FAULTED, ABORTED = 0, 1, 2, 3

_INIT = ctypes.CFUNCTYPE(ctypes.c_int32, ctypes.c_void_p, ctypes.c_void_p)
_STEP = ctypes.CFUNCTYPE(
    ctypes.c_int32, ctypes.c_void_p, ctypes.c_uint64, ctypes.POINTER(ctypes.c_void_p), ctypes.c_void_p
)
_RESTORE = ctypes.CFUNCTYPE(ctypes.c_int32, ctypes.c_void_p, ctypes.c_void_p)


class _Participant(ctypes.Structure):
    _fields_ = [
        ("abi_version", ctypes.c_uint32),
        ("output_type", ctypes.c_char_p),
        ("output_size", ctypes.c_size_t),
        ("n_inputs", ctypes.c_size_t),
        ("input_types", ctypes.POINTER(ctypes.c_char_p)),
        ("input_sizes", ctypes.POINTER(ctypes.c_size_t)),
        ("init", _INIT),
        ("step", _STEP),
        ("restore", _RESTORE),
        ("user", ctypes.c_void_p),
    ]


_LIB = None


def library(path=None):
    """The application's C ABI library (default: ``$LOCKSTEP_CDYLIB``, set by the launcher)."""
    global _LIB
    if _LIB is None or path is not None:
        path = path or os.environ.get("LOCKSTEP_CDYLIB")
        if not path:
            raise RuntimeError(
                "LOCKSTEP_CDYLIB is not set: a foreign participant is started by the launcher "
                "(a role with `exec`) of an application that names its C ABI library with "
                "`App::cdylib` (or pass the library's path to lockstep.library(path))"
            )
        lib = ctypes.CDLL(path)
        lib.ls_serve.argtypes = [ctypes.POINTER(_Participant), ctypes.c_char_p, ctypes.c_size_t]
        lib.ls_serve.restype = ctypes.c_int32
        lib.ls_context_json.argtypes = []
        lib.ls_context_json.restype = ctypes.c_char_p
        lib.ls_fail.argtypes = [ctypes.c_char_p]
        lib.ls_fail.restype = None
        _LIB = lib
    return _LIB


def context(lib=None):
    """This process's role: ``{"role", "service", "epoch", "takeover", "dt_s", "n_steps", "params"}``."""
    ctx = json.loads((lib or library()).ls_context_json().decode())
    if "error" in ctx:
        raise RuntimeError(ctx["error"])
    return ctx


_KINDS = {
    "f64": ctypes.c_double,
    "u64": ctypes.c_uint64,
    "i64": ctypes.c_int64,
    "u32": ctypes.c_uint32,
    "bool": ctypes.c_bool,
}


def _ctype(kind):
    if kind in _KINDS:
        return _KINDS[kind]
    if kind.startswith("[f64;") and kind.endswith("]"):
        return ctypes.c_double * int(kind[5:-1])
    raise ValueError(f"field kind {kind!r} is not one a bus sample has")


def structure(table):
    """A ctypes Structure laid out as a topic's table (``context()["reads"][i]`` or
    ``["writes"]``): its fields at the table's offsets (checked), ``type_name()`` the bus's."""
    fields = [(f["name"], _ctype(f["kind"])) for f in table["fields"]]
    cls = type(
        table["struct_name"],
        (ctypes.Structure,),
        # No other attributes: a misspelt field is an AttributeError (the participant's
        # fault), not a value silently kept beside the sample.
        {"_fields_": fields, "__slots__": (), "type_name": staticmethod(lambda n=table["type_name"]: n)},
    )
    for f in table["fields"]:
        got = getattr(cls, f["name"]).offset
        if got != f["offset"]:
            raise ValueError(f"{table['type_name']}: field {f['name']} at {got} here, {f['offset']} on the bus")
    if ctypes.sizeof(cls) != table["size"]:
        raise ValueError(f"{table['type_name']}: {ctypes.sizeof(cls)} bytes here, {table['size']} on the bus")
    return cls


def _guard(lib, fn):
    """0 if ``fn()`` returns; 1 if it raises, the exception and its traceback given to
    ``ls_fail`` (the run names the callback, the role and the step)."""
    try:
        fn()
        return 0
    except BaseException as e:  # noqa: BLE001 - every exception becomes the participant's fault
        text = f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}"
        lib.ls_fail(text.encode("utf-8", "replace"))
        return 1


def serve(participant, inputs=None, output=None, lib=None):
    """Serves this process's role with ``participant`` (``step(k, inputs, out)``,
    ``restore(last)``, optionally ``init(out)``) until the run ends; returns the exit code.

    ``inputs`` are the ctypes Structures the role reads, in the service's order; ``output``
    the Structure it writes. Their ``type_name()`` and size must be the service's own.
    Left out (``None``), they are made from the context's tables (``structure``).
    """
    lib = lib or library()
    if inputs is None or output is None:
        ctx = context(lib)
        if inputs is None:
            inputs = [structure(t) for t in ctx["reads"]]
        if output is None:
            output = structure(ctx["writes"])
    inputs = tuple(inputs)
    names = (ctypes.c_char_p * max(1, len(inputs)))(*[t.type_name().encode() for t in inputs])
    sizes = (ctypes.c_size_t * max(1, len(inputs)))(*[ctypes.sizeof(t) for t in inputs])
    out_ptr_t = ctypes.POINTER(output)
    in_ptr_t = [ctypes.POINTER(t) for t in inputs]

    def step(_user, k, ptrs, out):
        def run():
            args = tuple(ctypes.cast(ptrs[i], p).contents for i, p in enumerate(in_ptr_t))
            participant.step(int(k), args, ctypes.cast(out, out_ptr_t).contents)

        return _guard(lib, run)

    def restore(_user, last):
        return _guard(lib, lambda: participant.restore(ctypes.cast(last, out_ptr_t).contents))

    def init(_user, out):
        return _guard(lib, lambda: participant.init(ctypes.cast(out, out_ptr_t).contents))

    # Keep the callbacks alive for as long as ls_serve runs.
    callbacks = (_STEP(step), _RESTORE(restore), _INIT(init) if hasattr(participant, "init") else _INIT())
    p = _Participant(
        abi_version=ABI_VERSION,
        output_type=output.type_name().encode(),
        output_size=ctypes.sizeof(output),
        n_inputs=len(inputs),
        input_types=ctypes.cast(names, ctypes.POINTER(ctypes.c_char_p)),
        input_sizes=ctypes.cast(sizes, ctypes.POINTER(ctypes.c_size_t)),
        init=callbacks[2],
        step=callbacks[0],
        restore=callbacks[1],
        user=None,
    )
    err = ctypes.create_string_buffer(4096)
    code = lib.ls_serve(ctypes.byref(p), err, len(err))
    if code == SETUP:
        import sys

        print(f"lockstep: {err.value.decode(errors='replace')}", file=sys.stderr)
    return code
