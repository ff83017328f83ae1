"""Serving the explore app on a local port: a clear error for a busy port, Ctrl-C stops it."""

from __future__ import annotations

import errno
import logging
import socket
import sys
from typing import TextIO

__all__ = ["PortInUse", "serve", "url_for"]


class PortInUse(OSError):
    """The port is taken (another liftoff explore, or another program)."""


def url_for(host: str, port: int) -> str:
    """The page's address (IPv6 hosts in brackets)."""
    return f"http://[{host}]:{port}/" if ":" in host else f"http://{host}:{port}/"


def _listen(host: str, port: int) -> socket.socket:
    """A listening socket on host:port; PortInUse if the port is taken, OSError for a bad host."""
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except socket.gaierror as error:
        raise OSError(f"--host {host}: not an address of this machine ({error.strerror})") from None
    sock = socket.socket(family, kind, proto)
    try:
        # Reuses a port left in TIME_WAIT by a server just stopped; a port another program
        # listens on stays refused (Linux).
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(128)
    except OSError as error:
        sock.close()
        if error.errno == errno.EADDRINUSE:
            raise PortInUse(error.errno, f"port {port} on {host} is in use (another liftoff explore?): "
                                         f"stop it or pick another with --port") from None
        raise OSError(error.errno, f"cannot listen on {host}:{port}: {error.strerror}") from None
    return sock


def serve(host: str = "127.0.0.1", port: int = 8050, out: TextIO = sys.stdout) -> int:
    """Serves the explore page at http://host:port/ until Ctrl-C; port 0 takes a free port.

    Prints the address when it answers. PortInUse (an OSError) when the port is taken.
    """
    from werkzeug.serving import make_server

    from .app import create_app

    sock = _listen(host, port)
    try:
        app = create_app()
        logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request
        server = make_server(host, port, app.server, threaded=True, fd=sock.fileno())
    finally:
        sock.close()  # the server holds its own duplicate of the socket
    url = url_for(host, server.socket.getsockname()[1])
    print(f"liftoff explore: {url}  (Ctrl-C stops it)", file=out, flush=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        print(f"liftoff explore: listening on {host}: other machines may reach this page", file=out, flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    print("liftoff explore: stopped", file=out, flush=True)
    return 0
