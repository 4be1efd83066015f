"""The TCP feed server: a run's squitters to ADS-B tools (Beast, AVR, SBS).

- :class:`FeedServer`, the TCP server. One thread runs a ``selectors`` loop
  over the listening sockets, the clients and a wake-up socket pair. Frames
  come in through :meth:`FeedServer.publish` (thread-safe, never blocks: it
  appends to a bounded inbox and wakes the loop), are encoded once per format
  (``broadcaster.feeds.formats``) and appended to every client's output buffer. A
  client whose buffer grows past ``client_buffer_bytes`` (it does not read
  fast enough) is dropped; the others and the publisher never wait for it.
  Client sockets have a fixed, small kernel send buffer so that "slow" is
  noticed within a few hundred kilobytes, not after the kernel's autotuned
  megabytes. A client that closes is removed quietly; :meth:`FeedServer.stop`
  flushes what each client still has (at most ``flush_timeout_s``), then
  closes every connection with a FIN.

Its process shell and command line (`uavsim feed`: one Zenoh subscriber on
the run's ``air/adsb/*/*`` calling ``publish``) are :mod:`scenarios.feed`.

Defaults: loopback only (``--bind 127.0.0.1``), the conventional dump1090
ports 30005 (Beast), 30002 (AVR) and 30003 (SBS); port 0 takes any free port.
Timestamps: the Beast and AVR ``@`` counters are 12 MHz ticks of simulated
time; SBS dates and times are ``--epoch`` (default: when the feed started)
plus simulated time.
"""

from __future__ import annotations

import collections
import contextlib
import errno
import logging
import os
import selectors
import socket
import struct
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from broadcaster.feeds.formats import (
    BEAST_SIGNAL_DEFAULT,
    DEFAULT_PORTS,
    FORMATS,
    FeedFormatError,
    SbsEncoder,
    avr_message,
    beast_message,
    counter_of,
)

__all__ = [
    "FeedServer",
    "FeedServerError",
    "FeedSettings",
    "FeedStats",
    "describe",
]

log = logging.getLogger(__name__)


class FeedServerError(ValueError):
    """A feed setting cannot be used (bad value, port in use); the message names the option."""


@dataclass(frozen=True)
class FeedSettings:
    """What a feed serves and where. ``ports`` maps format -> TCP port (0: any free)."""

    bind: str = "127.0.0.1"
    ports: Mapping[str, int] = field(default_factory=lambda: dict(DEFAULT_PORTS))
    epoch_s: float | None = None  # UTC Unix time of simulated t = 0; None: when started
    avr_timestamps: bool = False
    signal: int = BEAST_SIGNAL_DEFAULT
    client_buffer_bytes: int = 256 * 1024
    client_sndbuf_bytes: int = 64 * 1024
    inbox_frames: int = 200_000
    flush_timeout_s: float = 1.0
    # Outbound feeds: (format, host, port) this server connects to and sends to, e.g.
    # ("avr", "127.0.0.1", 30001), dump1090's raw input; reconnected when lost.
    push: tuple[tuple[str, str, int], ...] = ()


@dataclass
class FeedStats:
    """Counters of a feed server (read them from any thread; they only grow)."""

    frames: int = 0
    bad_frames: int = 0
    inbox_overflow: int = 0
    clients_accepted: int = 0
    clients_closed: int = 0
    clients_dropped_slow: int = 0
    push_connects: int = 0
    bytes_sent: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FORMATS, 0))


@dataclass
class _Client:
    sock: socket.socket
    fmt: str
    peer: str
    out: bytearray = field(default_factory=bytearray)
    writing: bool = False
    push: _Push | None = None


@dataclass(frozen=True)
class _Listener:
    sock: socket.socket
    fmt: str


@dataclass
class _Push:
    """An outbound feed: dialled without blocking, redialled with backoff when lost."""

    fmt: str
    host: str
    port: int
    sock: socket.socket | None = None
    connected: bool = False
    retry_at: float = 0.0
    backoff_s: float = 0.5


