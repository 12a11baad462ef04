"""The scenario registry, iterated by the CLI and by these tests alike."""

from __future__ import annotations

import pytest

from feedsim.errors import InputError
from feedsim.registry import all_scenarios, get_scenario
from feedsim.scenario import Param
from feedsim.sim.scene import available_devices

SCENARIOS = list(all_scenarios())


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_declaration_is_complete(name):
    sc = get_scenario(name)
    assert sc.description and sc.run is not None
    assert sc.device in available_devices(), f"{name}: no models/{sc.device}/scene.xml"
    keys = [p.name for p in sc.params]
    assert len(keys) == len(set(keys)), f"{name}: duplicate parameter names"
    for p in sc.params:
        assert p.type in (int, float, str, bool), (name, p.name)
        assert p.help, (name, p.name)
        # Every default passes its own validation, and round-trips through --set parsing.
        assert p.validate(p.default, scenario=name) == p.default
        assert p.parse(str(p.default).lower() if p.type is bool else str(p.default), scenario=name) == p.default


def test_param_parsing_and_bounds():
    p = Param("x_m", float, 1.0, unit="m", help="x", minimum=0.0, maximum=2.0)
    assert p.parse("1.5", scenario="s") == 1.5
    for bad, msg in [("abc", "expected float"), ("-1", ">= 0"), ("3", "<= 2"), ("inf", "finite")]:
        with pytest.raises(InputError, match=msg):
            p.parse(bad, scenario="s")
    b = Param("flag", bool, False, help="f")
    assert b.parse("yes", scenario="s") is True
    with pytest.raises(InputError, match="true or false"):
        b.parse("maybe", scenario="s")
    c = Param("mode", str, "a", help="m", choices=("a", "b"))
    with pytest.raises(InputError, match="one of a, b"):
        c.parse("z", scenario="s")


def test_unknown_scenario_lists_known():
    with pytest.raises(InputError, match="drop-test"):
        get_scenario("nope")


def test_setup_hook_declaration_is_checked():
    from feedsim.scenario import Scenario

    params = (Param("a", float, 1.0, help="a", minimum=0.0, maximum=2.0), Param("b", int, 0, help="b"))
    with pytest.raises(ValueError, match="not parameters"):
        Scenario("s", "testbed", "d", params, run=lambda ctx: None, setup=lambda p: None, setup_params=("nope",))
    with pytest.raises(ValueError, match="without a setup"):
        Scenario("s", "testbed", "d", params, run=lambda ctx: None, setup_params=("a",))
    seen = []
    sc = Scenario(
        "s", "testbed", "d", params, run=lambda ctx: None, setup=lambda p: seen.append(dict(p)), setup_params=("a",)
    )
    sc.prepare(sc.resolve({"a": "1.5", "b": "3"}))
    assert seen == [{"a": 1.5}]  # setup sees only its declared parameters
    assert sc.setup_key(sc.resolve({"b": "3"})) == sc.setup_key(sc.resolve({}))
    assert Scenario("t", "testbed", "d", params, run=lambda ctx: None).prepare(sc.resolve({})) is None
