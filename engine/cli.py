"""The ``blocksim`` command line: a thin layer over :mod:`blocksim.api`.

Exit codes: 0 success; 1 unexpected internal error (a bug: please report it with
``--debug`` output); 2 the diagram, a file or the command line is wrong, or the results
could not be written (they are then kept in a file in the temporary folder, named in
the message); 3 the run stopped part-way (what was computed is written); 130 interrupted
with Ctrl-C, 143 stopped by SIGTERM (both write what was computed); 141 the output pipe
was closed (``blocksim blocks | head``).
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import yaml

from .errors import BlocksimError, SimulationError
from .yamlio import YamlLimitError, safe_load

EXIT_OK, EXIT_BUG, EXIT_INPUT, EXIT_FAILED_RUN, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE if hasattr(signal, "SIGPIPE") else 141


class Terminated(KeyboardInterrupt):
    """SIGTERM (a scheduler, ``timeout``, ``docker stop``), handled like Ctrl-C: the run
    stops at the next chunk and what was computed is written."""

    def __init__(self, signum: int):
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


def _on_terminate(signum: int, frame: Any) -> None:
    raise Terminated(signum)


def _interrupt_code(exc: BaseException | None) -> int:
    """130 for Ctrl-C, 128 + the signal number for a signal such as SIGTERM (143)."""
    while exc is not None and not isinstance(exc, KeyboardInterrupt):
        exc = exc.__cause__
    return 128 + exc.signum if isinstance(exc, Terminated) else EXIT_INTERRUPTED

#: entry-point group through which block libraries add subcommands (e.g. `capability`)
COMMANDS_GROUP = "blocksim.commands"


#: YAML 1.1 reads these as booleans; on the command line they are refused (write true/false)
_YAML11_BOOLEANS = {"yes", "no", "on", "off", "y", "n"}


def _parse_sets(items: list[str]) -> dict[str, Any]:
    """``--set name=value`` → {name: value}: numbers, lists, true/false, or expression text
    (evaluated with the diagram's parameters, like a value in the YAML file)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise BlocksimError(f"--set takes name=value (e.g. --set J=0.02), got '{item}'")
        if value.strip().lower() in _YAML11_BOOLEANS:
            raise BlocksimError(f"--set {item}: '{value.strip()}' is neither a number nor "
                                "true/false; give a number, an expression, or true/false")
        try:
            out[key.strip()] = safe_load(value)
        except (yaml.YAMLError, YamlLimitError):
            out[key.strip()] = value
    return out


def _count(text: str) -> int:
    """A count on the command line: ``2000000000`` or ``2e9``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of steps: '{text}'") from None
    if not (math.isfinite(value) and value == int(value)):
        raise argparse.ArgumentTypeError(f"not a whole number of steps: '{text}'")
    return int(value)


#: runs with at least this many steps say so before they start
ANNOUNCE_STEPS = 10_000_000


def _solver_flags(args: argparse.Namespace) -> dict[str, Any]:
    """``--solver``, ``--step``, ``--t-end`` as solver settings, each checked here."""
    solver: dict[str, Any] = {}
    if args.solver is not None:
        solver["method"] = args.solver.strip()
        if not solver["method"]:
            raise BlocksimError("--solver needs a name: euler, heun, rk4 (fixed step) or "
                                "RK45, LSODA, BDF, ... (variable step)")
    if args.step_limit is not None:
        if not args.step_limit > 0:
            raise BlocksimError(f"--step-limit takes a positive number of steps, got "
                                f"{args.step_limit}")
        solver["step_limit"] = args.step_limit
    for flag, key in (("--step", "step"), ("--t-end", "t_end")):
        value = getattr(args, key)
        if value is None:
            continue
        if not (math.isfinite(value) and value > 0):
            raise BlocksimError(f"{flag} takes a positive, finite number of seconds; "
                                f"got {value:g}")
        solver[key] = value
    return solver


def _progress_bar(enabled: bool):
    """A tqdm bar on a terminal for runs longer than ~2 s: ``(update(t, t_end), close(t))``.

    The bar appears at the first update 2 s after the first one (tqdm's own ``delay``
    never shows a bar that is refreshed by hand); ``close(t)`` draws the last time reached
    (t_end for a finished run: 100 %) and ends the line, so the next output starts on a
    new line.
    """
    if not enabled or not sys.stderr.isatty():
        return lambda t, t_end: None, lambda t=None: None
    from tqdm import tqdm

    fmt = "{l_bar}{bar}| t = {n:.3g}/{total:.3g} s [{elapsed}<{remaining}]"
    state: dict[str, Any] = {"bar": None, "first": None, "last": 0.0, "t": 0.0, "end": 1.0}

    def update(t: float, t_end: float) -> None:
        now = time.monotonic()
        state["t"], state["end"] = t, t_end
        if state["first"] is None:
            state["first"] = now
        if now - state["last"] < 0.2:  # a refresh costs far more than a step
            return
        state["last"] = now
        bar = state["bar"]
        if bar is None:
            if now - state["first"] < 2.0:
                return
            bar = state["bar"] = tqdm(total=t_end, unit="s sim", bar_format=fmt)
        bar.total, bar.n = t_end, t
        bar.refresh()

    def close(t: float | None = None) -> None:
        bar = state["bar"]
        if bar is None:
            return
        bar.total, bar.n = state["end"], state["t"] if t is None else t
        bar.refresh()
        bar.close()

    return update, close


class _CompileLine(logging.Handler):
    """The engine's compile notices as one line on a terminal: "compiling d.yaml (first
    run; cached afterwards)… 3.2 s"; remembers the seconds for the results line."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.tty = sys.stderr.isatty()
        self.seconds: float | None = None

    def emit(self, record: logging.LogRecord) -> None:
        what = getattr(record, "blocksim_compile", None)
        if what == "start" and self.tty:
            print(record.getMessage(), end=" ", file=sys.stderr, flush=True)
        elif what == "done":
            self.seconds = float(getattr(record, "seconds", 0.0))
            if self.tty:
                print(f"{self.seconds:.1f} s", file=sys.stderr, flush=True)


