"""The device registry: every scenario's device resolves, with a model, a plant and a regime."""

from __future__ import annotations

import json

import pytest

from feedsim.contact.regime import Regime
from feedsim.devices import DEVICES, all_devices, get_device
from feedsim.errors import InputError
from feedsim.paths import MODELS_DIR
from feedsim.registry import all_scenarios
from feedsim.sim.plant import Plant


def test_every_scenario_names_a_registered_device():
    for sc in all_scenarios().values():
        assert sc.device_info().name == sc.device


@pytest.mark.parametrize("name", sorted(DEVICES))
def test_device_entry_resolves(name):
    d = get_device(name)
    assert (MODELS_DIR / d.model / "scene.xml").is_file()
    assert issubclass(d.plant_class(), Plant)
    assert isinstance(d.contact_regime(), Regime)
    assert d.description and "\n" not in d.description


@pytest.mark.parametrize("name", sorted(DEVICES))
def test_device_commands_are_registered_feedsim_commands(name):
    """Each command a device names is a real top-level ``feedsim`` command (``--help`` exits 0)."""
    from feedsim.cli import main

    for command in get_device(name).commands:
        with pytest.raises(SystemExit) as exc:
            main([command, "--help"])
        assert exc.value.code == 0, command


def test_unknown_device_is_one_line_input_error():
    with pytest.raises(InputError, match=r"unknown device 'nope' \(known: .*upm") as exc:
        get_device("nope")
    assert "\n" not in str(exc.value)


def test_all_devices_sorted():
    names = [d.name for d in all_devices()]
    assert names == sorted(names) and {"testbed", "upm"} <= set(names)


def test_devices_cli_json_lists_every_device_with_its_scenarios(capsys):
    from feedsim.cli import main

    assert main(["devices", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.count("\n") == 1
    rows = {d["name"]: d for d in json.loads(out)["devices"]}
    assert set(rows) == set(DEVICES)
    for d in rows.values():
        assert set(d) == {"name", "description", "model", "scenarios", "commands"}
    assert rows["upm"]["model"] == "upm"
    assert {"upm-sort", "upm-bowtie", "upm-jets-vs-rotations"} <= set(rows["upm"]["scenarios"])
    assert "drop-test" in rows["testbed"]["scenarios"]
    assert main(["devices"]) == 0
    assert "upm-sort" in capsys.readouterr().out


def test_recording_metadata_names_the_applied_contact_regime(tmp_path):
    from feedsim.recording.reader import read_recording
    from feedsim.runner import run_scenario

    path = tmp_path / "d.mcap"
    run_scenario("drop-test", seed=0, out=path)
    meta = read_recording(path).metadata
    assert meta["contact_regime"] == get_device("testbed").contact_regime().as_metadata()
    assert meta["contact_regime"]["name"] == "as-modelled"
