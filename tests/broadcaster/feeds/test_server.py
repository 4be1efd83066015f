"""broadcaster.feeds.server.FeedServer: real TCP clients on loopback, no Zenoh."""

from __future__ import annotations

import logging
import socket
import struct
import threading
import time

import pytest

from broadcaster.adsb import encode_airborne_position, encode_identification
from broadcaster.feeds.formats import BeastParser, counter_of
from broadcaster.feeds.server import FeedServer, FeedServerError, FeedSettings

FRAME = encode_identification(0x4840D6, "KLM1023")


def settings(**kw) -> FeedSettings:
    base = {"ports": {"beast": 0, "avr": 0, "sbs": 0}, "epoch_s": 0.0}
    base.update(kw)
    return FeedSettings(**base)


def connect(server: FeedServer, fmt: str, *, rcvbuf: int | None = None) -> socket.socket:
    sock = socket.socket()
    if rcvbuf is not None:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    sock.connect(server.addresses[fmt])
    sock.settimeout(10.0)
    return sock


def wait_for(predicate, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


class Reader(threading.Thread):
    """A client that reads as fast as it can until EOF, collecting Beast messages."""

    def __init__(self, sock: socket.socket) -> None:
        super().__init__(daemon=True)
        self.sock = sock
        self.parser = BeastParser()
        self.messages: list = []
        self.eof = False

    def run(self) -> None:
        try:
            while True:
                chunk = self.sock.recv(65536)
                if not chunk:
                    self.eof = True
                    return
                self.messages += self.parser.feed(chunk)
        except OSError:
            return


def test_every_client_of_every_format_gets_every_frame():
    frames = [encode_airborne_position(0xABC123, 52.0, 4.0 + i * 1e-4, 1000, odd=bool(i % 2))
              for i in range(40)]  # fmt: skip
    with FeedServer(settings(avr_timestamps=True)) as server:
        beasts = [connect(server, "beast") for _ in range(5)]
        avr, sbs = connect(server, "avr"), connect(server, "sbs")
        assert wait_for(lambda: server.client_count == 7)
        for i, frame in enumerate(frames):
            server.publish(0.5 * i, frame)
        readers = [Reader(s) for s in beasts]
        for r in readers:
            r.start()
        avr_text = sbs_text = b""
        assert wait_for(lambda: all(len(r.messages) == len(frames) for r in readers))
        while avr_text.count(b"\n") < len(frames):
            avr_text += avr.recv(65536)
        while sbs_text.count(b"\r\n") < len(frames) - 1:  # the first position waits for a pair
            sbs_text += sbs.recv(65536)
    for r in readers:
        assert [m.frame for m in r.messages] == frames
        assert [m.counter for m in r.messages] == [counter_of(0.5 * i) for i in range(len(frames))]
    lines = avr_text.decode().splitlines()
    assert lines[3] == f"@{counter_of(1.5):012X}{frames[3].hex().upper()};"
    sbs_lines = sbs_text.decode().split("\r\n")
    assert sbs_lines[0].startswith("MSG,3,1,1,ABC123,1,1970/01/01,00:00:00.500,")


def test_a_client_that_never_reads_is_dropped_and_never_blocks_the_others():
    n_frames = 20_000
    s = settings(ports={"beast": 0}, client_buffer_bytes=128 * 1024, client_sndbuf_bytes=16 * 1024)
    with FeedServer(s) as server:
        slow = connect(server, "beast", rcvbuf=4096)  # connects and never reads
        fast = Reader(connect(server, "beast"))
        fast.start()
        assert wait_for(lambda: server.client_count == 2)
        slowest_publish_s = 0.0
        t0 = time.monotonic()
        for i in range(n_frames):
            before = time.perf_counter()
            server.publish(i * 0.01, FRAME)
            slowest_publish_s = max(slowest_publish_s, time.perf_counter() - before)
            if i % 200 == 199:
                time.sleep(0.002)  # a feed, not a flood: ~50k frames/s at most
        publish_s = time.monotonic() - t0
        assert wait_for(lambda: len(fast.messages) == n_frames, timeout_s=20.0)
        assert server.stats.clients_dropped_slow == 1
        assert server.client_count == 1
    # the fast client got every frame, in order; nobody waited for the slow one
    assert [m.counter for m in fast.messages] == [counter_of(i * 0.01) for i in range(n_frames)]
    # publish() only appends to the inbox: no call waited on a socket (the bound is
    # loose because this machine is shared and the GIL is, too)
    assert slowest_publish_s < 1.0 and publish_s < 60.0
    # the slow client sees its connection end (reset) after less than the whole feed
    got = 0
    with pytest.raises(OSError):
        slow.settimeout(5.0)
        while chunk := slow.recv(65536):
            got += len(chunk)
        raise ConnectionResetError("closed without reset")
    assert got < n_frames * len(fast.messages[0].frame)
    slow.close()


def test_clients_that_disconnect_are_removed_cleanly(caplog):
    caplog.set_level(logging.INFO, logger="broadcaster.feeds.server")
    with FeedServer(settings(ports={"beast": 0})) as server:
        stay = Reader(connect(server, "beast"))
        stay.start()
        polite = connect(server, "beast")
        rude = connect(server, "beast")
        assert wait_for(lambda: server.client_count == 3)
        for i in range(100):
            server.publish(float(i), FRAME)
        polite.recv(100)
        polite.close()  # FIN
        rude.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        rude.close()  # RST, unread data and all
        assert wait_for(lambda: server.client_count == 1)
        for i in range(100, 200):
            server.publish(float(i), FRAME)
        assert wait_for(lambda: len(stay.messages) == 200)
        assert server.stats.clients_closed == 2 and server.stats.clients_dropped_slow == 0
    # stopping the server flushes and ends the remaining connection with EOF
    stay.join(5.0)
    assert stay.eof
    assert [m.counter for m in stay.messages] == [counter_of(float(i)) for i in range(200)]
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]