@contextmanager
def _compile_line() -> Iterator[_CompileLine]:
    logger = logging.getLogger("blocksim")
    handler = _CompileLine()
    level = logger.level
    logger.addHandler(handler)
    if logger.getEffectiveLevel() > logging.INFO:
        logger.setLevel(logging.INFO)
    try:
        yield handler
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def cmd_run(args: argparse.Namespace) -> int:
    from . import api
    from .output import check_results_path
    from .results import FORMATS

    solver = _solver_flags(args)
    out = Path(args.output) if args.output else Path(Path(args.diagram).with_suffix(".csv").name)
    check_results_path(out, FORMATS)  # before the run: a wrong -o costs nothing
    if args.plot:
        check_figure_path(Path(args.plot))
    checked = api.load(args.diagram, _parse_sets(args.set), solver,
                       allow_plugins=args.allow_plugins)
    for figure in _figure_paths(checked, out, args):
        check_figure_path(figure)
    if checked.model.plugins:
        print(f"imported plugin modules: {', '.join(checked.model.plugins)}", file=sys.stderr)
    budget = _streaming_budget(checked, out, args)
    _announce(checked)
    update, close = _progress_bar(not args.no_progress)
    with _compile_line() as compiled:
        if budget is not None:
            return _run_streamed(checked, out, budget, update, close, compiled)
        return _run(checked, out, args, update, close, compiled)


def _announce(checked: Any) -> None:
    """Say up front how long a run is when it is long (the progress bar then says when
    it will end)."""
    from .plan import plan_for

    p = plan_for(checked)
    if p.n_steps >= ANNOUNCE_STEPS:
        print(f"blocksim: {p.n_steps:.3g} steps of {p.h:g} s to t_end = {p.t_end:g} s",
              file=sys.stderr)


def _compiled(line: _CompileLine) -> str:
    return "" if line.seconds is None else f", compiled in {line.seconds:.1f} s"


