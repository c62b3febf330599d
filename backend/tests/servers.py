"""Real `tracklabel serve` processes for tests and benchmarks: free ports, start, wait until
ready, stop (the process and anything it started)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# The venv's entry point when there is one (benchmarks, `make`), else this interpreter's.
_VENV_CLI = ROOT / ".venv" / "bin" / "tracklabel"
CLI = [str(_VENV_CLI)] if _VENV_CLI.exists() else [sys.executable, "-m", "tracklabel.cli"]


_last_port = [0]


def free_port() -> int:
    """A port nothing listens on now: the kernel's pick among the ephemeral ones, or the first
    free one of ``TRACKLABEL_TEST_PORTS`` ("8850-8859") when set (a shared machine's share)."""
    span = os.environ.get("TRACKLABEL_TEST_PORTS")
    candidates = [0]
    if span:
        lo, _, hi = span.partition("-")
        ports = list(range(int(lo), int(hi or lo) + 1))
        # Round robin: a port just handed out may not be listened on yet.
        start = (ports.index(_last_port[0]) + 1) % len(ports) if _last_port[0] in ports else 0
        candidates = ports[start:] + ports[:start]
    for candidate in candidates:
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", candidate))
            except OSError:
                continue
            _last_port[0] = int(s.getsockname()[1])
            return _last_port[0]
    raise RuntimeError(f"no free port in TRACKLABEL_TEST_PORTS={span}")


def wait_ready(base: str, path: str = "/healthz", timeout: float = 10.0) -> None:
    """Wait until ``base + path`` answers 200."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(f"{base}{path}", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError(f"the server at {base} did not become ready in {timeout:.0f} s")
        time.sleep(0.05)


@dataclass(frozen=True)
class Server:
    base: str
    port: int
    log: Path | None  # its stderr (every log line), when kept

    def log_lines(self) -> list[str]:
        return self.log.read_text().splitlines() if self.log is not None else []


def _start(
    env: Mapping[str, str], port: int, log: Path | None, args: tuple[str, ...]
) -> subprocess.Popen[bytes]:
    with open(log or os.devnull, "a") as err:  # appended: a restarted server keeps the lines
        return subprocess.Popen(
            [*CLI, "serve", "--port", str(port), *args],
            env={**os.environ, **env},
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,  # its own process group: stopped with all it started
        )


def _wait(proc: subprocess.Popen[bytes], base: str, path: str, timeout: float) -> None:
    try:
        wait_ready(base, path, timeout)
    except RuntimeError:
        if proc.poll() is not None:
            raise RuntimeError(f"the server at {base} exited with {proc.returncode}") from None
        raise


def _stop(proc: subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=15)


@contextmanager
def running_servers(
    n: int,
    env: Mapping[str, str],
    *,
    log_dir: Path | None = None,
    ready_path: str = "/healthz",
    timeout: float = 30.0,
    args: tuple[str, ...] = (),
) -> Iterator[list[Server]]:
    """``n`` `tracklabel serve` processes (``env`` added to this process's environment),
    started together; typically on one database and one media directory."""
    procs: list[subprocess.Popen[bytes]] = []
    servers: list[Server] = []
    try:
        for i in range(n):
            port = free_port()
            log = None if log_dir is None else log_dir / f"server-{i}.log"
            procs.append(_start(env, port, log, args))
            servers.append(Server(f"http://127.0.0.1:{port}", port, log))
        for proc, server in zip(procs, servers, strict=True):
            _wait(proc, server.base, ready_path, timeout)
        yield servers
    finally:
        for proc in procs:
            _stop(proc)


@contextmanager
def running_server(
    env: Mapping[str, str],
    *,
    log: Path | None = None,
    ready_path: str = "/healthz",
    timeout: float = 30.0,
    args: tuple[str, ...] = (),
) -> Iterator[Server]:
    """One `tracklabel serve`; its stderr goes to ``log`` when given."""
    port = free_port()
    proc = _start(env, port, log, args)
    try:
        server = Server(f"http://127.0.0.1:{port}", port, log)
        _wait(proc, server.base, ready_path, timeout)
        yield server
    finally:
        _stop(proc)


@dataclass
class Killable:
    """A `tracklabel serve` that a test may kill outright (SIGKILL: no shutdown, no cleanup,
    as a crash or the OOM killer would) and start again on the same port."""

    env: Mapping[str, str]
    server: Server
    timeout: float
    proc: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        assert self.proc is None or self.proc.poll() is not None
        self.proc = _start(self.env, self.server.port, self.server.log, ())
        _wait(self.proc, self.server.base, "/healthz", self.timeout)

    def kill(self) -> None:
        assert self.proc is not None
        os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=15)


@contextmanager
def killable_server(
    env: Mapping[str, str], *, log: Path | None = None, timeout: float = 60.0
) -> Iterator[Killable]:
    """One `tracklabel serve`, started; stopped at the end whatever the test did to it."""
    port = free_port()
    handle = Killable(env, Server(f"http://127.0.0.1:{port}", port, log), timeout)
    try:
        handle.start()
        yield handle
    finally:
        if handle.proc is not None:
            _stop(handle.proc)


def nginx_binary() -> str | None:
    found = shutil.which("nginx")
    if found:
        return found
    return next((p for p in ("/usr/sbin/nginx", "/usr/local/sbin/nginx") if Path(p).exists()), None)


def local_proxy_conf(upstreams: list[int], port: int, media_root: Path, tmp: Path) -> str:
    """deploy/nginx.conf as it runs in docker-compose, pointed at servers on this machine:
    the upstream is their ports instead of Docker's DNS name (``resolve`` needs nginx 1.27.3,
    which the image has and Debian 12's 1.22 has not), the media directory and every path
    nginx writes are under ``tmp``."""
    conf = (ROOT / "deploy" / "nginx.conf").read_text()
    temp = "".join(
        f"{kind}_temp_path {tmp / kind}; "
        for kind in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi")
    )
    for old, new in (
        ("pid /tmp/nginx.pid;", f"pid {tmp / 'nginx.pid'};"),
        ("resolver 127.0.0.11 valid=10s ipv6=off;", temp),
        ("server app:8000 resolve;", "".join(f"server 127.0.0.1:{p}; " for p in upstreams)),
        ("listen 8080;", f"listen 127.0.0.1:{port};"),
        ("access_log /dev/stdout tracklabel;", f"access_log {tmp / 'access.log'} tracklabel;"),
        ("proxy_cache_path /tmp/nginx-frame-access", f"proxy_cache_path {tmp / 'frame-access'}"),
        ("root /data/media;", f"root {media_root};"),
    ):
        assert old in conf, f"deploy/nginx.conf no longer has {old!r}: update tests/servers.py"
        conf = conf.replace(old, new)
    if os.geteuid() == 0:
        # nginx started by root runs its workers as nobody, who cannot read a private
        # temporary folder (as another user, the workers are that user)
        conf = "user root;\n" + conf
    return conf


def proxy_command(
    nginx: str, upstreams: list[int], port: int, media_root: Path, tmp: Path
) -> list[str]:
    """Write local_proxy_conf to ``tmp``/nginx.conf; the command running nginx on it in the
    foreground (its error log in ``tmp``). Also e2e/nginx-proxy.py's, for the benchmarks."""
    conf = tmp / "nginx.conf"
    conf.write_text(local_proxy_conf(upstreams, port, media_root, tmp))
    logs = f"daemon off; error_log {tmp / 'error.log'};"
    return [nginx, "-p", str(tmp), "-c", str(conf), "-g", logs]


@contextmanager
def running_proxy(
    upstreams: list[int], media_root: Path, tmp: Path, timeout: float = 30.0
) -> Iterator[Server]:
    """nginx with deploy/nginx.conf (see local_proxy_conf) in front of ``upstreams``; its
    access log is ``tmp``/access.log."""
    nginx = nginx_binary()
    if nginx is None:
        raise RuntimeError("nginx is not installed")
    port = free_port()
    proc = subprocess.Popen(
        proxy_command(nginx, upstreams, port, media_root, tmp),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        server = Server(f"http://127.0.0.1:{port}", port, tmp / "access.log")
        _wait(proc, server.base, "/healthz", timeout)
        yield server
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=15)
