"""A warm interpreter for a local run's jobs: each script starts in a fork of a process that has already
imported numpy, numba, pyarrow, pandas, scipy, matplotlib and vtdaf, instead of importing them anew.

Why.  A workflow job is a fresh ``python`` process.  Before a dynamics job reaches its first step it has
spent 0.5-0.8 s importing and 0.1 s loading its kernel, on the project's AMD EPYC machine; ``realisations:
10`` over the paper's grid runs 1,711 jobs, and their imports were a quarter of its job time
(``docs/benchmarks.md``, "A warm interpreter for the jobs").

How.

1. The Snakefile's ``onstart`` calls :func:`start`. It starts the server (:data:`SERVER_COMMAND`) in a
   session of its own, with the thread counts of a one-thread job. The server imports :data:`PRELOAD` and
   listens on a Unix socket in a private directory. The socket's path goes into the environment that the
   jobs inherit (:data:`ENV_SOCKET`).  Whenever numba's cache of the kernels has changed and then stayed
   the same for :data:`CACHE_SETTLE_S` (the model stage compiles them into it in a fresh clone), the
   server loads them from it before its next fork (:mod:`vtdaf.model.kernels.preload`), so that a job
   finds them loaded.
2. Snakemake still runs every job as before, ``python <script>`` with its preamble. The script's first
   call, :func:`vtdaf.workflow_support.start_script`, calls :func:`forward`. It sends the server the
   job's arguments, working directory, environment, umask and ``sys.path``, and its three standard
   streams (the file descriptors themselves, over the socket).
3. The server forks a supervisor; the supervisor forks the job. The job takes the streams, the directory,
   the environment and the umask. It runs the same script file from its first line (:mod:`runpy`), as a
   fresh interpreter would, and exits as one would.
4. The script's own process waits and exits with the job's status.  It passes on to the job the signals
   it gets (:data:`RELAYED_SIGNALS`: Ctrl-C, Snakemake cancelling the job), so the job ends as a fresh
   interpreter would on them.  If that process ends first (SIGKILL), the supervisor kills the job; and a
   job dies with its supervisor.

What stays a fresh interpreter's.  A job is forwarded only when a fresh interpreter would have imported the
same things: the same Python, the same vtdaf, and the same values of every environment variable that the
preloaded libraries or the interpreter read at start (:data:`IMPORT_ENV_PREFIXES`: thread counts, numba's,
pyarrow's, matplotlib's, Python's, the locale).  A job with more than one thread is never forwarded.
Otherwise, and whenever no server answers, the job runs in its own process, as it always did.  The tables
come out as the same bytes either way: ``tests/test_workflow.py`` runs the small grid both ways, and
``tests/test_job_server.py`` checks a forwarded job's streams, directory, environment, umask and exit
status against a fresh interpreter's.

What changes.  Snakemake's benchmark files measure the process that Snakemake started. For a forwarded
job the wall time is right, but the CPU time and the RSS are those of the waiting process; the server's log
gives each job's own CPU time.  The jobs run the vtdaf code the server imported when the run started: an
edit to the package during a run reaches the next run, not the jobs still to come of this one.  Setting
``VTDAF_JOB_SERVER=off`` runs every job in its own process, for instance to measure the jobs' resources.
The server lives as long as the run: ``onsuccess`` and ``onerror`` stop it, and it ends by itself when
Snakemake's process ends.  It is never started on a cluster (``--executor``), whose jobs run on other
machines.  Its log is ``logs/job_server.log``.

Standard library only at import: the Snakefile imports this module.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import struct
import sys
import time

__all__ = ["start", "stop", "forward", "serve", "ENV_SOCKET", "ENV_SWITCH"]

#: Where a job finds the server: the socket's path, set by :func:`start` in the environment jobs inherit.
ENV_SOCKET = "VTDAF_JOB_SERVER_SOCKET"
#: ``off`` (or ``0``, ``no``, ``false``) before ``snakemake``: no server, every job in its own process.
ENV_SWITCH = "VTDAF_JOB_SERVER"
#: Set in a forwarded job's environment, so that the job itself (and what it starts) runs where it is.
ENV_IN_JOB = "VTDAF_JOB_SERVER_JOB"

#: What the server imports before it listens: what the workflow's scripts import, the heavy part first.
PRELOAD = (
    "numpy", "numba", "pyarrow", "pyarrow.parquet", "pandas", "scipy.stats", "scipy.optimize",
    "snakemake.script", "snakemake.logging", "snakemake.iocontainers",
    "vtdaf.workflow_support", "vtdaf.io", "vtdaf.tables", "vtdaf.model.prepared", "vtdaf.model.kernels.explicit",
    "vtdaf.stats.study", "vtdaf.figures",
)

#: Environment variables that the preloaded libraries read when imported (all variables that start with
#: one of these).  A job whose values differ from the server's runs in its own process.
IMPORT_ENV_PREFIXES = ("OMP_", "OPENBLAS_", "GOTO_", "MKL_", "VECLIB_", "NUMEXPR_", "NUMBA_", "ARROW_",
                       "PYTHON", "MPL", "NPY_", "NUMPY_", "SCIPY_", "ROCKET_FFT", "LD_", "LC_", "LANG", "TZ",
                       "HOME", "XDG_", "KMP_", "BLIS_", "MALLOC_", "GLIBC_TUNABLES")

#: The thread variables Snakemake sets for a job from its ``threads`` (here: one), and those that
#: :func:`vtdaf.workflow_support.start_script` sets before anything is imported.
ONE_THREAD_ENV = {name: "1" for name in ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                         "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS",
                                         "NUMBA_NUM_THREADS")}
SCRIPT_ENV_DEFAULTS = {"ARROW_DEFAULT_MEMORY_POOL": "system"}

#: Threads that the preloaded libraries start and that survive a fork by their own design: pyarrow's
#: bundled jemalloc starts a purging thread when loaded, and re-creates it in a forked child on demand
#: (jemalloc's fork handlers; the jobs allocate through the system allocator anyway, SCRIPT_ENV_DEFAULTS).
FORK_SAFE_THREADS = frozenset({"jemalloc_bg_thd"})

#: The vtdaf package this module belongs to (a job and the server must run the same one).
_PACKAGE = os.path.dirname(os.path.abspath(__file__))

#: The server's command line, its socket's path to follow.  Not ``python -m``: a ``__main__`` block calling
#: :func:`serve` would make every script's rerun triggers (:mod:`vtdaf.workflow_imports`) the whole package.
SERVER_COMMAND = (sys.executable, "-c", "import sys; from vtdaf.job_server import serve; serve(sys.argv[1])")

#: The signals the waiting process passes on to its job.
RELAYED_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: How long [s] the kernels' cache must stay unchanged before the server loads it: numba writes an entry's
#: index before its data, so a cache read between the two could find an older build's data file.
CACHE_SETTLE_S = 2.0

_OFF = ("off", "0", "no", "false")
_HEADER = struct.Struct("!I")
_server = None  # the running server (subprocess.Popen) and its directory, in the Snakemake process


# --- in the Snakemake process: start and stop ---------------------------------------------------------


def start(workflow=None, log_path: str = "logs/job_server.log") -> str | None:
    """Start the server for a local run (the Snakefile's ``onstart``) and put its socket's path in the
    environment the jobs inherit.  Returns the path, or None when there is no server: switched off
    (:data:`ENV_SWITCH`), a cluster run, or already running.  Does not wait for it: the jobs that start
    before the server listens run in their own processes."""
    global _server
    if _server is not None:
        return None
    if _switched_off() or (workflow is not None and not getattr(workflow, "local_exec", False)):
        os.environ.pop(ENV_SOCKET, None)  # nor another run's server, whose socket this process inherited
        return None
    import subprocess
    import tempfile

    env = {**os.environ, **ONE_THREAD_ENV}
    for name, value in SCRIPT_ENV_DEFAULTS.items():
        env.setdefault(name, value)
    env.pop(ENV_SOCKET, None)
    try:
        directory = tempfile.mkdtemp(prefix="vtdaf-jobs-")  # mode 0700: only this user's jobs connect
        path = os.path.join(directory, "socket")
        os.makedirs(os.path.dirname(log_path) or ".", exist_ok=True)
        with open(log_path, "a") as log:
            # its stdin is a pipe from this process: when this process ends, however, the server sees the end
            proc = subprocess.Popen([*SERVER_COMMAND, path], stdin=subprocess.PIPE, stdout=log, stderr=log,
                                    env=env, start_new_session=True)
    except OSError as exc:  # the run goes on, every job in its own process
        print(f"vtdaf job server not started ({exc}); every job runs in its own process", file=sys.stderr)
        return None
    _server = (proc, directory)
    os.environ[ENV_SOCKET] = path
    return path


def stop(timeout_s: float = 5.0) -> None:
    """Stop the server :func:`start` started (the Snakefile's ``onsuccess`` and ``onerror``), and remove its
    socket.  Jobs still running finish and report to their processes."""
    global _server
    os.environ.pop(ENV_SOCKET, None)
    if _server is None:
        return
    import shutil
    import subprocess

    proc, directory = _server
    _server = None
    proc.stdin.close()  # the server's signal to stop listening
    try:
        proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    shutil.rmtree(directory, ignore_errors=True)


def _switched_off() -> bool:
    return os.environ.get(ENV_SWITCH, "").strip().lower() in _OFF


# --- in a job: hand it to the server ----------------------------------------------------------------


def forward(threads: int) -> int | None:
    """Hand this job (the running script) to the server; returns its exit status, or None when the job
    is to run in this process: no server, a job with ``threads`` > 1, the job itself, a server that refuses
    it (module docstring).  Call it before the script imports or writes anything."""
    path = os.environ.get(ENV_SOCKET)
    if not path or os.environ.get(ENV_IN_JOB) or int(threads) != 1 or _switched_off():
        return None
    try:
        conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        conn.connect(path)
    except OSError:
        return None
    umask = os.umask(0o022)
    os.umask(umask)
    # signals this process was started with ignored (a background job's SIGINT): ignored in the job too
    ignored = [int(s) for s in RELAYED_SIGNALS if signal.getsignal(s) == signal.SIG_IGN]
    request = {"argv": sys.argv, "cwd": os.getcwd(), "env": dict(os.environ), "umask": umask,
               "path": sys.path, "executable": sys.executable, "vtdaf": _PACKAGE, "ignored": ignored}
    with conn:
        try:
            _send(conn, request, fds=[0, 1, 2])
            reply = _receive(conn)
        except (OSError, ValueError, TypeError):
            return None  # no job started: the supervisor's job dies with it (PR_SET_PDEATHSIG)
        if "pid" not in reply:
            return None  # refused: the server's log says why
        pid = reply["pid"]

        # a signal to this process (Ctrl-C, Snakemake cancelling the job) goes to the job, which ends as a
        # fresh interpreter would on it; its status comes back as usual
        def relay(signum, _frame):
            try:
                conn.sendall(bytes([signum]))
            except OSError:
                pass

        for signum in RELAYED_SIGNALS:
            if signum not in ignored:
                signal.signal(signum, relay)
        try:
            reply = _receive(conn)
        except (OSError, ValueError):
            reply = {}
    if "status" not in reply:
        print(f"vtdaf job server: the server ended before the job (pid {pid}); see "
              "logs/job_server.log", file=sys.stderr)
        return 1
    return int(reply["status"])


# --- the server -------------------------------------------------------------------------------------


def serve(path: str) -> None:
    """The server's main loop (:data:`SERVER_COMMAND`): preload, listen on ``path``, fork a supervisor per
    connection, until its stdin ends."""
    import importlib
    import select

    t0 = time.perf_counter()
    for name in PRELOAD:
        importlib.import_module(name)
    unsafe = _fork_unsafe_threads()
    if unsafe:
        _log(f"not serving: threads {unsafe} after the imports (a fork keeps one)")
        return
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path + ".new")
    listener.listen(64)
    os.rename(path + ".new", path)  # the jobs see the socket once it accepts
    signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # the supervisors are reaped by the kernel
    _log(f"serving on {path}, pid {os.getpid()}, {len(sys.modules)} modules imported in "
         f"{time.perf_counter() - t0:.2f} s")
    stdin = sys.stdin.fileno()
    kernels = {"loaded": None, "seen": None, "since": 0.0}  # the kernels' cache: loaded, last seen, since when
    while True:
        ready, _, _ = select.select([listener, stdin], [], [])
        if stdin in ready and not os.read(stdin, 4096):
            break
        if listener in ready:
            conn, _ = listener.accept()
            _load_kernels(kernels)
            unsafe = _fork_unsafe_threads()
            if unsafe:  # a library started one since
                _log(f"stopped serving: threads {unsafe} (a fork keeps one)")
                conn.close()
                break
            sys.stdout.flush()
            sys.stderr.flush()
            if os.fork() == 0:
                listener.close()
                code = 1
                try:
                    code = _supervise(conn)
                except BaseException as exc:  # noqa: BLE001 - a supervisor never returns into the loop
                    _log(f"supervisor: {type(exc).__name__}: {exc}")
                finally:
                    os._exit(code)
            conn.close()
    listener.close()
    os.unlink(path)
    try:
        os.rmdir(os.path.dirname(path))  # start()'s directory, once empty
    except OSError:
        pass
    _log("stopped")


def _load_kernels(kernels: dict) -> None:
    """Load the compiled kernels from numba's cache into the server once its state has stayed the same for
    :data:`CACHE_SETTLE_S` since it changed (the model stage compiles them into it in a fresh clone).
    ``kernels`` holds the state loaded, the state last seen and since when.  A failure is logged and left
    to the jobs, which then load the kernels themselves, as a fresh interpreter does."""
    from vtdaf.model.kernels import preload

    state, now = preload.cache_index_state(), time.monotonic()
    if state == kernels["loaded"]:
        return
    if state != kernels["seen"]:
        kernels["seen"], kernels["since"] = state, now
        return
    if now - kernels["since"] < CACHE_SETTLE_S:
        return
    kernels["loaded"] = state
    t0 = time.perf_counter()
    try:
        n = preload.load_all_cached()
    except Exception as exc:  # noqa: BLE001 - the jobs load them as a fresh interpreter would
        _log(f"kernels not loaded: {type(exc).__name__}: {exc}")
        return
    if n:
        _log(f"{n} compiled kernels loaded from numba's cache in {time.perf_counter() - t0:.2f} s")


def _supervise(conn) -> int:
    """One connection: check the job's request, fork the job, wait for it, send its status.  Whatever goes
    wrong once the job is forked, the job does not outlive this process (it is killed, and it has
    PR_SET_PDEATHSIG besides)."""
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    request, fds = _receive(conn, with_fds=True)
    reason = _refusal(request)
    if reason:
        for fd in fds:
            os.close(fd)
        _send(conn, {"refused": reason})
        _log(f"refused {_script_name(request)}: {reason}")
        return 0
    t0 = time.perf_counter()
    supervisor = os.getpid()
    pid = os.fork()
    if pid == 0:
        conn.close()
        _run_job(request, fds, supervisor)  # does not return
    for fd in fds:
        os.close(fd)
    try:
        _send(conn, {"pid": pid})
        code, usage = _wait(pid, conn)
    except BaseException:
        _kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    # the job's own CPU time; its peak RSS counts the server's pages it shares as well (logged before the
    # status goes back, so that the log holds every job that has ended)
    _log(f"{_script_name(request)}: pid {pid}, status {code}, {time.perf_counter() - t0:.2f} s wall, "
         f"{usage.ru_utime + usage.ru_stime:.2f} s CPU, max RSS {usage.ru_maxrss / 1024:.0f} MB")
    try:
        _send(conn, {"status": code})
    except OSError:
        pass
    return 0


def _kill(pid: int, signum: int) -> None:
    try:
        os.kill(pid, signum)
    except ProcessLookupError:
        pass


def _fork_unsafe_threads() -> list[str]:
    """The names of this process's threads, other than the calling one, that a fork would lose
    (:data:`FORK_SAFE_THREADS` aside), sorted; ``["unknown"]`` where /proc does not say.  A fork keeps the
    calling thread only: a library's threads would be missing in every job."""
    import threading

    me, names = threading.get_native_id(), set()
    try:
        for tid in os.listdir("/proc/self/task"):
            if int(tid) != me:
                with open(f"/proc/self/task/{tid}/comm") as f:
                    names.add(f.read().strip())
    except OSError:
        return ["unknown"]
    return sorted(names - FORK_SAFE_THREADS)


def _refusal(request: dict) -> str:
    """Why the job cannot run in a fork of this server ('' when it can)."""
    if request.get("executable") != sys.executable:
        return f"another interpreter ({request.get('executable')})"
    if request.get("vtdaf") != _PACKAGE:
        return f"another vtdaf ({request.get('vtdaf')})"
    theirs, ours = _import_env(request.get("env", {})), _import_env(os.environ)
    if theirs != ours:
        names = sorted(k for k in set(theirs) | set(ours) if theirs.get(k) != ours.get(k))
        return "its environment differs in " + ", ".join(names)
    return ""


def _import_env(env) -> dict:
    return {k: v for k, v in env.items() if k.startswith(IMPORT_ENV_PREFIXES)}


def _wait(pid: int, conn):
    """Wait for the job, passing on the signals its own process relays (one byte each, the signal's
    number); if that process goes first, kill the job.  Returns the job's exit status (128 + the signal's
    number for a job ended by a signal, as a shell reports it) and its resource usage."""
    import select

    try:
        pidfd = os.pidfd_open(pid)
    except (AttributeError, OSError):  # Linux before 5.3, or a sandbox without it: poll
        pidfd = None
    try:
        while True:
            ready, _, _ = select.select([conn] if pidfd is None else [pidfd, conn], [], [],
                                        0.05 if pidfd is None else None)
            if pidfd is None:
                done, status, usage = os.wait4(pid, os.WNOHANG)
                if done:
                    break
            elif pidfd in ready:
                _, status, usage = os.wait4(pid, 0)
                break
            if conn in ready:
                try:
                    data = conn.recv(64)
                except OSError:
                    data = b""
                if not data:
                    _kill(pid, signal.SIGKILL)
                    _log(f"pid {pid}: its job's process ended first; killed")
                    _, status, usage = os.wait4(pid, 0)
                    break
                for signum in data:
                    if signum in RELAYED_SIGNALS:
                        _kill(pid, signum)
    finally:
        if pidfd is not None:
            os.close(pidfd)
    code = os.waitstatus_to_exitcode(status)
    return (128 - code if code < 0 else code), usage


def _run_job(request: dict, fds: list[int], supervisor: int) -> None:
    """In the job's fork: become the job's process (streams, directory, environment, umask, arguments) and
    run its script as ``__main__``; exit with the status a fresh interpreter would have."""
    import atexit
    import runpy
    import tempfile
    import threading
    import traceback

    try:
        _die_with_parent(supervisor)
        # the signal dispositions a fresh interpreter started by the job's process would have: what that
        # process was started with ignored stays ignored, SIGINT raises KeyboardInterrupt, the rest default
        ignored = set(request.get("ignored", []))
        for signum in RELAYED_SIGNALS:
            default = signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL
            signal.signal(signum, signal.SIG_IGN if int(signum) in ignored else default)
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        for target, fd in zip((0, 1, 2), fds, strict=True):
            os.dup2(fd, target)
        for fd in fds:
            if fd > 2:
                os.close(fd)
        # stdout line-buffered on a terminal, as a fresh interpreter's (the server's goes to its log)
        sys.stdout.reconfigure(line_buffering=os.isatty(1))
        os.chdir(request["cwd"])
        os.umask(int(request["umask"]))
        os.environ.clear()
        os.environ.update(request["env"])
        os.environ[ENV_IN_JOB] = "1"
        tempfile.tempdir = None  # found again from the job's TMPDIR
        if "numpy" in sys.modules:  # numpy's global generator seeded afresh, as on a fresh import
            sys.modules["numpy"].random.seed()
        sys.argv[:] = request["argv"]
        sys.path[:] = request["path"]
    except BaseException:  # noqa: BLE001 - to the job's stderr, where Snakemake shows it
        traceback.print_exc()
        _flush_and_exit(1)
    code = 0
    try:
        runpy.run_path(sys.argv[0], run_name="__main__")
    except SystemExit as exc:
        code = _exit_code(exc.code)
    except KeyboardInterrupt:
        sys.excepthook(*sys.exc_info())
        code = 128 + signal.SIGINT  # a fresh interpreter ends on SIGINT itself: the shell's 130
    except BaseException:  # noqa: BLE001 - reported as an uncaught exception would be
        sys.excepthook(*sys.exc_info())
        code = 1
    try:
        threading._shutdown()
        atexit._run_exitfuncs()
    finally:
        _flush_and_exit(code)


def _die_with_parent(supervisor: int) -> None:
    """The job gets SIGKILL when its ``supervisor`` (pid) ends (Linux prctl PR_SET_PDEATHSIG), so that a job
    never outlives the process that answers for it; where the call is unknown, the supervisor's own kill
    stands."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        return
    # the supervisor ended before the call: the job was handed to pid 1 or to a subreaper (a container's
    # init, systemd --user), so its parent is no longer the supervisor
    if os.getppid() != supervisor:
        os._exit(1)


def _flush_and_exit(code: int) -> None:
    """Flush the standard streams and end the process with ``code``, or with 120 when a flush fails, as a
    fresh interpreter does."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: BLE001 - a stream closed or broken
            if code == 0:
                code = 120
    os._exit(code)


def _exit_code(value) -> int:
    """The status ``sys.exit(value)`` gives a fresh interpreter."""
    if value is None:
        return 0
    if isinstance(value, int):
        return value & 0xFF
    print(value, file=sys.stderr)
    return 1


# --- the messages: a 4-byte length, then JSON; the first may carry file descriptors -------------------


def _send(conn, message: dict, fds=()) -> None:
    data = json.dumps(message).encode()
    data = _HEADER.pack(len(data)) + data
    if fds:
        sent = socket.send_fds(conn, [data], list(fds))
        data = data[sent:]
    if data:
        conn.sendall(data)


def _receive(conn, with_fds: bool = False):
    """One message: exactly its 4-byte length and that many bytes of JSON, nothing of the next one (with
    ``with_fds``, the descriptors that came with its first bytes)."""
    fds = []
    if with_fds:
        head, fds, _, _ = socket.recv_fds(conn, _HEADER.size, 3)
        head += _receive_exactly(conn, _HEADER.size - len(head))
    else:
        head = _receive_exactly(conn, _HEADER.size)
    message = json.loads(_receive_exactly(conn, _HEADER.unpack(head)[0]))
    return (message, list(fds)) if with_fds else message


def _receive_exactly(conn, n: int) -> bytes:
    data = b""
    while len(data) < n:
        more = conn.recv(n - len(data))
        if not more:
            raise ValueError("the connection ended inside a message")
        data += more
    return data


def _script_name(request: dict) -> str:
    argv = request.get("argv") or ["?"]
    return os.path.basename(str(argv[0]))


def _log(text: str) -> None:
    """One line to the server's log (its stderr, opened for appending): one write, so that the lines of
    supervisors writing at once do not interleave."""
    os.write(2, f"{time.strftime('%Y-%m-%d %H:%M:%S')} {text}\n".encode())
