"""Which Dask schedulers a sweep may use: a scheduler runs the code it is sent.

Sending cases to a scheduler is a trust decision (Dask workers execute pickled
functions; anyone who can reach a plain ``tcp://`` scheduler can run code on every
worker, and read what is sent). So:

- ``tls://`` addresses use Dask's own security configuration: certificates from the
  Dask config (``distributed.comm.tls.ca-file``, ``.client.cert``, ``.client.key``, e.g.
  in ``~/.config/dask/distributed.yaml`` or ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``) or
  from the command line (``--tls-ca-file``, ``--tls-cert``, ``--tls-key``); a
  `distributed.Security` object can be passed from Python (`run_sweep(security=...)`).
  Needs the optional ``cryptography`` package (``pip install pancat[tls]``) for
  generated certificates (`distributed.Security.temporary`).
- a plain ``tcp://`` (or scheme-less) address must be on the loopback interface
  (127.0.0.0/8, ::1, or a name resolving only there), unless the user passes
  ``--allow-insecure-tcp`` (``allow_insecure_tcp=True``). The refusal comes before any
  connection is attempted (exit 2).
"""

from __future__ import annotations

import ipaddress
import socket
from pathlib import Path

from pancat.errors import InputError

INSECURE_SCHEMES = ("tcp", "ws")


def _host_of(address: str) -> tuple[str, str]:
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    rest = rest.rstrip("/")
    if rest.startswith("["):  # [::1]:8786
        host = rest[1:rest.index("]")] if "]" in rest else rest[1:]
    else:
        host = rest.rsplit(":", 1)[0] if rest.count(":") == 1 else rest
    return scheme.lower(), host


def is_loopback_host(host: str) -> bool:
    """True if `host` is a loopback address or a name that resolves only to loopback."""
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None)
    except (OSError, UnicodeError):
        return False
    addrs = {str(info[4][0]) for info in infos}
    return bool(addrs) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback
                               for a in addrs)


def check_scheduler_address(address: str | None, allow_insecure_tcp: bool = False) -> None:
    """Refuse a plain tcp:// scheduler off the loopback (see module docstring).

    Raises:
        InputError: naming ``--scheduler``.
    """
    if address is None:
        return
    if not address.strip():
        raise InputError("--scheduler", None, "must not be empty")
    scheme, host = _host_of(address)
    if scheme in INSECURE_SCHEMES and not allow_insecure_tcp and not is_loopback_host(host):
        raise InputError("--scheduler", address, f"a plain {scheme}:// scheduler off this "
                         "machine's loopback is not encrypted or authenticated, and a Dask "
                         "scheduler runs the code it is sent: use tls:// (Dask TLS "
                         "configuration or --tls-ca-file/--tls-cert/--tls-key), or pass "
                         "--allow-insecure-tcp if the network is trusted")


def scheduler_security(address: str | None, allow_insecure_tcp: bool = False,
                       ca_file: str | None = None, cert: str | None = None,
                       key: str | None = None):
    """Check the address and build the `distributed.Security` for it (None: Dask's default).

    TLS flags without a tls:// address are refused (they would be ignored).

    Raises:
        InputError: a refused address, a TLS file that does not exist, TLS flags for a
            non-TLS address.
    """
    check_scheduler_address(address, allow_insecure_tcp)
    given = {"--tls-ca-file": ca_file, "--tls-cert": cert, "--tls-key": key}
    if not any(given.values()):
        return None
    if address is None or _host_of(address)[0] != "tls":
        raise InputError(next(k for k, v in given.items() if v), None,
                         "TLS files need a tls:// --scheduler address")
    for flag, path in given.items():
        if path is not None and not Path(path).is_file():
            raise InputError(flag, path, "no such certificate file")
    from distributed import Security

    return Security(tls_ca_file=ca_file, tls_client_cert=cert, tls_client_key=key,
                    require_encryption=True)
