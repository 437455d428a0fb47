"""refuel's package on the bus's: its runs are typed by refuel's schema."""

import json

import lockstep
import refuel


def test_refuel_types_every_service_of_its_schema_by_type_name():
    assert refuel.TYPES
    for name, cls in refuel.TYPES.items():
        assert cls.type_name() == name


def test_a_refuel_run_resolves_its_topics_to_refuel_schema_classes(tmp_path):
    state = refuel.schema.SERVICES["receiver-state"]
    manifest = {
        "iceoryx2": {"prefix": "p_", "root_path": "/tmp/x"},
        "topics": [{"name": "receiver-state", "writer": "receiver", "type_name": state.type_name()}],
        "result": "completed",
    }
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    assert refuel.open_run(tmp_path).sample_type("receiver-state") is state
    # the generic reader knows no types of its own
    try:
        lockstep.open_run(tmp_path).sample_type("receiver-state")
    except lockstep.RunError as e:
        assert state.type_name() in str(e)
    else:
        raise AssertionError("lockstep.open_run without types resolved a refuel type")
