"""A process's end with its objects frozen (vtdaf.process_exit): the objects are frozen once the exit
handlers registered after it have run and before those registered before it, and the exit status, an
uncaught exception's traceback and what the process wrote are the same as without it."""

import subprocess
import sys
import textwrap


def child(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True)


HANDLERS = """
    import atexit, gc, sys
    atexit.register(lambda: print("first registered: frozen", gc.get_freeze_count()))
    {register}
    atexit.register(lambda: print("last registered: frozen", gc.get_freeze_count(), "of", len(gc.get_objects())))
    print("body")
    sys.stdout.flush()
"""


def _frozen(out: str) -> dict[str, int]:
    """{handler: objects frozen when it ran}, and "tracked": the objects the collector tracked then."""
    got = {}
    for line in out.splitlines():
        if "frozen" in line:
            words = line.split()
            got[line.split(":")[0]] = int(words[3])
            if "of" in words:
                got["tracked"] = int(words[-1])
    return got


def test_objects_are_frozen_at_exit_between_the_handlers_and_once():
    with_it = child(HANDLERS.format(register="from vtdaf.process_exit import freeze_objects_at_exit as f; "
                                           "n = atexit._ncallbacks(); f(); f(); print('added', atexit._ncallbacks() - n)"))
    without = child(HANDLERS.format(register="pass"))
    assert with_it.returncode == 0 and without.returncode == 0, with_it.stderr + without.stderr
    # atexit runs its handlers last registered first: the later one sees nothing frozen, the earlier one
    # every object the collector tracked (a bare interpreter's few thousand; the handler's own few aside)
    got, ref = _frozen(with_it.stdout), _frozen(without.stdout)
    assert got["last registered"] == 0
    assert got["tracked"] > 1000
    assert abs(got["first registered"] - got["tracked"]) <= 50
    assert ref["first registered"] == 0 and ref["last registered"] == 0
    assert with_it.stdout.splitlines()[:2] == ["added 1", "body"]


def test_exit_status_and_traceback_are_kept():
    code = """
        from vtdaf.process_exit import freeze_objects_at_exit
        freeze_objects_at_exit()
        print("written before the error")
        {end}
    """
    raised = child(code.format(end="raise ValueError('a bad value: 7')"))
    assert raised.returncode == 1
    assert raised.stderr.strip().splitlines()[-1] == "ValueError: a bad value: 7"
    assert raised.stdout == "written before the error\n"
    assert child(code.format(end="raise SystemExit(3)")).returncode == 3


def test_the_command_line_registers_it():
    r = child("""
        import vtdaf.process_exit as pe
        from vtdaf.cli import main
        assert not pe._registered
        try:
            main(["--version"])
        except SystemExit as e:
            print("exit", e.code)
        print("registered", pe._registered)
    """)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[-2:] == ["exit 0", "registered True"]
