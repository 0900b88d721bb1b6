"""``import boomplan`` is light; its public names come from their modules on first use.

The command line relies on it: Pinocchio, the compiled kernels and scipy take ~1 s to
import, and a Ctrl-C during that time must end with the command's one-line message,
not a traceback. Each test runs in a fresh interpreter (this one has imported all).
"""

from __future__ import annotations

import importlib
import os
import signal
import subprocess
import sys
import time

import boomplan

_HEAVY = ("numpy", "pinocchio", "scipy", "boomplan.planning")


def _run(code: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )


def test_import_boomplan_imports_no_heavy_module():
    run = _run(f"import sys, boomplan; print([m for m in {_HEAVY!r} if m in sys.modules])")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


def test_every_public_name_is_its_modules_object():
    lazy = {name for names in boomplan._LAZY.values() for name in names}
    errors = {name for name in boomplan.__all__ if name.endswith("Error")}
    assert lazy | errors == set(boomplan.__all__) and not lazy & errors
    for module, names in boomplan._LAZY.items():
        for name in names:
            assert getattr(boomplan, name) is getattr(importlib.import_module(module), name)
    assert set(boomplan.__all__) <= set(dir(boomplan))


def test_an_unknown_name_is_an_attribute_error():
    try:
        boomplan.plan_manny  # noqa: B018
    except AttributeError as error:
        assert "plan_manny" in str(error)
    else:  # pragma: no cover - the failure
        raise AssertionError("boomplan.plan_manny resolved")


def test_public_names_resolve_in_a_fresh_interpreter_from_any_first_one():
    # The first name used pulls in what it needs (its registries included): a plan
    # from a fresh interpreter, through plan first, then everything else.
    code = """
import boomplan
boom = boomplan.paper_boom()
q0 = boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])
result = boomplan.plan(boom, q0, boomplan.line(boom.tip_position(q0), [0.3, 0, 0]), "awni")
assert result.ok, result.message
for name in boomplan.__all__:
    getattr(boomplan, name)
print("ok")
"""
    run = _run(code)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


#: A Ctrl-C that lands while the commands import Pinocchio: deterministic, unlike a
#: signal sent at a guessed moment.
_CTRL_C_IN_IMPORT = """
import sys

class CtrlC:
    def find_spec(self, name, path=None, target=None):
        if name == "pinocchio":
            raise KeyboardInterrupt
        return None

sys.meta_path.insert(0, CtrlC())
from boomplan.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_ctrl_c_while_the_command_imports_is_one_line_and_exit_130():
    run = _run(_CTRL_C_IN_IMPORT, "info")
    assert run.returncode == 130
    assert run.stderr == "boomplan: interrupted\n"
    assert run.stdout == ""


def test_ctrl_c_soon_after_the_command_starts_is_one_line():
    # A real SIGINT 0.3 s in: the imports (or, on a fast machine, the command itself).
    process = subprocess.Popen(
        [sys.executable, "-m", "boomplan", "info"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    time.sleep(0.3)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    if process.returncode == 0:  # pragma: no cover - it had finished already
        return
    assert process.returncode == 130, err
    assert err == "boomplan: interrupted\n"


#: First uses of every public name from as many threads at once, each from a
#: different name (rotated by argv[1]); prints what failed.
_FIRST_USES_IN_THREADS = """
import sys, threading, boomplan
names = sorted(boomplan._HOME)
turn = int(sys.argv[1]) % len(names)
names = names[turn:] + names[:turn]
barrier, errors = threading.Barrier(len(names)), []

def use(name):
    barrier.wait()
    try:
        getattr(boomplan, name)
    except BaseException as error:
        errors.append(f"{name}: {error!r}")

threads = [threading.Thread(target=use, args=(name,)) for name in names]
for thread in threads:
    thread.start()
for thread in threads:
    thread.join()
print(errors)
"""


def test_first_uses_from_many_threads_at_once_all_resolve():
    # boomplan's modules import each other in cycles: two threads' first uses at once,
    # each importing a module of the cycle, met Python's import deadlock detection
    # (_DeadlockError, "partially initialized module") in every run of this test.
    for turn in (0, 17):
        run = _run(_FIRST_USES_IN_THREADS, str(turn))
        assert run.returncode == 0, run.stderr
        assert run.stdout.strip() == "[]"


def test_subpackages_are_attributes_after_import_boomplan():
    # ``import boomplan`` made ``boomplan.planning.batch``, ``boomplan.solvers...`` and
    # the other subpackages attributes (it imported them); they still are, on first use.
    code = """
import boomplan
assert boomplan.planning.batch.POOL_MIN_SECONDS > 0
assert boomplan.model.boom.BoomModel is boomplan.BoomModel
assert boomplan.solvers.persistent.DAQPBackend.__name__ == "DAQPBackend"
assert boomplan.switches.ramp_windows and boomplan.paper.__name__ == "boomplan.paper"
assert not any(hasattr(boomplan, n) for n in ("no_such_module", "__wrapped__", "io.x"))
print("ok")
"""
    run = _run(code)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_the_commands_exit_codes_are_still_names_of_boomplan_cli():
    # boomplan.cli exported EXIT_OK, EXIT_INCOMPLETE and EXIT_BAD_INPUT; importing
    # them must not import the commands (numpy, Pinocchio) either.
    run = _run(
        "import sys\n"
        "from boomplan.cli import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_OK, EXIT_INTERRUPTED\n"
        "assert 'numpy' not in sys.modules\n"
        "from boomplan.cli import common\n"
        "print(EXIT_OK, EXIT_INCOMPLETE, EXIT_BAD_INPUT, EXIT_INTERRUPTED,\n"
        "      (EXIT_OK, EXIT_INCOMPLETE, EXIT_BAD_INPUT)\n"
        "      == (common.EXIT_OK, common.EXIT_INCOMPLETE, common.EXIT_BAD_INPUT))"
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["0", "1", "2", "130", "True"]