_WAKE = object()
_BATCH_FRAMES = 256


class FeedServer:
    """Serves published frames to any number of TCP clients; see the module docstring.

    Use as a context manager (``with FeedServer(settings) as server:``) or call
    :meth:`start` and :meth:`stop`.
    """

    def __init__(self, settings: FeedSettings) -> None:
        for fmt in [*settings.ports, *(p[0] for p in settings.push)]:
            if fmt not in FORMATS:
                raise FeedServerError(f"formats: {fmt!r} is not one of {', '.join(FORMATS)}")
        self.settings = settings
        self.epoch_s = time.time() if settings.epoch_s is None else settings.epoch_s
        self.stats = FeedStats()
        self.addresses: dict[str, tuple[str, int]] = {}
        self._inbox: collections.deque[tuple[float, bytes]] = collections.deque()
        self._wake_pending = False
        self._stopping = False
        self._thread: threading.Thread | None = None
        self._selector = selectors.DefaultSelector()
        self._listeners: list[_Listener] = []
        self._clients: dict[int, _Client] = {}
        self._client_count = 0
        self._wake_r, self._wake_w = socket.socketpair()
        self._pushes = [_Push(fmt, host, port) for fmt, host, port in settings.push]
        served = {*settings.ports, *(p.fmt for p in self._pushes)}
        self._sbs = SbsEncoder(self.epoch_s) if "sbs" in served else None

    # ------------------------------------------------------------ lifecycle
    def start(self) -> FeedServer:
        """Bind every port (raises FeedServerError naming the port option) and start serving."""
        try:
            for fmt, port in self.settings.ports.items():
                self._listen(fmt, port)
        except FeedServerError:
            self._close_all()
            raise
        for s in (self._wake_r, self._wake_w):
            s.setblocking(False)
        self._selector.register(self._wake_r, selectors.EVENT_READ, _WAKE)
        self._thread = threading.Thread(target=self._loop, name="feed-server", daemon=True)
        self._thread.start()
        return self

    def _listen(self, fmt: str, port: int) -> None:
        option = f"--{fmt}-port"
        if not 0 <= port <= 65535:
            raise FeedServerError(f"{option}: {port} must be 0-65535")
        try:
            infos = socket.getaddrinfo(
                self.settings.bind, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
            )
        except socket.gaierror as exc:
            raise FeedServerError(f"--bind: {self.settings.bind!r}: {exc.strerror}") from None
        family, kind, proto, _, address = infos[0]
        sock = socket.socket(family, kind, proto)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind(address)
            sock.listen(64)
        except OSError as exc:
            sock.close()
            raise FeedServerError(
                f"{option}: cannot listen on {self.settings.bind}:{port}: {exc.strerror}"
            ) from None
        sock.setblocking(False)
        host, bound_port = sock.getsockname()[:2]
        self.addresses[fmt] = (str(host), int(bound_port))
        listener = _Listener(sock, fmt)
        self._listeners.append(listener)
        self._selector.register(sock, selectors.EVENT_READ, listener)

    def stop(self) -> None:
        """Flush what clients still have (bounded), close every connection, stop the thread."""
        self._stopping = True
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=self.settings.flush_timeout_s + 5.0)
            self._thread = None
        else:
            self._close_all()

    def __enter__(self) -> FeedServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def client_count(self) -> int:
        return self._client_count

    # ------------------------------------------------------------ publish
    def publish(self, t_s: float, frame: bytes) -> None:
        """Queue ``frame`` sent at simulated ``t_s``; from any thread, never blocks."""
        if len(self._inbox) >= self.settings.inbox_frames:
            self.stats.inbox_overflow += 1
            return
        self._inbox.append((t_s, frame))
        if not self._wake_pending:
            self._wake_pending = True
            self._wake()

    def _wake(self) -> None:
        with contextlib.suppress(BlockingIOError, OSError):
            self._wake_w.send(b"\0")

    # ------------------------------------------------------------ the loop
    def _loop(self) -> None:
        try:
            while not self._stopping:
                for key, mask in self._selector.select(timeout=0.5):
                    self._event(key.data, mask)
                self._dial()
                self._drain()
            self._drain()
            self._flush_all(self.settings.flush_timeout_s)
        except Exception:  # the server thread must never die silently
            log.exception("feed server loop failed")
        finally:
            self._close_all()

    def _event(self, data: Any, mask: int) -> None:
        if data is _WAKE:
            with contextlib.suppress(BlockingIOError, OSError):
                self._wake_r.recv(4096)
            return
        if isinstance(data, _Listener):
            self._accept(data)
            return
        if isinstance(data, _Push):
            self._dialled(data)
            return
        client: _Client = data
        if mask & selectors.EVENT_READ and not self._read(client):
            return
        if mask & selectors.EVENT_WRITE:
            self._send(client)

    def _read(self, client: _Client) -> bool:
        """Read and discard what a client sends (Beast clients may send settings).

        False if the client has gone (and was closed).
        """
        try:
            if client.sock.recv(4096):
                return True
        except (BlockingIOError, InterruptedError):
            return True
        except OSError:
            pass
        self._close(client, "disconnected")
        return False

    def _accept(self, listener: _Listener) -> None:
        while True:
            try:
                sock, address = listener.sock.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:
                log.warning("feed: accept on %s failed: %s", listener.fmt, exc)
                return
            sock.setblocking(False)
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                if self.settings.client_sndbuf_bytes > 0:
                    sock.setsockopt(
                        socket.SOL_SOCKET, socket.SO_SNDBUF, self.settings.client_sndbuf_bytes
                    )
            peer = f"{address[0]}:{address[1]}"
            client = _Client(sock, listener.fmt, peer)
            self._clients[sock.fileno()] = client
            self._client_count = len(self._clients)
            self._selector.register(sock, selectors.EVENT_READ, client)
            self.stats.clients_accepted += 1
            log.info("feed: %s client %s connected", listener.fmt, peer)

    def _dial(self) -> None:
        now = time.monotonic()
        for push in self._pushes:
            if push.sock is not None or now < push.retry_at or self._stopping:
                continue
            sock = socket.socket()
            sock.setblocking(False)
            code = sock.connect_ex((push.host, push.port))
            if code not in (0, errno.EINPROGRESS, errno.EWOULDBLOCK):
                sock.close()
                self._redial_later(push, os.strerror(code))
                continue
            push.sock = sock
            self._selector.register(sock, selectors.EVENT_WRITE, push)

    def _dialled(self, push: _Push) -> None:
        sock = push.sock
        assert sock is not None
        with contextlib.suppress(KeyError, ValueError, OSError):
            self._selector.unregister(sock)
        code = sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
        if code != 0:
            sock.close()
            push.sock = None
            self._redial_later(push, os.strerror(code))
            return
        push.connected, push.backoff_s = True, 0.5
        with contextlib.suppress(OSError):
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        client = _Client(sock, push.fmt, f"{push.host}:{push.port} (push)", push=push)
        self._clients[sock.fileno()] = client
        self._client_count = len(self._clients)
        self._selector.register(sock, selectors.EVENT_READ, client)
        self.stats.push_connects += 1
        log.info("feed: pushing %s to %s:%d", push.fmt, push.host, push.port)

    def _redial_later(self, push: _Push, reason: str) -> None:
        push.retry_at = time.monotonic() + push.backoff_s
        log.info(
            "feed: %s push to %s:%d: %s; again in %.1f s",
            push.fmt,
            push.host,
            push.port,
            reason,
            push.backoff_s,
        )
        push.backoff_s = min(push.backoff_s * 2, 10.0)

    def _drain(self) -> None:
        self._wake_pending = False
        # In batches, sending after each: a burst never lands in a client's
        # buffer all at once, so only a client that really does not read fills it.
        while self._inbox:
            self._drain_batch(_BATCH_FRAMES)

    def _drain_batch(self, max_frames: int) -> None:
        wanted = {c.fmt for c in self._clients.values()}
        chunks = {fmt: bytearray() for fmt in FORMATS}
        inbox = self._inbox
        s = self.settings
        for _ in range(max_frames):
            if not inbox:
                break
            t_s, frame = inbox.popleft()
            try:
                counter = counter_of(t_s)
                if "beast" in wanted:
                    chunks["beast"] += beast_message(frame, counter=counter, signal=s.signal)
                if "avr" in wanted:
                    text = avr_message(frame, counter=counter if s.avr_timestamps else None)
                    chunks["avr"] += text.encode("ascii") + b"\n"
                if self._sbs is not None:
                    # Always decoded, so a client that connects later sees positions at once.
                    for line in self._sbs.encode(t_s, frame):
                        chunks["sbs"] += line.encode("ascii") + b"\r\n"
                self.stats.frames += 1
            except (FeedFormatError, ValueError, TypeError):
                self.stats.bad_frames += 1
                log.debug("feed: dropped bad frame %r", frame, exc_info=True)
        for client in list(self._clients.values()):
            chunk = chunks[client.fmt]
            if not chunk:
                continue
            client.out += chunk
            if len(client.out) > s.client_buffer_bytes:
                self.stats.clients_dropped_slow += 1
                log.warning(
                    "feed: dropped slow %s client %s (%d bytes unsent)",
                    client.fmt,
                    client.peer,
                    len(client.out),
                )
                self._close(client, "too slow", abort=True)
                continue
            self._send(client)

    def _send(self, client: _Client) -> None:
        while client.out:
            try:
                sent = client.sock.send(client.out)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self._close(client, "disconnected")
                return
            self.stats.bytes_sent[client.fmt] += sent
            del client.out[:sent]
        want_write = bool(client.out)
        if want_write != client.writing:
            client.writing = want_write
            events = selectors.EVENT_READ | (selectors.EVENT_WRITE if want_write else 0)
            self._selector.modify(client.sock, events, client)

    def _flush_all(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while any(c.out for c in self._clients.values()) and time.monotonic() < deadline:
            for key, mask in self._selector.select(timeout=0.05):
                if isinstance(key.data, _Client):
                    self._event(key.data, mask)

    def _close(self, client: _Client, reason: str, *, abort: bool = False) -> None:
        fd = client.sock.fileno()
        if self._clients.pop(fd, None) is None:
            return
        self._client_count = len(self._clients)
        with contextlib.suppress(KeyError, ValueError, OSError):
            self._selector.unregister(client.sock)
        with contextlib.suppress(OSError):
            if abort:
                # Reset at once: do not let the kernel go on trickling the backlog.
                client.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            else:
                client.sock.shutdown(socket.SHUT_RDWR)
        client.sock.close()
        if client.push is not None:
            client.push.sock, client.push.connected = None, False
            if not self._stopping:
                self._redial_later(client.push, reason)
        self.stats.clients_closed += 1
        log.info("feed: %s client %s closed (%s)", client.fmt, client.peer, reason)

    def _close_all(self) -> None:
        for client in list(self._clients.values()):
            self._close(client, "feed stopped")
        for push in self._pushes:
            if push.sock is not None:
                push.sock.close()
                push.sock = None
        for listener in self._listeners:
            with contextlib.suppress(KeyError, ValueError, OSError):
                self._selector.unregister(listener.sock)
            listener.sock.close()
        self._listeners.clear()
        with contextlib.suppress(KeyError, ValueError, OSError):
            self._selector.unregister(self._wake_r)
        for s in (self._wake_r, self._wake_w):
            s.close()
        with contextlib.suppress(OSError):
            self._selector.close()


def describe(server: FeedServer) -> str:
    """One line naming what a started server serves and where, e.g. for a log."""
    names = {"beast": "Beast", "avr": "AVR", "sbs": "SBS"}
    parts = [f"{names[fmt]} on {host}:{port}" for fmt, (host, port) in server.addresses.items()]
    parts += [f"{names[f]} pushed to {h}:{p}" for f, h, p in server.settings.push]
    return ", ".join(parts)
