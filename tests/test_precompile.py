"""The kernels compiled ahead, side by side in this process and forked helpers
(hoistdyn.compile_kernels): each is compiled once, with the argument types its wrapper gives it, and
a run afterwards compiles nothing."""

import json
import multiprocessing
import os
import subprocess
import sys
import time

import pytest

import hoistdyn as hd
from hoistdyn import _compiled
from hoistdyn.engine import precompile

_AFTER = """
import json, sys, warnings
import hoistdyn as hd
from hoistdyn import _compiled
from hoistdyn.engine import precompile
warnings.simplefilter("ignore")
def misses():
    return {d.py_func.__name__: sum(d.stats.cache_misses.values()) for d, _ in _compiled.KERNELS}
precompile._registered()  # (every module that defines a kernel imported)
if sys.argv[1] == "compile":
    hd.compile_kernels()
before = misses()
hd.simulate(hd.paper_case())
hd.simulate(hd.builtin_case("paper-on-ground"))
hd.sweep(hd.paper_case(), {"hoist.speed": [0.1, 0.3]})
print(json.dumps({d.py_func.__name__: [sum(d.stats.cache_hits.values()), misses()[d.py_func.__name__]
                  - before[d.py_func.__name__]] for d, _ in _compiled.KERNELS}))
"""