def _run(checked: Any, out: Path, args: argparse.Namespace, update: Any, close: Any,
         line: _CompileLine) -> int:
    from . import api

    code = EXIT_OK
    res: Any
    reached = None
    try:
        res = api.run(checked, backend=args.backend, progress=update)
        reached = float(res.time[-1]) if len(res.time) else None
    except SimulationError as exc:
        res = getattr(exc, "results", None)
        interrupted = res is not None and res.status == "interrupted"
        code = _interrupt_code(exc) if interrupted else EXIT_FAILED_RUN
        print(f"blocksim: run stopped: {exc}", file=sys.stderr)
        if res is None:
            return code
    finally:
        close(reached)
    _write_results(res, out)
    n = len(res.time)
    kept = f"{n} samples up to t = {res.time[-1]:.6g} s" if n else "no samples"
    print(f"results: {out} ({kept}, {len(res.columns)} columns, "
          f"{res.metadata['wall_time_s']:.3g} s wall, {res.metadata['backend']} backend"
          f"{_compiled(line)})")
    if code != EXIT_OK:
        print("         (partial: everything computed before the stop)")
    figures = checked.model.plots
    if args.plot:
        _figure(res, args.plot, figures[0] if figures else None)
        print(f"plot: {args.plot}")
    if not args.no_figures:
        folder = Path(args.figures) if args.figures else out.parent
        for spec in figures:
            if spec.file:
                print(f"figure: {_figure(res, folder / Path(spec.file).name, spec)}")
    return code


def _figure(res: Any, path: str | Path, spec: Any) -> Path:
    """Draw a figure after the run; a file that cannot be written is an OutputError
    (the results are already written)."""
    from .output import OutputError
    from .plot import plot

    try:
        return plot(res, path, spec)
    except OSError as exc:
        raise OutputError(f"cannot write figure {path}: {exc.strerror or exc} (the results "
                          "are written)") from None


def _figure_paths(checked: Any, out: Path, args: argparse.Namespace) -> list[Path]:
    """The figure files a run will draw (checked before it starts)."""
    paths = [Path(args.plot)] if args.plot else []
    if not args.no_figures:
        folder = Path(args.figures) if args.figures else out.parent
        paths += [folder / Path(spec.file).name for spec in checked.model.plots if spec.file]
    return paths


#: results files from this size (MB) on say that they are being written, and how long it took
ANNOUNCE_WRITE_MB = 50.0


def _write_results(res: Any, out: Path) -> None:
    """Write ``res`` to ``out`` (a file that takes a while says so first: size, then
    seconds); if that fails, keep them in the temporary folder and raise an
    :class:`~blocksim.output.OutputError` naming both files."""
    from .output import save_fallback

    size_mb = res.data.size * 24 / 2**20 if out.suffix.lower() == ".csv" else (
        res.data.nbytes / 2**20)  # CSV: ~24 characters per value at full precision
    announce = size_mb >= ANNOUNCE_WRITE_MB
    if announce:
        print(f"writing {out} (about {size_mb:.0f} MB)…", end=" ", file=sys.stderr,
              flush=True)
    start = time.monotonic()
    try:
        res.write(out)
        if announce:
            print(f"{time.monotonic() - start:.1f} s", file=sys.stderr, flush=True)
    except OSError as exc:
        raise save_fallback(res, out, exc) from None
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM while writing: keep them (NPZ)
        how = f"{str(exc) or 'interrupted'} while writing"
        print(f"blocksim: {save_fallback(res, out, OSError(0, how))}", file=sys.stderr)
        raise


def check_figure_path(path: Path) -> None:
    """A figure file: a suffix matplotlib writes, in a folder one can write to."""
    from matplotlib.backend_bases import FigureCanvasBase

    from .output import check_results_path

    kinds = tuple(f".{k}" for k in FigureCanvasBase.get_supported_filetypes())
    check_results_path(path, kinds, what="figure")


