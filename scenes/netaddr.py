"""Which URLs reach the server: the machine's own network addresses, read without traffic.

``python app.py --host 0.0.0.0`` serves every IPv4 interface, but ``0.0.0.0`` is no address a
student can type. :func:`interface_addresses` reads the addresses of this machine's interfaces
(Linux: one ``SIOCGIFADDR`` ioctl per interface for IPv4 and ``/proc/net/if_inet6`` for IPv6;
elsewhere the addresses the host's own name resolves to) and :func:`reach` turns a ``--host`` and
``--port`` into the URLs to hand out. Nothing here sends a packet or connects anywhere.

Note that the server listens on one address family: ``::`` is IPv6 only (asyncio sets
``IPV6_V6ONLY``), ``0.0.0.0`` is IPv4 only.
"""

from __future__ import annotations

import ipaddress
import socket
import struct
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

IPAddress = ipaddress.IPv4Address | ipaddress.IPv6Address

SIOCGIFADDR = 0x8915
"""Linux ioctl: the IPv4 address of an interface (``struct ifreq``, address at bytes 20–24)."""

IF_INET6 = Path("/proc/net/if_inet6")
IPV6_SCOPE_GLOBAL = 0x00
"""Scope column of ``/proc/net/if_inet6``: 0x00 global, 0x10 host (loopback), 0x20 link."""


@dataclass(frozen=True)
class Address:
    """One address of this machine and the interface that carries it (``None`` if unknown)."""

    ip: IPAddress
    interface: str | None = None


@dataclass(frozen=True)
class Reach:
    """Where the server can be opened from, for the start-up banner."""

    addresses: tuple[Address, ...]
    """The addresses to hand out (other machines' browsers open ``url(address)``)."""
    port: int
    network: bool
    """True when the server listens on an interface other than loopback."""
    family: int | None = None
    """``socket.AF_INET`` / ``AF_INET6`` when the host is a wildcard of one family, else None."""
    local_name: str | None = None
    """The host to print when the server is reachable only from this machine."""

    def url(self, address: Address) -> str:
        return url_for(address.ip, self.port)


def url_for(host: IPAddress | str, port: int) -> str:
    """``http://host:port/`` with an IPv6 literal in brackets."""
    text = str(host)
    if ":" in text:
        text = f"[{text}]"
    return f"http://{text}:{port}"


def usable(ip: IPAddress) -> bool:
    """Whether a student on another machine could type this address.

    Loopback, unspecified and multicast addresses are not; IPv6 link-local ones (fe80::/10)
    need a zone index (``%eth0``) that browsers do not accept in a URL.
    """
    if ip.is_loopback or ip.is_unspecified or ip.is_multicast:
        return False
    return not (ip.version == 6 and ip.is_link_local)


def parse_if_inet6(text: str) -> list[Address]:
    """Global-scope addresses from the text of ``/proc/net/if_inet6``.

    Each line: 32 hex digits of address, interface index, prefix length, scope, flags, name.
    """
    found = []
    for line in text.splitlines():
        fields = line.split()
        if len(fields) != 6 or len(fields[0]) != 32:
            continue
        try:
            scope = int(fields[3], 16)
            ip = ipaddress.IPv6Address(bytes.fromhex(fields[0]))
        except ValueError:
            continue
        if scope == IPV6_SCOPE_GLOBAL:
            found.append(Address(ip, fields[5]))
    return found


def _ipv4_by_ioctl(names: Iterable[str]) -> list[Address]:
    """The IPv4 address of each named interface (Linux; interfaces without one are left out)."""
    import fcntl

    found = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:  # never sends: ioctl only
        for name in names:
            request = struct.pack("256s", name.encode()[:15])
            try:
                reply = fcntl.ioctl(sock.fileno(), SIOCGIFADDR, request)
            except OSError:  # no IPv4 address on this interface
                continue
            found.append(Address(ipaddress.IPv4Address(reply[20:24]), name))
    return found


