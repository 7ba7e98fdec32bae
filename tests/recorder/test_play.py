"""`crowdnav-play` on bad input: one clear line, exit status 2, no viewer started."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest

from crowdnav_bench.recorder import play

needs_viewer = pytest.mark.skipif(
    importlib.util.find_spec("rerun_cli") is None, reason="rerun-sdk's viewer is not installed"
)


@pytest.mark.parametrize(
    ("make", "args", "message"),
    [
        (None, ["missing.rrd"], "does not exist"),
        ("dir", ["a_dir"], "is not a file"),
        ("empty", ["empty.rrd"], "is empty"),
        ("text", ["notes.rrd"], "is not a rerun recording"),
        ("rrd", ["ok.rrd", "--port", "5"], "--port applies to --web only"),
        ("rrd", ["ok.rrd", "--web", "--port", "70000"], "out of range"),
        ("rrd", ["ok.rrd", "--web", "--port", "x"], "invalid int value"),
        (None, [], "required: file"),
    ],
)
def test_bad_input_is_one_line_and_status_2(tmp_path, monkeypatch, capsys, make, args, message):
    monkeypatch.chdir(tmp_path)
    if make == "dir":
        (tmp_path / "a_dir").mkdir()
    elif make == "empty":
        (tmp_path / "empty.rrd").write_bytes(b"")
    elif make == "text":
        (tmp_path / "notes.rrd").write_text("not a recording\n")
    elif make == "rrd":
        (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    started = []
    monkeypatch.setattr(play, "_run", lambda command: started.append(command) or 0)
    assert play.main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("crowdnav-play: error: ") and message in err
    assert err.count("\n") == 1
    assert not started


def test_a_port_in_use_is_refused(tmp_path, capsys, monkeypatch):
    import socket

    (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    monkeypatch.setattr(play, "_run", lambda command: pytest.fail("viewer started"))
    with socket.socket() as busy:
        busy.bind((play.HOST, 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert play.main([str(tmp_path / "ok.rrd"), "--web", "--port", str(port)]) == 2
    assert "is not free" in capsys.readouterr().err


@needs_viewer
def test_web_binds_localhost_only(tmp_path, monkeypatch, capsys):
    """The command handed to the viewer: web viewer and gRPC both on 127.0.0.1."""
    (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    started = []
    monkeypatch.setattr(play, "_run", lambda command: started.append(command) or 0)
    assert play.main([str(tmp_path / "ok.rrd"), "--web", "--port", "0"]) == 2  # 0: out of range
    port = play.free_port(avoid=0)
    assert play.main([str(tmp_path / "ok.rrd"), "--web", "--port", str(port)]) == 0
    (command,) = started
    assert command[command.index("--bind") + 1] == "127.0.0.1"
    assert command[command.index("--web-viewer-port") + 1] == str(port)
    assert command[-1] == str(tmp_path / "ok.rrd")
    assert (
        f"http://127.0.0.1:{port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A" in capsys.readouterr().out
    )


@needs_viewer
def test_native_viewer_gets_the_file(tmp_path, monkeypatch):
    (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    started = []
    monkeypatch.setattr(play, "_run", lambda command: started.append(command) or 0)
    assert play.main([str(tmp_path / "ok.rrd")]) == 0
    assert started[0][-1] == str(tmp_path / "ok.rrd") and "--web-viewer" not in started[0]


def test_missing_viewer_is_a_clear_error(tmp_path, monkeypatch, capsys):
    (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "rerun_cli" else real(name, *a),
    )
    assert play.main([str(tmp_path / "ok.rrd")]) == 2
    assert "needs rerun-sdk: pip install 'rerun-sdk==0.41.*'" in capsys.readouterr().err


def test_module_entry_point_exit_status(tmp_path):
    """The real process, as the console script runs it."""
    done = subprocess.run(
        [sys.executable, "-m", "crowdnav_bench.recorder.play", str(tmp_path / "nope.rrd")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert done.returncode == 2
    assert (
        done.stderr.strip()
        == f"crowdnav-play: error: {str(tmp_path / 'nope.rrd')!r} does not exist"
    )
