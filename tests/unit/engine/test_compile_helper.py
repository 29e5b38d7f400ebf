"""First compiles shared with a helper process: each takes the next unclaimed unit."""

from __future__ import annotations

import time

import numpy as np
import pytest

import blocksim
from blocksim import plan
from blocksim.backends.numba import parallel
from blocksim.backends.numba.cache import DiskCache
from blocksim.backends.numba.compiler import Compiler
from blocksim.solvers import TABLEAUX

#: six block types: six units to compile in an empty cache
DIAGRAM = {"blocksim": 1,
           "blocks": {"src": {"type": "sources.ramp", "params": {"slope": 1.0}},
                      "k": {"type": "math.gain", "params": {"k": 3.0}},
                      "lag": {"type": "linear.first_order", "params": {"tau": 0.1}},
                      "sq": {"type": "math.product", "params": {"ops": "**"}},
                      "sat": {"type": "math.saturation", "params": {"lower": 0.0,
                                                                    "upper": 2.0}},
                      "add": {"type": "math.sum", "params": {"signs": "+-"}}},
           "connections": ["src.y -> k.u", "k.y -> lag.u", "lag.y -> sq.u1, sq.u2",
                           "sq.y -> sat.u", "sat.y -> add.u1", "src.y -> add.u2"],
           "solver": {"method": "rk4", "step": 1e-3, "t_end": 0.1}}


@pytest.fixture
def always_helper(monkeypatch):
    """A helper for any number of units (the cost estimate made to say it pays)."""
    monkeypatch.setenv("BLOCKSIM_COMPILE_HELPER", "1")
    monkeypatch.setattr(parallel, "HELPER_START_S", 0.0)
    monkeypatch.setattr(parallel, "UNIT_S", 1.0)


@pytest.fixture
def slow_here(monkeypatch):
    """Units take this process 0.5 s more each, so that the helper (which needs a second
    or two to start) takes some of these small ones."""
    compile_unit = Compiler.compile_unit

    def slower(self, spec, key):
        time.sleep(0.5)
        return compile_unit(self, spec, key)

    monkeypatch.setattr(Compiler, "compile_unit", slower)


def _compile(tmp_path):
    p = plan.make_plan(blocksim.load(DIAGRAM))
    compiler = Compiler(DiskCache(tmp_path))
    compiler.loop(p, TABLEAUX["rk4"])
    return compiler, p


def test_the_helper_and_this_process_share_the_units(tmp_path, always_helper, slow_here):
    """Every unit is compiled once, by one of the two: those of the helper are loaded
    from the disk cache; no claims are left behind."""
    compiler, p = _compile(tmp_path)
    stats = compiler.stats
    n = len({k for k in (tmp_path / "units").iterdir()})
    assert n == stats.units_compiled + stats.units_loaded
    assert stats.units_loaded >= 1  # the helper's
    assert stats.units_compiled >= 1  # this process took the largest first
    ref = blocksim.run(DIAGRAM, backend="python")
    res = blocksim.run(DIAGRAM, backend="numba")
    np.testing.assert_array_equal(ref.data, res.data)


def test_units_the_helper_claimed_but_did_not_compile_are_compiled_here(
        tmp_path, always_helper, monkeypatch):
    """A helper that dies after claiming units (here: a program that reads the jobs and
    exits with an error) leaves them to this process, which waits only until the helper
    has ended."""
    monkeypatch.setattr(parallel, "HELPER_MODULE", "json.tool")
    taken = []

    def claimed_by_the_helper(self, key):
        taken.append(key)
        return len(taken) % 2 == 1  # every other unit "taken by the helper"

    monkeypatch.setattr(parallel.Helper, "claim", claimed_by_the_helper)
    compiler, p = _compile(tmp_path)
    assert len(taken) >= 4
    assert compiler.stats.units_loaded == 0
    assert compiler.stats.units_compiled == len(list((tmp_path / "units").iterdir()))


def test_claims_are_exclusive_and_end_with_their_folder(tmp_path):
    folder = tmp_path / "claims"
    folder.mkdir()
    assert parallel.claim(folder, "a", default=True)
    assert not parallel.claim(folder, "a", default=True)
    gone = tmp_path / "gone"
    assert parallel.claim(gone, "a", default=True)  # this process: compile it anyway
    assert not parallel.claim(gone, "a", default=False)  # the helper: stop


def test_a_helper_started_ahead_compiles_its_share_or_ends_unused(tmp_path, always_helper,
                                                                 slow_here, monkeypatch):
    """On the first use (empty cache) the helper starts as the diagram loads; the compile
    then gives it its list. Started ahead with nothing to do, it ends when released."""
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("BLOCKSIM_BACKEND", "auto")
    monkeypatch.setattr(parallel, "_SEEN_UNITS", [])  # as in a new process
    blocksim.load(DIAGRAM)
    assert len(parallel._WAITING) == 1
    early = parallel._WAITING[0]
    compiler, p = _compile(tmp_path)
    assert not parallel._WAITING
    assert compiler.stats.units_loaded >= 1  # compiled by the helper started ahead
    assert early.proc.wait(timeout=60) == 0
    blocksim.load(DIAGRAM)  # units in the cache now: not the first use
    assert not parallel._WAITING
    assert parallel._SEEN_UNITS  # (and this process does not look again)
    empty = tmp_path / "empty"
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(empty))
    monkeypatch.setattr(parallel, "_SEEN_UNITS", [])  # a new process
    blocksim.load(DIAGRAM)
    unused = parallel._WAITING[0]
    parallel.release()
    assert unused.proc.wait(timeout=60) == 0
    assert not unused.claims.exists()


def test_no_helper_when_the_cache_cannot_keep_its_units(tmp_path, always_helper, monkeypatch):
    """The helper's units reach this process through the disk cache: with a cache that
    keeps nothing, this process compiles alone (instead of twice)."""
    monkeypatch.setattr(DiskCache, "writable", lambda self: False)
    started = []
    monkeypatch.setattr(parallel, "start", lambda *a: started.append(a))
    compiler, p = _compile(tmp_path)
    assert not started
    assert compiler.stats.units_compiled == len(list((tmp_path / "units").iterdir()))


def test_a_cache_folder_is_writable_where_its_nearest_existing_parent_is(tmp_path):
    assert DiskCache(tmp_path / "not" / "yet").writable()
    (tmp_path / "file").write_text("")
    assert not DiskCache(tmp_path / "file" / "below").writable()


def test_an_unknown_helper_setting_is_named_and_taken_as_auto(monkeypatch):
    monkeypatch.setenv("BLOCKSIM_COMPILE_HELPER", "yes")
    monkeypatch.setattr(parallel, "busy_cores", lambda: 0.0)
    with pytest.warns(UserWarning, match="BLOCKSIM_COMPILE_HELPER='yes' is not 0, 1 or auto"):
        assert parallel.enabled() == ((parallel.os.cpu_count() or 1) >= 2)
    monkeypatch.setenv("BLOCKSIM_COMPILE_HELPER", " 0 ")
    assert not parallel.enabled()
