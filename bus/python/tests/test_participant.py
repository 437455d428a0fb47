"""The participant API's contract with the C ABI, without a running bus."""

import ctypes
import re
from pathlib import Path

import pytest

import lockstep
from lockstep import participant

HEADER = Path(__file__).resolve().parents[2] / "include" / "lockstep.h"


def header_defines():
    return {m[1]: int(m[2]) for m in re.finditer(r"#define (LS_\w+) (\d+)", HEADER.read_text())}


def test_the_exit_codes_and_abi_version_are_the_c_headers():
    d = header_defines()
    assert (lockstep.STOPPED, lockstep.SETUP, lockstep.FAULTED, lockstep.ABORTED) == (
        d["LS_STOPPED"],
        d["LS_SETUP"],
        d["LS_FAULTED"],
        d["LS_ABORTED"],
    )
    assert lockstep.ABI_VERSION == d["LS_ABI_VERSION"]


def test_the_participant_struct_has_the_headers_fields_in_order():
    body = re.search(r"typedef struct ls_participant \{(.*?)\} ls_participant;", HEADER.read_text(), re.S)[1]
    names = re.findall(r"(\w+);", re.sub(r"/\*.*?\*/", "", body, flags=re.S))
    assert [f[0] for f in participant._Participant._fields_] == names
    # pointers and size_t are 8 bytes on the 64-bit targets the bus builds for
    assert ctypes.sizeof(participant._Participant) == 4 + 4 + 8 * 9


def test_a_participant_outside_a_run_is_told_how_the_library_is_found(monkeypatch):
    monkeypatch.delenv("LOCKSTEP_CDYLIB", raising=False)
    monkeypatch.setattr(participant, "_LIB", None)
    with pytest.raises(RuntimeError) as e:
        lockstep.library()
    assert "LOCKSTEP_CDYLIB is not set" in str(e.value)
    assert "App::cdylib" in str(e.value)


def table(fields, size, type_name="demo::Twin/v1/3a312ab8327c8241"):
    return {"type_name": type_name, "struct_name": "Twin", "size": size, "fields": fields}


# The layout of `demo::Twin` as the bus gives it (bus/src/base/topic/declared.rs's test topic):
# u32 then bool pack into one word, the array and the i64 follow at 8-byte offsets.
TWIN = [
    {"name": "step", "kind": "u64", "offset": 0, "unit": "step"},
    {"name": "a", "kind": "f64", "offset": 8, "unit": "m"},
    {"name": "n", "kind": "u32", "offset": 16, "unit": "1"},
    {"name": "on", "kind": "bool", "offset": 20, "unit": "1"},
    {"name": "v", "kind": "[f64;3]", "offset": 24, "unit": "m/s"},
    {"name": "i", "kind": "i64", "offset": 48, "unit": "1"},
]


def test_a_structure_from_a_declared_table_has_the_buses_layout_and_refuses_other_attributes():
    Twin = lockstep.structure(table(TWIN, 56))
    assert ctypes.sizeof(Twin) == 56
    assert [getattr(Twin, f["name"]).offset for f in TWIN] == [f["offset"] for f in TWIN]
    assert Twin.type_name() == "demo::Twin/v1/3a312ab8327c8241"
    t = Twin()
    t.on, t.i, t.v[2] = True, -5, 2.5
    assert (t.on, t.i, t.v[2]) == (True, -5, 2.5)
    with pytest.raises(AttributeError):
        t.speed = 1.0  # a misspelt field is an error, not an attribute beside the sample


def test_a_table_that_ctypes_lays_out_otherwise_is_refused():
    moved = [dict(f) for f in TWIN]
    moved[3]["offset"] = 24
    with pytest.raises(ValueError, match="field on at 20 here, 24 on the bus"):
        lockstep.structure(table(moved, 56))
    with pytest.raises(ValueError, match="56 bytes here, 64 on the bus"):
        lockstep.structure(table(TWIN, 64))
    with pytest.raises(ValueError, match="field kind 'f32' is not one a bus sample has"):
        lockstep.structure(table([{"name": "step", "kind": "u64", "offset": 0}, {"name": "x", "kind": "f32", "offset": 8}], 16))
