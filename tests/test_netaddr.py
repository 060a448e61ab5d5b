"""What `python app.py --host ...` tells a teacher: the machine's own network addresses (read
from its interfaces, never by sending traffic), not loopback, with a warning when the server is
reachable from the network. The app tests connect to loopback only."""

from __future__ import annotations

import ipaddress
import re
import shutil
import socket
import struct
import subprocess
import time

import pytest

from scenes import netaddr
from scenes.netaddr import Address, banner, interface_addresses, parse_if_inet6, reach, usable
from tests.conftest import app_stderr, start_app, stop_app

IP = ipaddress.ip_address
WARNING = "Warning: the server is reachable from the network"

# /proc/net/if_inet6 as this kind of machine writes it: ULA (global scope), link-local, loopback.
IF_INET6_TEXT = """\
fd000000000000000000000000000002 04 40 00 82     eth0
fe8000000000000000fc00fffe000001 04 40 20 80     eth0
00000000000000000000000000000001 01 80 10 80       lo
20010db8000000000000000000000042 05 40 00 00    wlan0
not a line of that file
"""

CLASSROOM = [
    Address(IP("192.168.1.20"), "wlan0"),
    Address(IP("2001:db8::42"), "wlan0"),
    Address(IP("10.0.0.7"), "eth0"),
]


def listed(lines: list[str]) -> list[str]:
    """The URLs of the banner's address list (its indented ``http://`` lines)."""
    return [line.split()[0] for line in lines if line.startswith("  http://")]


# ----------------------------------------------------------------------------- the addresses

def test_if_inet6_keeps_global_scope_addresses_only():
    found = parse_if_inet6(IF_INET6_TEXT)
    assert found == [Address(IP("fd00::2"), "eth0"), Address(IP("2001:db8::42"), "wlan0")]


@pytest.mark.parametrize("text, ok", [
    ("192.168.1.20", True), ("10.0.0.7", True), ("172.17.0.1", True), ("169.254.3.4", True),
    ("fd00::2", True), ("2001:db8::1", True),
    ("127.0.0.1", False), ("127.3.2.1", False), ("::1", False), ("0.0.0.0", False),
    ("::", False), ("224.0.0.1", False), ("ff02::1", False), ("fe80::1", False),
])
def test_only_addresses_another_machine_can_type_are_usable(text, ok):
    assert usable(IP(text)) is ok


def fake_ioctl(table: dict[str, str]):
    """SIOCGIFADDR as the kernel answers it: the ifreq back, the IPv4 address at bytes 20–24."""
    def ioctl(fd: int, request: int, arg: bytes) -> bytes:
        assert request == netaddr.SIOCGIFADDR
        name = arg[:16].rstrip(b"\0").decode()
        if name not in table:
            raise OSError(99, "Cannot assign requested address")
        return arg[:20] + socket.inet_aton(table[name]) + arg[24:]
    return ioctl


def test_linux_interfaces_give_ipv4_by_ioctl_and_ipv6_from_proc(monkeypatch, tmp_path):
    import fcntl

    if_inet6 = tmp_path / "if_inet6"
    if_inet6.write_text(IF_INET6_TEXT)
    monkeypatch.setattr(netaddr, "IF_INET6", if_inet6)
    monkeypatch.setattr(netaddr.sys, "platform", "linux")
    monkeypatch.setattr(socket, "if_nameindex",
                        lambda: [(1, "lo"), (2, "ifb0"), (4, "eth0"), (5, "wlan0")])
    monkeypatch.setattr(fcntl, "ioctl", fake_ioctl(
        {"lo": "127.0.0.1", "eth0": "192.0.2.2", "wlan0": "192.0.2.2"}))
    assert interface_addresses() == [
        Address(IP("192.0.2.2"), "eth0"),  # loopback left out, the duplicate once
        Address(IP("fd00::2"), "eth0"),
        Address(IP("2001:db8::42"), "wlan0"),
    ]


def test_without_interfaces_the_host_name_is_resolved(monkeypatch):
    monkeypatch.setattr(netaddr, "_linux_addresses", lambda: [])
    monkeypatch.setattr(socket, "gethostname", lambda: "classroom-pc")
    answers = {"classroom-pc": ["127.0.1.1", "192.168.1.20", "fe80::1%eth0", "fd00::2"]}

    def getaddrinfo(host, port, *args, **kwargs):
        return [(socket.AF_INET6 if ":" in a else socket.AF_INET, socket.SOCK_STREAM, 6, "",
                 (a, 0)) for a in answers[host]]

    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    assert interface_addresses() == [Address(IP("192.168.1.20")), Address(IP("fd00::2"))]


def test_an_unresolvable_host_name_gives_no_address(monkeypatch):
    monkeypatch.setattr(netaddr, "_linux_addresses", lambda: [])

    def getaddrinfo(*args, **kwargs):
        raise socket.gaierror(-2, "Name or service not known")

    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    assert interface_addresses() == []


