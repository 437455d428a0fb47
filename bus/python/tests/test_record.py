"""Reading records and run directories, without a running bus."""

import json

import pytest

import lockstep


def test_the_layout_aligns_each_field_to_its_scalar_size_as_plain_cdr():
    fields, end = lockstep.layout("uint32 a\nfloat64 b  # a comment\nuint8[3] c\nuint64 d\n")
    assert [(n, c, off) for n, _, c, off in fields] == [("a", None, 0), ("b", None, 8), ("c", 3, 16), ("d", None, 24)]
    assert end == 32


def test_a_field_the_bus_cannot_write_is_refused_with_its_line():
    with pytest.raises(ValueError, match="schema line 2: `string name`"):
        lockstep.layout("float64 x\nstring name\n")


def test_a_run_without_a_manifest_names_the_file(tmp_path):
    with pytest.raises(lockstep.RunError, match="manifest.json"):
        lockstep.open_run(tmp_path)


def test_a_topic_of_an_unknown_type_names_the_type(tmp_path):
    manifest = {
        "iceoryx2": {"prefix": "p_", "root_path": "/tmp/x"},
        "topics": [{"name": "force", "writer": "ctl", "type_name": "demo::Force/v1/0"}],
        "result": "completed",
    }
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    run = lockstep.open_run(tmp_path, types={})
    with pytest.raises(lockstep.RunError, match="demo::Force/v1/0"):
        run.sample_type("force")