def _streaming_budget(checked, out: Path, args: argparse.Namespace) -> float | None:
    """MB to stream the log under, or None to hold it in memory.

    Streams when asked (``--memory-budget``) and, on its own, when the whole log would
    exceed the default budget; says why, or what to change when it cannot stream.
    """
    from .driver import default_backend
    from .plan import plan_for
    from .streaming import DEFAULT_MEMORY_BUDGET_MB, STREAM_FORMATS, log_bytes

    if args.memory_budget is not None:
        if not (math.isfinite(args.memory_budget) and args.memory_budget > 0):
            raise BlocksimError(f"--memory-budget takes a positive number of MB, got "
                                f"{args.memory_budget:g}")
        return args.memory_budget
    size_mb = log_bytes(plan_for(checked)) / 2**20
    if size_mb <= DEFAULT_MEMORY_BUDGET_MB:
        return None
    problem = []
    if out.suffix.lower() not in STREAM_FORMATS:
        problem.append(f"write {' or '.join(STREAM_FORMATS)} (-o), not {out.suffix}")
    if not checked.model.solver.fixed_step:
        problem.append("use a fixed-step solver (euler, heun, rk4)")
    if (args.backend or default_backend()) == "python":
        problem.append("run on the numba backend (--backend auto or numba)")
    if problem:
        raise BlocksimError(
            f"the log of this run would take {size_mb:.4g} MB, more than the memory budget "
            f"({DEFAULT_MEMORY_BUDGET_MB:.4g} MB). To stream it to the file in chunks, "
            f"{'; '.join(problem)}. Or log less (log: interval, signals), or raise the "
            "budget with --memory-budget MB.")
    print(f"blocksim: the log would take {size_mb:.4g} MB (> {DEFAULT_MEMORY_BUDGET_MB:.4g} MB):"
          f" streaming it to {out} in chunks (--memory-budget MB sets the budget)",
          file=sys.stderr)
    return DEFAULT_MEMORY_BUDGET_MB


def _run_streamed(checked: Any, out: Path, budget_mb: float, update: Any, close: Any,
                  line: _CompileLine) -> int:
    """Compiled run whose log goes to the file in chunks (memory bounded by the budget)."""
    from .streaming import run_to_file

    try:
        summary = run_to_file(checked, out, memory_budget=int(budget_mb * 2**20),
                              progress=update)
    except SimulationError as exc:
        print(f"blocksim: run stopped: {exc}", file=sys.stderr)
        print(f"results: {out} (partial: everything computed before the stop)")
        return EXIT_FAILED_RUN
    except KeyboardInterrupt as exc:
        print(f"blocksim: {str(exc) or 'interrupted'}", file=sys.stderr)
        if getattr(exc, "results_path", None) is not None:
            print(f"results: {out} (partial: everything computed before the stop)")
        else:
            print("         (before the run started: nothing was written)")
        return _interrupt_code(exc)
    finally:
        close()
    print(f"results: {out} ({summary['rows']} rows streamed in {summary['chunks']} chunks, "
          f"{summary['wall_time_s']:.3g} s wall, numba backend{_compiled(line)})")
    if checked.model.plots:
        print(f"         figures are not drawn for a streamed run: plot the file with "
              f"`blocksim plot {out} -o figure.png`")
    return EXIT_OK


def cmd_check(args: argparse.Namespace) -> int:
    from . import api

    checked = api.load(args.diagram, _parse_sets(args.set), _solver_flags(args),
                       allow_plugins=args.allow_plugins)
    m = checked.model
    s = m.solver
    print(f"{args.diagram}: OK")
    from .checks import step_count

    steps = step_count(m, checked.base_step, s.t_end)
    print(f"  blocks: {len(m.blocks)}   connections: {len(m.connections)}   "
          f"solver: {s.method}, base step {checked.base_step:g} s, t_end {s.t_end:g} s, "
          f"{steps:.4g} steps")
    rates: dict[str, list[str]] = {}
    for name, rate in checked.rates.items():
        rates.setdefault(str(rate), []).append(name)
    print("  rates:")
    for text, names in rates.items():
        print(f"    {text}: {', '.join(names)}")
    print("  execution order:")
    for i, name in enumerate(checked.order, 1):
        print(f"    {i:3d}. {name} ({m.blocks[name].type_name})")
    from .plan import plan_for

    skipped = plan_for(checked).not_computed
    if skipped:
        print(f"  not computed ({len(skipped)}): the blocks they feed do not read them, "
              "their constant inputs known (docs/engine.md)")
        for name, why in skipped.items():
            print(f"    {name}: {why}")
    described: list[Any] = [d for b in m.blocks.values()
                             if callable(d := getattr(b, "describe", None))]
    if described:  # blocks whose ports come from a file (fmi.fmu: an FMU's variables)
        print("  blocks described by their files:")
        for describe in described:
            for line in describe():
                print(f"    {line}")
    if m.boundaries:
        print("  co-simulation boundaries:")
        for inserted in m.boundaries:
            for line in inserted.describe():
                print(f"    {line}")
    from .parts import split

    parts = split(checked)
    if parts:
        print(f"  independent parts: {len(parts)} (no signal between them; the compiled "
              "backend runs them side by side, a thread each, in runs of 10^5 steps or more)")
        for i, part in enumerate(parts, 1):
            names = list(part.model.blocks)
            shown = ", ".join(names[:6]) + (f" (+{len(names) - 6} more)" if len(names) > 6
                                            else "")
            print(f"    {i}. {len(names)} blocks: {shown}")
    print("  algebraic loops: none")
    from .unitflow import unknown_units

    unknown = unknown_units(m, checked.units)
    if unknown:
        shown = ", ".join(unknown[:8]) + (f" (+{len(unknown) - 8} more)" if len(unknown) > 8
                                          else "")
        print(f"  outputs of unknown unit (not checked; a math.gain or a source "
              f"takes `unit:`): {shown}")
    return EXIT_OK