def test_stop_delivers_what_was_published_before_it():
    with FeedServer(settings(ports={"beast": 0})) as server:
        reader = Reader(connect(server, "beast"))
        reader.start()
        assert wait_for(lambda: server.client_count == 1)
        for i in range(500):
            server.publish(float(i), FRAME)
    reader.join(5.0)
    assert reader.eof and len(reader.messages) == 500


def test_a_busy_port_is_an_error_naming_the_option():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(FeedServerError, match=f"--sbs-port: cannot listen on 127.0.0.1:{port}"):
            FeedServer(settings(ports={"beast": 0, "sbs": port})).start()


def test_bad_frames_are_counted_and_dropped():
    with FeedServer(settings(ports={"beast": 0})) as server:
        reader = Reader(connect(server, "beast"))
        reader.start()
        assert wait_for(lambda: server.client_count == 1)
        server.publish(0.0, b"\x01\x02\x03")
        server.publish(float("nan"), FRAME)
        server.publish(1.0, FRAME)
        assert wait_for(lambda: len(reader.messages) == 1)
        assert server.stats.bad_frames == 2


def test_push_connects_out_sends_avr_and_redials_when_lost():
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        listener.settimeout(10.0)
        port = listener.getsockname()[1]
        s = settings(ports={}, push=(("avr", "127.0.0.1", port),))
        with FeedServer(s) as server:
            first, _ = listener.accept()
            assert wait_for(lambda: server.client_count == 1)
            server.publish(0.0, FRAME)
            first.settimeout(5.0)
            assert first.recv(100) == f"*{FRAME.hex().upper()};\n".encode()
            first.close()  # the receiver restarts
            second, _ = listener.accept()  # ... and the feed dials again
            assert wait_for(lambda: server.stats.push_connects == 2)
            server.publish(1.0, FRAME)
            second.settimeout(5.0)
            assert second.recv(100) == f"*{FRAME.hex().upper()};\n".encode()
            assert server.client_count == 1
        second.close()
