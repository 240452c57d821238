"""meshcat's server bound to one address (`hydftc.visualisation.meshcat_server`).

Only 127.0.0.1 is ever bound here.
"""

import subprocess
import sys

import pytest
from sockets import listening

from hydftc.core.errors import HydftcError
from hydftc.visualisation import meshcat_server
from hydftc.visualisation.meshcat_server import LOOPBACK, main, start_server

LOOPBACK_HEX = "0100007F"  # 127.0.0.1 as /proc/net/tcp writes it


def test_loopback_is_the_default():
    assert LOOPBACK == "127.0.0.1"


def test_main_serves_on_loopback_unless_told(monkeypatch, capsys):
    hosts = []

    class Bridge:
        zmq_url, web_url = "tcp://127.0.0.1:6000", "http://127.0.0.1:7000/static/"

        def run(self):
            raise KeyboardInterrupt  # stop at once, as a Ctrl-C would

    monkeypatch.setattr(meshcat_server, "_bridge", lambda host: hosts.append(host) or Bridge())
    main([])
    main(["--host", "127.0.0.1"])
    assert hosts == [LOOPBACK, "127.0.0.1"]
    out = capsys.readouterr().out.splitlines()
    assert out[:2] == ["zmq_url=tcp://127.0.0.1:6000", "web_url=http://127.0.0.1:7000/static/"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_started_server_listens_on_loopback_only():
    server = start_server()
    try:
        assert server.zmq_url.startswith("tcp://127.0.0.1:")
        assert server.web_url.startswith("http://127.0.0.1:")
        addresses = listening(server.process.pid)
        assert len(addresses) == 2, addresses  # the web server and the ZeroMQ socket
        assert all(a.split(":")[0] == LOOPBACK_HEX for a in addresses), addresses
        ports = {int(a.split(":")[1], 16) for a in addresses}
        assert int(server.web_url.split(":")[2].split("/")[0]) in ports
    finally:
        server.process.kill()
        server.process.communicate()


def test_a_server_that_does_not_start_is_an_error_with_its_last_words(monkeypatch):
    popen = subprocess.Popen

    def failing(args, **kwargs):
        code = "import sys; sys.stderr.write('Traceback\\nOSError: address in use\\n'); sys.exit(1)"
        return popen([sys.executable, "-c", code], **kwargs)

    monkeypatch.setattr(meshcat_server.subprocess, "Popen", failing)
    with pytest.raises(HydftcError, match=r"^the meshcat server on 127\.0\.0\.1 did not start: "
                                          r"OSError: address in use$"):
        start_server()
