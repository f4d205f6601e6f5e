"""Where the explorer listens: loopback unless asked otherwise (no web framework imported)."""

from __future__ import annotations

import ipaddress

from quadbound.errors import ParameterError

LOOPBACK = "127.0.0.1"


def is_loopback(host: str) -> bool:
    """True for localhost and the loopback addresses (127.0.0.0/8, ::1)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_port(port: int) -> int:
    """The port as an int; ParameterError unless it is 0 (a free one) to 65535."""
    if not 0 <= int(port) <= 65535:
        raise ParameterError(f"--port = {port} is invalid: it must be in [0, 65535]")
    return int(port)