def _runs(cache, *args) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    out = subprocess.run(
        [sys.executable, "-c", _AFTER, *args], env=env, capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def test_a_run_after_compile_kernels_compiles_nothing(tmp_path):
    """In a fresh cache: compile_kernels compiles every registered kernel, and the runs after it
    (both built-in cases, a sweep) compile none again; in a new process, the same runs load every
    kernel from the cache. A kernel called with other argument types than it declares would be
    compiled again (a miss)."""
    first = _runs(tmp_path, "compile")
    assert {name: miss for name, (_, miss) in first.items() if miss} == {}
    assert len(list(tmp_path.rglob("*.nbi"))) >= len(first)
    later = _runs(tmp_path, "run")
    assert {name: miss for name, (_, miss) in later.items() if miss} == {}
    # every registered kernel runs in these runs, and is loaded from the cache
    assert {name for name, (hit, _) in later.items() if hit} == set(later)


def test_every_kernel_python_calls_is_registered_once_with_its_types():
    precompile._registered()
    names = [d.py_func.__name__ for d, _ in _compiled.KERNELS]
    assert len(names) == len(set(names)) == 20
    assert _compiled.argument_types("c2 f i ?")[1:] == (
        _compiled.nbtypes.float64,
        _compiled.nbtypes.int64,
        _compiled.nbtypes.boolean,
    )
    assert str(_compiled.argument_types("c2")[0]) == "array(complex128, 2d, C)"


def test_the_costliest_kernels_go_first():
    """The event search and the 1-D peak refinement are the largest (a third of the compile time):
    they start first, so the processes end together."""
    registered = precompile._registered()
    order = sorted(registered, key=lambda k: -precompile._size(k[0], set()))
    assert {d.py_func.__name__ for d, _ in order[:2]} == {"_first_rise", "_refine"}


def test_compile_kernels_in_this_process_loads_what_is_cached():
    """One worker: in this process, one kernel after the other (here all from the cache)."""
    hd.compile_kernels(workers=1)
    assert all(d.signatures for d, _ in _compiled.KERNELS)


def test_with_numba_disabled_there_is_nothing_to_compile():
    """NUMBA_DISABLE_JIT=1 (debugging a kernel in Python): the kernels are plain functions, and
    compile_kernels returns at once instead of failing."""
    code = "import hoistdyn as hd; hd.compile_kernels(); print('ok')"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


_SPLIT = """
import json, os, sys, time
from hoistdyn import _compiled
from hoistdyn.engine import precompile
from hoistdyn.engine import precompile
compile = precompile._compile
def logged(i):
    compile(i)
    print(json.dumps([os.getpid(), i]), flush=True)
precompile._compile = logged
precompile.compile_kernels(workers=int(sys.argv[1]))
print(json.dumps(["here", os.getpid(), [bool(d.signatures) for d, _ in _compiled.KERNELS]]))
"""


def test_this_process_and_its_helper_share_the_kernels_each_once(tmp_path):
    """Two processes: this one and one forked helper take the kernels from one queue, each kernel
    once; this process keeps what it compiled, and every kernel is in the cache afterwards."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    run = subprocess.run(
        [sys.executable, "-c", _SPLIT, "2"], env=env, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr
    *done, (_, here, compiled) = [json.loads(line) for line in run.stdout.splitlines()]
    by = {}
    for pid, i in done:
        by.setdefault(pid, []).append(i)
    assert sorted(i for _, i in done) == list(range(len(compiled)))  # each kernel once
    assert len(by) == 2 and here in by  # both compiled some, the helper in its own process
    assert [i for i, c in enumerate(compiled) if c] == sorted(by[here])  # this one keeps its own
    assert len(list(tmp_path.rglob("*.nbi"))) >= len(compiled)


def test_kernels_already_here_are_not_compiled_or_handed_out_again(monkeypatch):
    """With every kernel loaded in this process, compile_kernels returns at once: nothing compiled,
    no helper forked (a sweep calls it before it forks its workers, every time)."""
    import multiprocessing.context

    hd.compile_kernels(workers=1)

    def no_fork(self):
        raise AssertionError("a helper was forked")

    monkeypatch.setattr(multiprocessing.context.ForkProcess, "start", no_fork)
    monkeypatch.setattr(precompile, "_compile", lambda i: pytest.fail(f"kernel {i} compiled again"))
    hd.compile_kernels(workers=2)
    # one missing: only it goes out
    mine = []
    monkeypatch.setattr(precompile, "_compile", mine.append)
    monkeypatch.setattr(precompile, "_loaded", lambda i: i != 3)
    hd.compile_kernels(workers=1)
    assert mine == [3]


def test_a_helper_that_dies_leaves_the_compiling_to_the_run(monkeypatch):
    """A compile helper killed (out of memory) ends compile_kernels without an error or a hang: this
    process compiles the rest of the queue, and a run compiles (or loads) the kernel that was lost."""
    parent = os.getpid()
    compile = precompile._compile
    mine = []

    def die_in_the_helper(i: int) -> None:
        if os.getpid() != parent:
            os._exit(9)
        mine.append(i)
        compile(i)
        # (already compiled here: before the next, wait until the helper has taken one and died,
        # however slowly a loaded machine forks it)
        end = time.monotonic() + 30
        while len(mine) == 1 and multiprocessing.active_children() and time.monotonic() < end:
            time.sleep(0.01)

    monkeypatch.setattr(precompile, "_compile", die_in_the_helper)
    monkeypatch.setattr(precompile, "_loaded", lambda i: False)  # (as in a process with none yet)
    hd.compile_kernels(workers=2)
    assert len(mine) == len(_compiled.KERNELS) - 1  # all but the one the helper took and lost
    assert hd.simulate(hd.paper_case()).lift_off_time > 0


def test_without_a_fork_this_process_compiles_every_kernel(monkeypatch):
    """A helper that cannot be started (the system out of processes, or compile_kernels called in a
    daemonic worker, which may have no children) leaves the whole queue to this process."""
    import multiprocessing.context

    def no_fork(self):
        raise OSError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(multiprocessing.context.ForkProcess, "start", no_fork)
    compile = precompile._compile
    mine = []
    monkeypatch.setattr(precompile, "_compile", lambda i: (mine.append(i), compile(i)))
    monkeypatch.setattr(precompile, "_loaded", lambda i: False)  # (as in a process with none yet)
    hd.compile_kernels(workers=2)
    assert sorted(mine) == list(range(len(_compiled.KERNELS)))


_ORPHAN = """
import os, sys, time
from hoistdyn.engine import precompile
def slow(i):  # (a stand-in for compiling: a fixed time per kernel, logged)
    time.sleep(0.3)
    print(os.getpid(), i, flush=True)
precompile._compile = slow
print("parent", os.getpid(), flush=True)
precompile.compile_kernels(workers=2)
"""


def test_a_helper_stops_when_its_parent_is_gone():
    """The first run killed or interrupted while it compiles (Ctrl-C reaching only it): its helper
    finishes the kernel in hand and stops, instead of compiling the rest of the queue for no one."""
    import signal

    run = subprocess.Popen([sys.executable, "-c", _ORPHAN], stdout=subprocess.PIPE, text=True)
    parent = int(run.stdout.readline().split()[1])
    lines = []
    while True:  # until the helper has logged a kernel
        lines.append(run.stdout.readline().split())
        if int(lines[-1][0]) != parent:
            break
    helper = int(lines[-1][0])
    os.kill(parent, signal.SIGKILL)
    t = time.monotonic()
    after = [line.split() for line in run.stdout]  # (to the end: the helper holds the pipe open)
    run.wait()
    assert time.monotonic() - t < 3.0  # not the 10 or so kernels left at 0.3 s each
    # (a line of the parent's may have come out between the helper's and the kill: it logs too; one
    # the kill cut short has fewer words, so a line counts by its first word alone)
    assert sum(parts[:1] == [str(helper)] for parts in after) <= 1


def test_no_kernel_calls_the_numpy_functions_that_cost_a_first_run_seconds():
    """Numba compiles its own version of each NumPy function a kernel calls, anew in every process:
    searchsorted, max, zeros, full, arange and ones took 3.1 of a first run's 12.2 s of compiling
    (docs/speed.md). The kernels use np.empty and a fill, loops, and _compiled.pieces_before; this
    keeps a new kernel from bringing them back."""
    import inspect
    import re

    from conftest import compiled_functions

    costly = re.compile(r"np\.(zeros|ones|full|arange|searchsorted|max|min|sort|argsort)\b|\.(max|min)\(\)")
    functions, found = compiled_functions(), {}
    for name, f in functions.items():
        code = re.sub(r'"""(.|\n)*?"""|#.*', "", inspect.getsource(f))  # (not the prose)
        hits = costly.findall(code)
        if hits:
            found[name] = hits
    assert len(functions) >= 41  # the 20 kernels Python calls, the 21 only kernels call
    assert found == {}