def _linux_addresses() -> list[Address]:
    names = [name for _, name in socket.if_nameindex()]
    found = _ipv4_by_ioctl(names)
    try:
        found += parse_if_inet6(IF_INET6.read_text())
    except OSError:  # IPv6 disabled
        pass
    return found


def _hostname_addresses() -> list[Address]:
    """What this machine's own name resolves to (usually /etc/hosts; interfaces unknown)."""
    try:
        infos = socket.getaddrinfo(socket.gethostname(), None, type=socket.SOCK_STREAM)
    except OSError:
        return []
    found = []
    for info in infos:
        try:
            found.append(Address(ipaddress.ip_address(str(info[4][0]).split("%")[0])))
        except ValueError:
            continue
    return found


def interface_addresses() -> list[Address]:
    """This machine's addresses that another machine could use (see :func:`usable`), in order
    of interface, duplicates removed. Read from the interfaces; no traffic."""
    found: list[Address] = []
    if sys.platform == "linux":
        try:
            found = _linux_addresses()
        except OSError:
            found = []
    if not found:
        found = _hostname_addresses()
    unique: dict[IPAddress, Address] = {}
    for address in found:
        if usable(address.ip) and address.ip not in unique:
            unique[address.ip] = address
    return list(unique.values())


def _ip_or_none(host: str) -> IPAddress | None:
    try:
        return ipaddress.ip_address(host)
    except ValueError:
        return None


def reach(host: str, port: int, addresses: Sequence[Address] | None = None) -> Reach:
    """Where a server bound to ``host``:``port`` can be opened.

    A wildcard host (``0.0.0.0``, ``::``) is reached through the machine's usable addresses of
    that family (``addresses``; read with :func:`interface_addresses` when None); a loopback host
    only from this machine; any other host (an address or a name) through itself.
    """
    ip = _ip_or_none(host)
    if host == "localhost" or host.endswith(".localhost"):
        return Reach((), port, network=False, local_name="localhost")
    if ip is not None and ip.is_loopback:
        return Reach((), port, network=False,
                     local_name="localhost" if str(ip) == "127.0.0.1" else str(ip))
    if ip is not None and ip.is_unspecified:
        family = socket.AF_INET if ip.version == 4 else socket.AF_INET6
        if addresses is None:
            addresses = interface_addresses()
        same = tuple(a for a in addresses if a.ip.version == ip.version)
        return Reach(same, port, network=True, family=family)
    if ip is not None:
        return Reach((Address(ip),), port, network=True)
    return Reach((), port, network=True, local_name=host)


def banner(where: Reach) -> list[str]:
    """The lines app.py prints at start-up (the last one a warning when reachable)."""
    if not where.network:
        host = where.local_name or "localhost"
        return [f"Chapter 8 tool: open {url_for(host, where.port)} in a browser (Ctrl+C to stop)"]
    lines = []
    if where.addresses:
        lines.append("Chapter 8 tool: students open one of these in a browser (Ctrl+C to stop):")
        for address in where.addresses:
            via = f"  ({address.interface})" if address.interface else ""
            lines.append(f"  {where.url(address)}{via}")
    elif where.local_name is not None:
        lines.append(f"Chapter 8 tool: open {url_for(where.local_name, where.port)} in a browser "
                     "(Ctrl+C to stop)")
    else:
        kind = "IPv4" if where.family == socket.AF_INET else "IPv6"
        lines.append(f"Chapter 8 tool: this machine has no {kind} network address besides "
                     "loopback; nobody else can reach it yet (Ctrl+C to stop)")
    if where.family == socket.AF_INET6:
        lines.append("  (IPv6 only: for IPv4 addresses use --host 0.0.0.0)")
    lines.append(f"Warning: the server is reachable from the network: anyone who can reach this "
                 f"machine on port {where.port} can open it.")
    return lines
