"""`crowdnav-play FILE.rrd [--web] [--port N]`: watch a recorded run.

Without ``--web`` it opens the native viewer that rerun-sdk installs. With ``--web`` it serves
the web viewer and the recording on this machine only (127.0.0.1): open the printed address in
a browser, or forward the port over ssh from a headless machine. Once the input checks out this
process becomes the viewer, so the exit status is the viewer's own; bad input exits with 2 and
one line naming the problem.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import socket
import subprocess
import sys
from pathlib import Path
from typing import NoReturn
from urllib.parse import quote

HOST = "127.0.0.1"
DEFAULT_WEB_PORT = 9090
RRD_MAGIC = b"RRF"  # first bytes of every .rrd stream (then a format digit: "RRF2" today)


class UsageError(Exception):
    """Bad input; printed on one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="crowdnav-play", description=__doc__.splitlines()[0])
    p.add_argument("file", help="a recording written by crowdnav-eval --record")
    p.add_argument("--web", action="store_true", help=f"serve the web viewer on {HOST}")
    p.add_argument(
        "--port",
        type=int,
        default=None,
        help=f"web viewer port with --web (default {DEFAULT_WEB_PORT}); the recording is "
        "served on the next free port",
    )
    return p


def check_recording(path: str | Path) -> Path:
    """The path, if it is a readable .rrd recording; UsageError naming the problem."""
    p = Path(path)
    if not p.exists():
        raise UsageError(f"{str(path)!r} does not exist")
    if not p.is_file():
        raise UsageError(f"{str(path)!r} is not a file")
    try:
        with p.open("rb") as fh:
            head = fh.read(len(RRD_MAGIC))
    except OSError as exc:
        raise UsageError(f"cannot read {str(path)!r}: {exc.strerror}") from exc
    if not head:
        raise UsageError(f"{str(path)!r} is empty, not a rerun recording (.rrd)")
    if head != RRD_MAGIC:
        raise UsageError(f"{str(path)!r} is not a rerun recording (.rrd)")
    return p


def check_port(port: int) -> int:
    if not 1 <= port <= 65535:
        raise UsageError(f"--port {port} is out of range 1..65535")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((HOST, port))
        except OSError as exc:
            raise UsageError(f"port {port} on {HOST} is not free ({exc.strerror})") from exc
    return port


def free_port(avoid: int) -> int:
    """A port the OS reports free on `HOST` (it may be taken again before the viewer binds it;
    the viewer then fails with its own message)."""
    while True:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind((HOST, 0))
            port = s.getsockname()[1]
        if port != avoid:
            return port


def viewer_command() -> list[str]:
    """The ``rerun`` executable rerun-sdk ships (its ``rerun_cli`` package), not whatever
    ``rerun`` is first on PATH."""
    from crowdnav_bench.deps import needs

    try:
        spec = importlib.util.find_spec("rerun_cli")
    except (ImportError, ValueError):
        spec = None
    if spec is None or spec.origin is None:
        raise UsageError(f"the rerun viewer is not installed ({needs('rerun_cli')})")
    binary = Path(spec.origin).with_name("rerun")
    return [str(binary)] if binary.is_file() else [sys.executable, "-m", "rerun_cli"]


def web_url(web_port: int, grpc_port: int) -> str:
    proxy = f"rerun+http://{HOST}:{grpc_port}/proxy"
    return f"http://{HOST}:{web_port}/?url={quote(proxy, safe='')}"


def web_command(path: Path, web_port: int, grpc_port: int) -> list[str]:
    return [
        *viewer_command(),
        "--web-viewer",
        "--bind",
        HOST,
        "--web-viewer-port",
        str(web_port),
        "--port",
        str(grpc_port),
        str(path),
    ]


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        path = check_recording(args.file)
        if args.port is not None and not args.web:
            raise UsageError("--port applies to --web only")
        if args.web:
            web_port = check_port(args.port if args.port is not None else DEFAULT_WEB_PORT)
            grpc_port = free_port(avoid=web_port)
            command = web_command(path, web_port, grpc_port)
            print(f"crowdnav-play: serving {path} at {web_url(web_port, grpc_port)}")
            print("crowdnav-play: Ctrl+C stops the server", flush=True)
        else:
            command = [*viewer_command(), str(path)]
    except UsageError as exc:
        print(f"crowdnav-play: error: {exc}", file=sys.stderr)
        return 2
    return _run(command)


def _run(command: list[str]) -> int:
    """Become the viewer (POSIX): signals then reach it directly, so stopping this process
    (Ctrl+C, SIGTERM from a test or a supervisor) stops the server and leaves no orphan."""
    if os.name == "posix":
        sys.stdout.flush()
        sys.stderr.flush()
        os.execv(command[0], command)
    process = subprocess.Popen(command)
    try:
        return process.wait()
    except KeyboardInterrupt:
        process.terminate()
        try:
            process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            process.kill()
        return 130


if __name__ == "__main__":
    sys.exit(main())
