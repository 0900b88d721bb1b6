"""``import boomplan`` imports the whole package at once, in the importing thread, and
the ``boomplan`` command ends a Ctrl-C during that time with its one-line message.

A lazy package (PEP 562, public names imported on first use) was tried and dropped:
threads that first imported parts of boomplan at once met Python's import deadlock
detection through the modules' import cycles (partially initialised modules, NumPy's
among them) and crashed the interpreter in 7 of 10 runs of the thread test below.
Each test runs in a fresh interpreter (this one has imported everything).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

import boomplan


def _run(code: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )


def test_every_public_name_is_there():
    missing = [name for name in boomplan.__all__ if getattr(boomplan, name, None) is None]
    assert missing == []


#: First imports from many threads at once, after ``import boomplan``: half of them
#: import a submodule directly, half use a public name. argv[1] turns the order.
_FIRST_IMPORTS_IN_THREADS = """
import importlib, sys, threading
import boomplan
modules = ["boomplan.planning.batch", "boomplan.planning.planner", "boomplan.metrics",
           "boomplan.model.boom", "boomplan.control", "boomplan.timing.parameterize",
           "boomplan.obstacles", "boomplan.solvers.persistent", "boomplan.paper.experiments",
           "boomplan.cli.commands", "boomplan.views.meshcat", "boomplan.methods.smooth"]
names = sorted(boomplan.__all__)
turn = int(sys.argv[1])
barrier, errors = threading.Barrier(24), []

def first_use(k):
    barrier.wait()
    try:
        if k % 2:
            getattr(boomplan, names[(k + turn) % len(names)])
        else:
            importlib.import_module(modules[(k + turn) % len(modules)])
    except BaseException as error:
        errors.append(repr(error))

threads = [threading.Thread(target=first_use, args=(k,)) for k in range(24)]
for thread in threads:
    thread.start()
for thread in threads:
    thread.join()
print(errors)
"""


def test_first_imports_from_many_threads_at_once_all_resolve():
    for turn in ("0", "5", "11"):
        run = _run(_FIRST_IMPORTS_IN_THREADS, turn)
        assert run.returncode == 0, run.stderr[-2000:]  # -11: the interpreter crashed
        assert run.stdout.strip() == "[]"


def test_subpackages_are_attributes_after_import_boomplan():
    code = """
import boomplan
assert boomplan.planning.batch.POOL_MIN_SECONDS > 0
assert boomplan.model.boom.BoomModel is boomplan.BoomModel
assert boomplan.solvers.persistent.DAQPBackend.__name__ == "DAQPBackend"
print("ok")
"""
    run = _run(code)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_the_commands_exit_codes_are_names_of_boomplan_cli():
    from boomplan.cli import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_INTERRUPTED, EXIT_OK, common

    assert (EXIT_OK, EXIT_INCOMPLETE, EXIT_BAD_INPUT, EXIT_INTERRUPTED) == (0, 1, 2, 130)
    assert (common.EXIT_OK, common.EXIT_INCOMPLETE, common.EXIT_BAD_INPUT) == (0, 1, 2)


#: A Ctrl-C that lands while the package imports Pinocchio, in a process whose
#: ``argv[0]`` is argv[1]: deterministic, unlike a signal sent at a guessed moment.
_CTRL_C_IN_IMPORT = """
import sys

class CtrlC:
    def find_spec(self, name, path=None, target=None):
        if name == "pinocchio":
            raise KeyboardInterrupt
        return None

sys.argv[0] = sys.argv[1]
sys.meta_path.insert(0, CtrlC())
from boomplan.cli import main
sys.exit(main(["info"]))
"""


#: A real Ctrl-C that a C extension's import turns into an ImportError, the
#: KeyboardInterrupt lost (NumPy's ``PyCapsule_Import`` of ``datetime`` did so in a CI
#: run of the test below that sends SIGINT): the finder signals its own process as
#: ``import pinocchio`` starts and raises ImportError in the interrupt's place.
_CTRL_C_TURNED_IMPORT_ERROR = """
import os, signal, sys, time

class CtrlCSwallowed:
    def find_spec(self, name, path=None, target=None):
        if name != "pinocchio":
            return None
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
        except KeyboardInterrupt:
            raise ImportError('could not import module "datetime"') from None
        return None

sys.argv[0] = sys.argv[1]
sys.meta_path.insert(0, CtrlCSwallowed())
from boomplan.cli import main
sys.exit(main(["info"]))
"""


def test_ctrl_c_that_an_import_turns_into_an_import_error_is_still_one_line_and_exit_130():
    run = _run(
        _CTRL_C_TURNED_IMPORT_ERROR, os.path.join(os.path.dirname(sys.executable), "boomplan")
    )
    assert run.returncode == 130, run.stderr
    assert run.stderr == "boomplan: interrupted\n"


def test_an_import_error_after_a_ctrl_c_in_a_program_is_its_own():
    """Only the command's process reads a Ctrl-C into an import failure."""
    run = _run(_CTRL_C_TURNED_IMPORT_ERROR, "survey.py")
    assert run.returncode == 1
    assert 'ImportError: could not import module "datetime"' in run.stderr


def test_ctrl_c_while_the_command_starts_is_one_line_and_exit_130():
    run = _run(_CTRL_C_IN_IMPORT, os.path.join(os.path.dirname(sys.executable), "boomplan"))
    assert run.returncode == 130
    assert run.stderr == "boomplan: interrupted\n"
    assert run.stdout == ""


def test_ctrl_c_while_the_command_reads_its_arguments_is_one_line_and_exit_130(monkeypatch, capsys):
    """After the imports, before the subcommand runs: building the parser (which imports
    the subcommands' modules) and parsing gave a traceback."""
    from boomplan.cli import commands

    def ctrl_c() -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(commands, "build_parser", ctrl_c)
    try:
        code = commands.main(["info"])
    except KeyboardInterrupt:  # escaping, it would stop pytest's whole run, not fail this test
        pytest.fail("a Ctrl-C while building the parser escaped boomplan.cli.commands.main")
    assert code == 130
    assert capsys.readouterr().err == "boomplan: interrupted\n"


def test_ctrl_c_while_a_program_imports_boomplan_is_its_own_keyboard_interrupt():
    run = _run(_CTRL_C_IN_IMPORT, "survey.py")
    assert run.returncode != 130 and run.returncode != 0
    assert "KeyboardInterrupt" in run.stderr and "boomplan: interrupted" not in run.stderr


def _wait_until_it_imports_numpy(process: subprocess.Popen, timeout: float = 60) -> None:
    """Until NumPy's extension is mapped in ``process`` (boomplan's imports have begun;
    the interpreter's own start-up, before them, is not boomplan's to catch), read from
    /proc; where there is none, 0.3 s."""
    maps = f"/proc/{process.pid}/maps"
    if not os.path.exists(maps):  # pragma: no cover - not Linux
        time.sleep(0.3)
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        try:
            with open(maps) as mapped:
                if "_multiarray_umath" in mapped.read():
                    return
        except OSError:  # it ended meanwhile
            return
        time.sleep(0.005)


def test_ctrl_c_soon_after_python_m_boomplan_starts_is_one_line():
    # A real SIGINT as boomplan's imports run (or, on a fast machine, the command itself).
    process = subprocess.Popen(
        [sys.executable, "-m", "boomplan", "info"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    _wait_until_it_imports_numpy(process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    if process.returncode == 0:  # pragma: no cover - it had finished already
        return
    assert process.returncode == 130, err
    assert err == "boomplan: interrupted\n"