def test_ioctl_reply_layout_matches_struct_ifreq():
    # struct ifreq: char ifr_name[16]; struct sockaddr_in { short family; ushort port; addr }.
    reply = struct.pack("16sHH4s", b"eth0", socket.AF_INET, 0, socket.inet_aton("10.1.2.3"))
    assert socket.inet_ntoa(reply[20:24]) == "10.1.2.3"


# ------------------------------------------------------------------------------- the banner

def test_default_host_prints_localhost_and_no_warning():
    lines = banner(reach("127.0.0.1", 8080, CLASSROOM))
    assert lines == ["Chapter 8 tool: open http://localhost:8080 in a browser (Ctrl+C to stop)"]


@pytest.mark.parametrize("host, url", [
    ("localhost", "http://localhost:8081"), ("::1", "http://[::1]:8081"),
    ("127.0.0.5", "http://127.0.0.5:8081"),
])
def test_other_loopback_hosts_print_themselves_and_no_warning(host, url):
    lines = banner(reach(host, 8081, CLASSROOM))
    assert len(lines) == 1 and url in lines[0] and WARNING not in lines[0]


def test_all_ipv4_interfaces_list_the_machines_ipv4_addresses_and_warn():
    lines = banner(reach("0.0.0.0", 8080, CLASSROOM))
    assert listed(lines) == ["http://192.168.1.20:8080", "http://10.0.0.7:8080"]
    assert "  http://192.168.1.20:8080  (wlan0)" in lines
    assert sum(WARNING in line for line in lines) == 1 and lines[-1].startswith(WARNING)
    assert "port 8080" in lines[-1]
    assert not any("localhost" in line or "127." in line for line in lines)


def test_all_ipv6_interfaces_list_bracketed_ipv6_addresses_and_say_ipv6_only():
    lines = banner(reach("::", 9000, CLASSROOM))
    assert listed(lines) == ["http://[2001:db8::42]:9000"]
    assert any("IPv6 only" in line and "--host 0.0.0.0" in line for line in lines)
    assert lines[-1].startswith(WARNING)


def test_no_network_address_is_said_and_still_warned():
    lines = banner(reach("0.0.0.0", 8080, [Address(IP("fd00::2"), "eth0")]))
    assert listed(lines) == []
    assert "no IPv4 network address" in lines[0]
    assert lines[-1].startswith(WARNING)


def test_a_named_address_or_host_is_printed_as_given_with_the_warning():
    lines = banner(reach("192.168.1.20", 8080, CLASSROOM))
    assert listed(lines) == ["http://192.168.1.20:8080"] and lines[-1].startswith(WARNING)
    lines = banner(reach("classroom-pc.local", 8080, CLASSROOM))
    assert "http://classroom-pc.local:8080" in lines[0] and lines[-1].startswith(WARNING)


# ------------------------------------------------------------------------- the app, for real

def iproute_addresses(version: int) -> set[str] | None:
    """This machine's addresses as iproute2 lists them (scope other than host; IPv6 global only),
    an independent reading; None where `ip` is not installed."""
    ip = shutil.which("ip")
    if ip is None:
        return None
    out = subprocess.run([ip, "-o", f"-{version}", "addr", "show"], capture_output=True,
                         text=True, timeout=10, check=True).stdout
    found = set()
    for line in out.splitlines():
        m = re.search(r"\binet6? (\S+)/\d+ .*?scope (\w+)", line)
        if m and m.group(2) != "host" and (version == 4 or m.group(2) == "global"):
            found.add(m.group(1))
    return found


@pytest.mark.parametrize("host, loopback, version", [
    ("0.0.0.0", "127.0.0.1", 4), ("::", "[::1]", 6)])
def test_app_on_every_interface_prints_the_network_addresses_and_the_warning(
        host, loopback, version):
    proc, url = start_app("--host", host, loopback=loopback)  # answers on loopback: it serves
    try:
        port = int(url.rstrip("/").rsplit(":", 1)[1])
        # The banner follows the server's start: wait for its last line.
        deadline = time.monotonic() + 30
        while WARNING not in (out := proc.log_paths[0].read_text()):
            assert proc.poll() is None and time.monotonic() < deadline, out
            time.sleep(0.1)
    finally:
        stop_app(proc)
    assert "Traceback" not in app_stderr(proc)
    lines = out.splitlines()
    assert sum(line.startswith(WARNING) for line in lines) == 1, out
    urls = listed(lines)
    shown = set()
    for u in urls:
        m = re.fullmatch(r"http://\[?([0-9a-fA-F:.]+)\]?:(\d+)", u)
        assert m is not None and int(m.group(2)) == port, u
        address = IP(m.group(1))
        assert address.version == version and not address.is_loopback, u
        shown.add(str(address))
    assert "localhost" not in out and "127.0.0.1" not in out and "[::1]" not in out
    expected = iproute_addresses(version)
    if expected is None:  # no iproute2 here: compare with this process's own reading
        expected = {str(a.ip) for a in interface_addresses() if a.ip.version == version}
    # The ioctl gives each interface's primary IPv4 address, iproute2 all of them.
    assert shown <= expected and bool(shown) == bool(expected), (shown, expected)
    if not shown:
        assert f"no IPv{version} network address" in out
