"""meshcat's ZeroMQ + web server, its web server bound to one address (loopback by default).

meshcat 0.3.2's ``meshcat.servers.zmqserver`` listens for browsers on every interface
(``0.0.0.0`` and ``::``) although it prints ``http://127.0.0.1:7000``: anyone on the network
could open the replay. This module runs the same server with its web port (and its ZeroMQ
port) bound to `host` only, and `start_server` starts it as a child process the way meshcat
does, returning the process and its two URLs.

Run as ``python -m hydftc.visualisation.meshcat_server --host 127.0.0.1``; it prints
``zmq_url=...`` and
``web_url=...`` as meshcat's server does.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from typing import IO, NamedTuple, cast

from hydftc.core.errors import HydftcError

LOOPBACK = "127.0.0.1"
"""Default address of the web and ZeroMQ servers: this machine only."""
STARTUP_LINES = 50
"""Output lines read at most while waiting for the two URLs (the server prints them first)."""


class Server(NamedTuple):
    """A started server: its process and URLs."""

    process: subprocess.Popen
    zmq_url: str
    web_url: str


def _bridge(host: str):
    """Meshcat's ZMQWebSocketBridge, its web server listening on `host` only."""
    from meshcat.servers import zmqserver

    class Bridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self):
            """Meshcat's tornado app, its ``listen`` bound to `host`."""
            app = super().make_app()
            listen = app.listen
            app.listen = lambda port, **options: listen(port, address=host, **options)
            return app

    return Bridge(host=host)


def main(argv: list[str] | None = None) -> None:
    """Serve until killed (prints ``zmq_url=...`` and ``web_url=...`` first)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default=LOOPBACK, help="address to listen on")
    args = parser.parse_args(argv)
    bridge = _bridge(args.host)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


def start_server(host: str = LOOPBACK) -> Server:
    """Start the server as a child process (its own session, as meshcat does).

    Raises:
        HydftcError: If it exits or prints no URLs (the message carries its stderr).
    """
    process = subprocess.Popen(
        [sys.executable, "-u", "-m", "hydftc.visualisation.meshcat_server", "--host", host],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    urls: dict[str, str] = {}
    stdout = cast(IO[bytes], process.stdout)  # stdout=PIPE above
    for _ in range(STARTUP_LINES):
        line = stdout.readline().decode("utf-8", "replace").strip()
        key, _, value = line.partition("=")
        if key in ("zmq_url", "web_url"):
            urls[key] = value
        if len(urls) == 2 or (not line and process.poll() is not None):
            break
    if len(urls) < 2:
        process.kill()
        _, err = process.communicate()
        reason = err.decode("utf-8", "replace").strip().splitlines()
        raise HydftcError(f"the meshcat server on {host} did not start: "
                          f"{reason[-1] if reason else 'no output'}")
    return Server(process, urls["zmq_url"], urls["web_url"])


if __name__ == "__main__":
    main()
