"""Per-member put rights: what the router's access control lets a member put."""

from __future__ import annotations

import pytest

from broadcaster.bus.router import main as router_main
from broadcaster.bus.zenoh_io import fleet_access_control, make_config


def test_a_member_may_put_only_its_own_address_and_process_keys() -> None:
    acl = fleet_access_control(["runner"], ["monitor"], {"west": 0x4840D6})
    rules = {r["id"]: r for r in acl["rules"]}
    (policy,) = [p for p in acl["policies"] if p["subjects"] == ["member0"]]
    puts = [
        k
        for rid in policy["rules"]
        for k in rules[rid]["key_exprs"]
        if "put" in rules[rid]["messages"] and "ingress" in rules[rid]["flows"]
    ]
    assert puts == [
        "uavsim/*/air/adsb/*/4840D6",
        "uavsim/*/air/hello/west",
        "uavsim/*/air/sync/west",
        "uavsim/*/rec/truth/west",
        "uavsim/*/rec/event/west",
    ]
    # Zenoh accepts the configuration
    make_config(mode="router", multicast_scouting=False, access_control=acl)


def test_a_bad_member_is_refused_with_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    tls = ["--tls-ca", "ca.pem", "--tls-cert", "r.pem", "--tls-key", "r.key"]
    assert router_main([*tls, "--fleet", "west=48D6"]) == 2
    assert capsys.readouterr().err.strip() == (
        "uavsim router: --fleet west=48D6: the address after = must be 6 hex digits"
    )
    with pytest.raises(ValueError, match="members: a b"):
        fleet_access_control([], [], {"a b": 1})
