"""Live AIS sources: lines split across reads and datagrams, a TCP server that goes away and comes back."""

from __future__ import annotations

import socket
import time

import pytest

from usvmission.errors import AisFeedError
from usvmission.sim.demo import free_udp_port
from usvmission.traffic.feed import AisFeed

LINE = "!AIVDM,1,1,,A,13HOI:0P0000VOHLCnHQKwvL05Ip,0*23"


def read_until(feed: AisFeed, n: int, timeout_s: float = 3.0) -> list[str]:
    got: list[str] = []
    end = time.monotonic() + timeout_s
    while len(got) < n and time.monotonic() < end:
        got += feed.read_lines()
        time.sleep(0.01)
    return got


def test_udp_datagrams_of_several_lines_and_of_one_line_without_its_newline() -> None:
    port = free_udp_port()
    feed = AisFeed(f"udp:127.0.0.1:{port}")
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        tx.sendto(f"{LINE}\r\n{LINE}\r\n".encode(), ("127.0.0.1", port))
        tx.sendto(LINE.encode(), ("127.0.0.1", port))  # a receiver that sends one sentence a datagram, bare
        assert read_until(feed, 3) == [LINE] * 3
    finally:
        tx.close()
        feed.close()


def test_a_tcp_server_that_splits_lines_then_closes_is_read_whole_and_reopened() -> None:
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]
    feed = AisFeed(f"tcp:127.0.0.1:{port}")
    try:
        conn, _ = server.accept()
        conn.sendall(LINE[:20].encode())
        time.sleep(0.05)
        assert feed.read_lines() == []  # half a line waits for the rest
        conn.sendall((LINE[20:] + "\r\n").encode())
        assert read_until(feed, 1) == [LINE]
        conn.close()
        with pytest.raises(OSError):
            read_until(feed, 1)
        feed.open()  # the bridge reopens it a second later
        conn, _ = server.accept()
        conn.sendall((LINE + "\n").encode())
        assert read_until(feed, 1) == [LINE]
        conn.close()
    finally:
        feed.close()
        server.close()


@pytest.mark.parametrize("url", ["udp:", "tcp:host", "ttyUSB0", "http://x/ais"])
def test_a_source_that_is_no_source_is_refused_naming_the_forms(url: str) -> None:
    with pytest.raises(AisFeedError, match="udp:PORT, udp:HOST:PORT, tcp:HOST:PORT"):
        AisFeed(url)


def test_a_server_that_is_not_there_is_refused_with_the_cause() -> None:
    with pytest.raises(AisFeedError, match="cannot open it"):
        AisFeed(f"tcp:127.0.0.1:{free_udp_port()}")
