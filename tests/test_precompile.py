"""The kernels compiled ahead, side by side on worker processes (hoistdyn.compile_kernels): each is
compiled once, with the argument types its wrapper gives it, and a run afterwards compiles nothing."""

import json
import os
import subprocess
import sys

import hoistdyn as hd
from hoistdyn import _compiled
from hoistdyn.engine import precompile

_AFTER = """
import json, warnings
import hoistdyn as hd
from hoistdyn import _compiled
warnings.simplefilter("ignore")
hd.compile_kernels()
hd.simulate(hd.paper_case())
hd.simulate(hd.builtin_case("paper-on-ground"))
hd.sweep(hd.paper_case(), {"hoist.speed": [0.1, 0.3]})
print(json.dumps({d.py_func.__name__: [sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values())]
                  for d, _ in _compiled.KERNELS}))
"""


def test_a_run_after_compile_kernels_compiles_nothing(tmp_path):
    """In a fresh cache: the workers compile every registered kernel, and the runs (both built-in
    cases, a sweep) load each one they call from the cache; a kernel called with other argument
    types than it declares would be compiled again (a miss)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", _AFTER], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    stats = json.loads(out.stdout.splitlines()[-1])
    assert {name: miss for name, (_, miss) in stats.items() if miss} == {}
    loaded = {name for name, (hit, _) in stats.items() if hit}
    # every registered kernel runs in these runs
    assert loaded == set(stats)
    assert len(list(tmp_path.rglob("*.nbi"))) >= len(stats)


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
    """The event search and the 1-D peak refinement are the largest (half the compile time): they
    start first, so the workers end together."""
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


def test_a_worker_that_dies_leaves_the_compiling_to_the_run(monkeypatch):
    """A compile worker killed (out of memory) ends compile_kernels without an error or a hang; a run
    then compiles (or loads) what is missing itself."""
    monkeypatch.setattr(precompile, "_compile", _die)
    hd.compile_kernels(workers=2)
    assert hd.simulate(hd.paper_case()).lift_off_time > 0


def _die(i: int) -> None:
    os._exit(9)
