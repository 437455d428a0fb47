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
