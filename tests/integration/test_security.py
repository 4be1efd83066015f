"""Mutual TLS and access control: only the fleet may publish on the ADS-B keys.

A fleet CA signs the certificates of the router, the two UAVs and a ground
monitor. A rogue with a certificate from another CA (claiming to be `west`)
cannot connect at all; the monitor connects and hears the fleet, but the
router's access control drops the ghost frames it tries to inject. The two
UAVs are members with their own addresses (`--fleet west=ICAO`): an insider
holding west's own certificate may put ADS-B only on west's address, so its
ghost frames are dropped too. The fleet's own traffic keeps flowing: the
head-on pair resolves.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from deployed import REPO, UAVSIM, agent_file, free_port, kinds, pair_outcome, start_agent, wait_all

from scenarios.schema import derive_icao

GHOST_ICAO = "ABCDEF"


def _openssl(*args: str, cwd: Path) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True)


def make_pki(folder: Path) -> None:
    """The commands of the README's "Fleet certificates" section."""
    _openssl(
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "ca.key",
        "-out",
        "ca.pem",
        "-days",
        "30",
        "-subj",
        "/CN=uavsim fleet CA",
        cwd=folder,
    )
    _openssl(
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "rogueca.key",
        "-out",
        "rogueca.pem",
        "-days",
        "30",
        "-subj",
        "/CN=rogue CA",
        cwd=folder,
    )
    ext = folder / "node.ext"
    ext.write_text(
        "subjectAltName=DNS:localhost,IP:127.0.0.1\nextendedKeyUsage=serverAuth,clientAuth\n"
    )
    for name, ca in (
        ("router", "ca"),
        ("west", "ca"),
        ("east", "ca"),
        ("monitor", "ca"),
        ("rogue", "rogueca"),
    ):
        cn = "west" if name == "rogue" else name  # the rogue impersonates a fleet member
        _openssl(
            "req",
            "-newkey",
            "rsa:2048",
            "-nodes",
            "-keyout",
            f"{name}.key",
            "-out",
            f"{name}.csr",
            "-subj",
            f"/CN={cn}",
            cwd=folder,
        )
        _openssl(
            "x509",
            "-req",
            "-in",
            f"{name}.csr",
            "-CA",
            f"{ca}.pem",
            "-CAkey",
            f"{ca}.key",
            "-CAcreateserial",
            "-out",
            f"{name}.pem",
            "-days",
            "30",
            "-extfile",
            "node.ext",
            cwd=folder,
        )


INTRUDER = textwrap.dedent(
    """
    import json, sys, time, zenoh
    from broadcaster.adsb import encode_airborne_position
    from broadcaster.geo import GeoOrigin, plane_to_geodetic
    from broadcaster.bus.keys import RunKeys
    from broadcaster.bus.wire import FrameMeta
    from broadcaster.bus.zenoh_io import TlsFiles, make_config
    folder, name, ca, endpoint, run, seconds = sys.argv[1:7]
    tls = TlsFiles(f"{folder}/{ca}.pem", f"{folder}/{name}.pem", f"{folder}/{name}.key")
    try:
        session = zenoh.open(make_config(mode="client", connect=[endpoint],
                                         multicast_scouting=False, tls=tls))
    except Exception as exc:
        print("REFUSED", type(exc).__name__)
        sys.exit(0)
    heard = []
    keys = RunKeys(run)
    sub = session.declare_subscriber(keys.adsb_all, lambda s: heard.append(str(s.key_expr)))
    origin = GeoOrigin(52.0, 4.0, 0.0)
    end = time.time() + float(seconds)
    seq = 0
    while time.time() < end:
        # a ghost parked on the pair's path: a UAV that hears it would manoeuvre
        lat, lon = plane_to_geodetic(1000.0, 0.0, origin)
        for odd in (False, True):
            frame = encode_airborne_position(0xGHOST, lat, lon, 400.0, odd=odd)
            meta = FrameMeta(0.0, seq, -1).encode()
            session.put(keys.adsb(0xGHOST, "0_0"), frame, attachment=meta)
            seq += 1
        time.sleep(0.1)
    print("CONNECTED heard", len(heard), "fleet frames")
    sub.undeclare()
    session.close()
    """
).replace("GHOST", GHOST_ICAO)


@pytest.mark.skipif(
    shutil.which("openssl") is None, reason="needs the openssl command to make certificates"
)
def test_rogue_cannot_inject_and_the_fleet_keeps_flying(tmp_path):
    pki = tmp_path / "pki"
    pki.mkdir()
    make_pki(pki)
    endpoint = f"tls/127.0.0.1:{free_port()}"
    router = subprocess.Popen(
        [
            *UAVSIM,
            "router",
            "--listen",
            endpoint,
            "--tls-ca",
            str(pki / "ca.pem"),
            "--tls-cert",
            str(pki / "router.pem"),
            "--tls-key",
            str(pki / "router.key"),
            "--fleet",
            f"west={derive_icao('west')}",
            "--fleet",
            f"east={derive_icao('east')}",
            "--monitor",
            "monitor",
        ],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        assert router.stdout is not None
        assert "listening" in router.stdout.readline()
        start_utc = time.time() + 8.0
        procs = []
        for uav_id in ("west", "east"):
            cfg = agent_file(
                tmp_path,
                uav_id,
                run="secure",
                start_utc=start_utc,
                zenoh={"mode": "client", "connect": [endpoint], "multicast_scouting": False},
                tls={
                    "ca": str(pki / "ca.pem"),
                    "cert": str(pki / f"{uav_id}.pem"),
                    "key": str(pki / f"{uav_id}.key"),
                },
            )
            procs.append(start_agent(cfg))
        time.sleep(9.0)  # the agents are flying now
        running = {
            name: subprocess.Popen(
                [sys.executable, "-c", INTRUDER, str(pki), name, ca, endpoint, "secure", "10"],
                cwd=REPO,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            # the insider: a second session with west's own certificate
            for name, ca in (("rogue", "rogueca"), ("monitor", "ca"), ("west", "ca"))
        }
        attackers = {name: p.communicate(timeout=120) for name, p in running.items()}
        codes = wait_all(procs, timeout_s=240)
        assert codes == [0, 0], [p.stdout.read() if p.stdout else "" for p in procs]
    finally:
        router.terminate()
        router.wait(timeout=10)

    assert attackers["rogue"][0].startswith("REFUSED"), attackers["rogue"]
    for name in ("monitor", "west"):
        said = attackers[name][0].split()
        assert said[:2] == ["CONNECTED", "heard"] and int(said[2]) > 0, attackers[name]
    outcome = pair_outcome(tmp_path)
    for uav_id in ("west", "east"):
        events = outcome["events"][uav_id]
        tracked = {e.get("icao") for e in events if e["kind"] == "track_started"}
        assert GHOST_ICAO not in tracked, f"{uav_id} heard the injected ghost"
        assert "resolution" in kinds(events) and "arrived" in kinds(events)
    assert outcome["min_separation_m"] > 1000.0