def cmd_blocks(args: argparse.Namespace) -> int:
    from . import registry
    from .docgen import block_markdown

    if args.type:
        print(block_markdown(registry.get(args.type)))
        return EXIT_OK
    types = registry.all_types()
    width = max((len(n) for n in types), default=10)
    for name, cls in types.items():
        print(f"{name:<{width}}  {cls.summary()}")
    print(f"\n{len(types)} block types. `blocksim blocks TYPE` shows one in full.")
    return EXIT_OK


def cmd_docs(args: argparse.Namespace) -> int:
    from .docgen import reference_markdown

    text = reference_markdown(args.include_plugins)
    try:
        Path(args.output).write_text(text, encoding="utf-8")
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise BlocksimError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {args.output}")
    return EXIT_OK


def cmd_graph(args: argparse.Namespace) -> int:
    from . import api
    from .graph import write_graph

    out = Path(args.output)
    if out.suffix.lower() not in (".dot", ".png", ".svg", ".pdf"):  # before loading
        raise BlocksimError(f"cannot draw a graph as '{out.suffix or out.name}': use "
                            "-o file.png, .svg, .pdf or .dot")
    how = write_graph(api.load(args.diagram, allow_plugins=args.allow_plugins), out)
    print(f"wrote {out} ({how})")
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    from .plot import has_display, plot, show
    from .results import read

    if args.output is None and not has_display():
        raise BlocksimError("no display to show the figure in (no $DISPLAY or "
                            "$WAYLAND_DISPLAY): write it to a file with -o fig.png "
                            "(or .svg, .pdf)")
    if args.output is not None:
        check_figure_path(Path(args.output))
    res = read(args.results)
    if not len(res.time):
        raise BlocksimError(f"{args.results} holds no samples: nothing to plot")
    title = Path(args.results).name
    if args.output is None:
        show(res, signals=args.signals or None, title=title)
        return EXIT_OK
    plot(res, args.output, signals=args.signals or None, title=title)
    print(f"wrote {args.output}")
    return EXIT_OK


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="blocksim", description="Typed block diagrams in YAML: "
                                 "check, run and plot.", epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True)

    def diagram_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("diagram", help="diagram YAML file")
        p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                       help="override a parameter (or block.param); repeatable")
        p.add_argument("--allow-plugins", action="store_true",
                       help="import the plugin modules the diagram names (runs their code)")
        p.add_argument("--t-end", type=float, help="end time (s)")
        p.add_argument("--solver", help="euler|heun|rk4 or RK45|LSODA|BDF|... (any case)")
        p.add_argument("--step", type=float, help="base step (s) for fixed-step solvers")
        p.add_argument("--step-limit", type=_count, metavar="N",
                       help="allow runs of up to N base steps (default 1e9, or the "
                       "diagram's `solver: step_limit:`)")

    p = sub.add_parser("run", help="simulate a diagram and write its results")
    diagram_args(p)
    p.add_argument("-o", "--output", help="results file: .csv .npz .parquet .mat .mf4 "
                   "(default: <diagram>.csv in the current folder)")
    p.add_argument("--backend", choices=("auto", "python", "numba"),
                   help="auto (default, or $BLOCKSIM_BACKEND: numba when every block "
                   "compiles, else python, saying which block prevented it), python "
                   "(reference) or numba")
    p.add_argument("--plot", help="also draw the diagram's first `plot:` figure (or the "
                   "first signals) to this file")
    p.add_argument("--memory-budget", type=float, metavar="MB",
                   help="stream the log to the (CSV or Parquet) results file in chunks "
                   "holding at most this many MB in memory (numba backend, fixed step; no "
                   "--plot). Runs whose log would exceed 1024 MB stream on their own")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true",
                   help="do not draw the figures the diagram's `plot:` sends to files")
    p.add_argument("--figures", metavar="DIR",
                   help="folder for the diagram's `plot:` figures (default: next to the "
                   "results file)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("check", help="check a diagram; print blocks, rates, order, loops")
    diagram_args(p)
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("blocks", help="list block types, or document one")
    p.add_argument("type", nargs="?", help="a block type, e.g. math.gain")
    p.set_defaults(func=cmd_blocks)

    p = sub.add_parser("docs", help="write the block reference (markdown)")
    p.add_argument("-o", "--output", default="docs/blocks.md")
    p.add_argument("--include-plugins", action="store_true",
                   help="also document blocks of installed plugins (default: built-ins)")
    p.set_defaults(func=cmd_docs)

    p = sub.add_parser("graph", help="draw the diagram's blocks and connections, "
                       "subsystems framed (graphviz when installed, else matplotlib)")
    p.add_argument("diagram")
    p.add_argument("-o", "--output", required=True, help="file.png, .svg, .pdf or .dot")
    p.add_argument("--allow-plugins", action="store_true")
    p.set_defaults(func=cmd_graph)

    p = sub.add_parser("plot", help="plot signals of a results file")
    p.add_argument("results", help="results file (.csv .npz .parquet .mat .mf4)")
    p.add_argument("signals", nargs="*", help="signal names (default: the first few)")
    p.add_argument("-o", "--output", help="figure file, e.g. fig.png (default: a window, "
                   "on a desktop)")
    p.set_defaults(func=cmd_plot)

    for ep in entry_points(group=COMMANDS_GROUP):  # subcommands of block libraries
        try:
            ep.load()(sub)
        except (Exception, SystemExit) as exc:  # a broken plugin must not stop blocksim
            dist = getattr(ep.dist, "name", None) or "unknown distribution"
            print(f"blocksim: warning: command plugin '{ep.value}' (entry point '{ep.name}' "
                  f"of {dist}) failed on import, its commands are unavailable: "
                  f"{type(exc).__name__}: {exc}", file=sys.stderr)
    return ap


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit code (see the module docstring)."""
    in_main_thread = hasattr(signal, "SIGTERM") and _main_thread()
    previous = signal.signal(signal.SIGTERM, _on_terminate) if in_main_thread else None
    args: argparse.Namespace | None = None
    try:
        args = parser().parse_args(argv)
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return code
    except BlocksimError as exc:
        if args is not None and args.debug:
            raise
        print(f"blocksim: error: {exc}", file=sys.stderr)
        return exc.exit_code if exc.exit_code in (EXIT_INPUT, EXIT_FAILED_RUN) else EXIT_INPUT
    except KeyboardInterrupt as exc:
        print(f"blocksim: {str(exc) or 'interrupted'}", file=sys.stderr)
        return _interrupt_code(exc)
    except BrokenPipeError:  # `blocksim blocks | head`: the reader has what it wanted
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as exc:  # a bug: say so, briefly
        if args is not None and args.debug:
            raise
        print(f"blocksim: internal error: {type(exc).__name__}: {exc} (rerun with --debug "
              "for the traceback, and please report it)", file=sys.stderr)
        return EXIT_BUG
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _silence_stdout() -> None:
    """After a closed pipe: point stdout at /dev/null so the exit flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
