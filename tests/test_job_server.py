"""The warm job server (vtdaf.job_server): a forwarded job behaves as the fresh interpreter it replaces.

Each test runs a small script in a fresh interpreter, as Snakemake runs a workflow script, with the server's
socket in its environment.  The script hands itself to the server and, once it runs as the job, reports
what a process can see of itself: its pid, streams, directory, environment, umask, exit status.  The
reference is the same script run in its own process (no server), and, for the workflow's real scripts,
``tests/test_workflow.py``: the small grid run with the server (-j2) and without it (-j1) writes the same
Parquet bytes.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vtdaf import job_server

CLIENT = '''
import json, os, sys
from vtdaf import job_server
status = job_server.forward(int(os.environ.get("CLIENT_THREADS", "1")))
if status is not None:
    os._exit(status)
mode = sys.argv[1]
if mode == "info":
    import signal
    print(json.dumps({"pid": os.getpid(), "in_job": os.environ.get(job_server.ENV_IN_JOB),
                      "sigint_ignored": signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
                      "cwd": os.getcwd(), "var": os.environ.get("JOB_SERVER_TEST_VAR"),
                      "pandas": "pandas" in sys.modules, "argv": sys.argv[1:]}))
    print("a line on stderr", file=sys.stderr)
    with open("written.txt", "w") as f:
        f.write("x")
elif mode == "exit":
    sys.exit(int(sys.argv[2]))
elif mode == "raise":
    raise RuntimeError("raised in the job")
elif mode == "sleep":
    with open(sys.argv[2], "w") as f:
        f.write(str(os.getpid()))
    import time
    try:
        time.sleep(300)
    finally:
        with open(sys.argv[2] + ".finally", "w") as f:
            f.write("ran")
'''

# The server imports numpy, numba, pyarrow, pandas, scipy and matplotlib before it listens: 2.5 s on the
# project's AMD EPYC beside a workflow run.  A server that has not listened after this is hung.
LISTEN_HANG_S = 120


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """One server for the module's tests, started with the environment :func:`vtdaf.job_server.start` gives
    it, but not through it (that one is the Snakemake process's, tested below)."""
    d = tmp_path_factory.mktemp("job_server")
    log, path = d / "server.log", str(d / "socket")
    env = {**os.environ, **job_server.ONE_THREAD_ENV, **job_server.SCRIPT_ENV_DEFAULTS}
    with open(log, "w") as f:
        proc = subprocess.Popen([*job_server.SERVER_COMMAND, path], stdin=subprocess.PIPE, stdout=f, stderr=f,
                                env=env, start_new_session=True)
    deadline = time.monotonic() + LISTEN_HANG_S
    while not Path(path).exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert Path(path).exists(), log.read_text()
    yield {"path": path, "log": log, "dir": d}
    proc.stdin.close()
    proc.wait(timeout=60)


def _fresh_signals(ignore_sigint=False):
    """For preexec_fn: SIGINT as a foreground process has it (a background one, or an xdist worker's child,
    may start with it ignored), or ignored."""
    def preexec():
        signal.signal(signal.SIGINT, signal.SIG_IGN if ignore_sigint else signal.SIG_DFL)
    return preexec


def client_env(server, env=None) -> dict:
    """A one-thread job's environment (as Snakemake gives it) with the server's socket and ``env``."""
    out = {**os.environ, **job_server.ONE_THREAD_ENV, **job_server.SCRIPT_ENV_DEFAULTS,
           job_server.ENV_SOCKET: server["path"], **(env or {})}
    out.pop(job_server.ENV_IN_JOB, None)
    return out


def run_client(server, tmp_path, *args, env=None, umask=None, timeout=120, ignore_sigint=False):
    script = tmp_path / "client.py"
    script.write_text(CLIENT)
    proc = subprocess.Popen([sys.executable, str(script), *args], cwd=tmp_path, env=client_env(server, env),
                            text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: (_fresh_signals(ignore_sigint)(),
                                                os.umask(umask) if umask is not None else None))
    out, err = proc.communicate(timeout=timeout)
    return proc, out, err


def test_a_forwarded_job_runs_warm_with_the_clients_streams_directory_environment_and_umask(server, tmp_path):
    proc, out, err = run_client(server, tmp_path, "info", "x y", env={"JOB_SERVER_TEST_VAR": "seen"}, umask=0o027)
    assert proc.returncode == 0, err
    info = json.loads(out)
    assert info["pid"] != proc.pid and info["in_job"] == "1"  # another process, the job's fork
    assert info["pandas"]  # imported by the server, never by this script
    assert info["cwd"] == str(tmp_path) and info["var"] == "seen" and info["argv"] == ["info", "x y"]
    assert err.strip() == "a line on stderr"
    assert (tmp_path / "written.txt").stat().st_mode & 0o777 == 0o640  # 0o666 under the umask 0o027
    assert not info["sigint_ignored"]


def test_a_signal_ignored_by_the_clients_process_is_ignored_by_the_job(server, tmp_path):
    """A process started with SIGINT ignored (a background job of a shell) starts a fresh interpreter that
    ignores it: so does the forwarded job."""
    forwarded = json.loads(run_client(server, tmp_path, "info", ignore_sigint=True)[1])
    alone = json.loads(run_client({"path": str(tmp_path / "no-socket")}, tmp_path, "info", ignore_sigint=True)[1])
    assert forwarded["in_job"] == "1" and alone["in_job"] is None
    assert forwarded["sigint_ignored"] and alone["sigint_ignored"]


def test_without_a_server_the_job_runs_in_its_own_process(server, tmp_path):
    proc, out, err = run_client({"path": str(tmp_path / "no-socket")}, tmp_path, "info")
    info = json.loads(out)
    assert proc.returncode == 0 and info["pid"] == proc.pid and info["in_job"] is None and not info["pandas"]


@pytest.mark.parametrize("env, why", [({"CLIENT_THREADS": "2"}, None),
                                      ({"OMP_NUM_THREADS": "4"}, "OMP_NUM_THREADS"),
                                      ({"NUMBA_BOUNDSCHECK": "1"}, "NUMBA_BOUNDSCHECK")])
def test_a_job_unlike_a_fresh_interpreter_of_the_servers_runs_in_its_own_process(server, tmp_path, env, why):
    proc, out, _ = run_client(server, tmp_path, "info", env=env)
    assert proc.returncode == 0 and json.loads(out)["pid"] == proc.pid
    if why:
        assert f"environment differs in {why}" in server["log"].read_text()


def served(server, status=None) -> int:
    """How many client.py jobs the server's log reports (with that status)."""
    code = r"\d+" if status is None else str(status)
    return len(re.findall(rf"client\.py: pid \d+, status {code},", server["log"].read_text()))


@pytest.mark.parametrize("args, status, text", [(("exit", "0"), 0, ""), (("exit", "3"), 3, ""),
                                                (("raise",), 1, "RuntimeError: raised in the job")])
def test_the_exit_status_and_traceback_are_a_fresh_interpreters(server, tmp_path, args, status, text):
    before = served(server, status)
    forwarded = run_client(server, tmp_path, *args)
    assert served(server, status) == before + 1  # it ran in the server's fork
    alone = run_client({"path": str(tmp_path / "no-socket")}, tmp_path, *args)
    assert forwarded[0].returncode == alone[0].returncode == status
    assert text in forwarded[2] and text in alone[2]
    assert forwarded[2].strip().splitlines()[-1:] == alone[2].strip().splitlines()[-1:]


def _start_sleeper(server, tmp_path, name):
    script = tmp_path / "client.py"
    script.write_text(CLIENT)
    pid_file = tmp_path / name
    proc = subprocess.Popen([sys.executable, str(script), "sleep", str(pid_file)], cwd=tmp_path,
                            env=client_env(server), stderr=subprocess.PIPE, text=True,
                            preexec_fn=_fresh_signals())
    deadline = time.monotonic() + 60
    while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return proc, pid_file, int(pid_file.read_text())


def test_ctrl_c_reaches_the_job_as_it_would_a_fresh_interpreter(server, tmp_path):
    """SIGINT to the waiting process is passed on: the job's KeyboardInterrupt runs its finally block, and the
    status is the shell's 130 for a process ended by SIGINT (a fresh interpreter re-raises SIGINT on itself)."""
    proc, pid_file, job = _start_sleeper(server, tmp_path, "job.pid")
    assert job != proc.pid
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGINT and "KeyboardInterrupt" in err
    assert (tmp_path / "job.pid.finally").read_text() == "ran"
    alone, _, pid = _start_sleeper({"path": str(tmp_path / "no-socket")}, tmp_path, "alone.pid")
    assert pid == alone.pid
    time.sleep(0.2)  # into its sleep
    alone.send_signal(signal.SIGINT)
    _, err = alone.communicate(timeout=60)
    assert alone.returncode == -signal.SIGINT and "KeyboardInterrupt" in err
    assert (tmp_path / "alone.pid.finally").read_text() == "ran"


def test_two_messages_in_one_read_are_two_messages():
    """The status can arrive in the same read as the pid: each message is read to its own length."""
    a, b = socket.socketpair()
    with a, b:
        job_server._send(a, {"pid": 12})
        job_server._send(a, {"status": 0})
        time.sleep(0.05)
        assert job_server._receive(b) == {"pid": 12}
        assert job_server._receive(b) == {"status": 0}
        a.close()
        with pytest.raises(ValueError):
            job_server._receive(b)


def test_a_killed_client_takes_its_job_with_it(server, tmp_path):
    proc, pid_file, job = _start_sleeper(server, tmp_path, "job.pid")
    assert job != proc.pid
    os.kill(job, 0)  # running
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            os.kill(job, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    with pytest.raises(ProcessLookupError):
        os.kill(job, 0)
    assert f"pid {job}: its job's process ended first" in server["log"].read_text()


def test_switched_off_or_on_a_cluster_no_server_starts(monkeypatch):
    monkeypatch.setenv(job_server.ENV_SWITCH, "off")
    monkeypatch.setenv(job_server.ENV_SOCKET, "/nonexistent/another-runs-socket")
    assert job_server.start(None) is None
    assert job_server.ENV_SOCKET not in os.environ  # nor does a job reach another run's server
    monkeypatch.delenv(job_server.ENV_SWITCH)

    class ClusterWorkflow:
        local_exec = False

    assert job_server.start(ClusterWorkflow()) is None


def test_stop_ends_the_server_and_removes_its_socket(tmp_path):
    path = job_server.start(None, log_path=str(tmp_path / "log"))
    proc = job_server._server[0]
    deadline = time.monotonic() + LISTEN_HANG_S
    while not Path(path).exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    job_server.stop()
    assert proc.poll() is not None and not Path(path).parent.exists()
    assert job_server.ENV_SOCKET not in os.environ
    assert "stopped" in (tmp_path / "log").read_text()
