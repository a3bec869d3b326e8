"""The ``tfc`` command line: parse → case/workflow → call the library → print/write.

Only the CLI configures logging handlers. Subcommands live in ``tfc/commands/`` (one module
each) and appear here only once they work end to end.
"""
from __future__ import annotations

import argparse
import errno
import importlib
import logging
import signal
import sys
import threading
import traceback

from . import __version__
from .errors import ConfigError, InputFileError, TfcError

COMMANDS = [
    "tfc.commands.check",
    "tfc.commands.list_builtins",
    "tfc.commands.static",
    "tfc.commands.thermal",
    "tfc.commands.convert_cml",
    "tfc.commands.export_cml",
    "tfc.commands.contact_curves",
    "tfc.commands.two_dof",
    "tfc.commands.dynamics",
    "tfc.commands.touchdown",
    "tfc.commands.dynamic_touchdown",
    "tfc.commands.compare_heat_models",
    "tfc.commands.ambient_sweep",
    "tfc.commands.export_protrusion",
    "tfc.commands.heater_response",
    "tfc.commands.fit_body",
    "tfc.commands.sweep",
]

#: commands that run no solver: they skip the process-wide BLAS limit (importing scipy.linalg and
#: inspecting the loaded libraries), which would cost more CPU than the command itself
NO_SOLVER_COMMANDS = {"check", "list", "convert-cml", "export-cml"}

log = logging.getLogger("tfc.cli")


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


def command_name(modname: str) -> str:
    """The subcommand a module of :data:`COMMANDS` defines (its ``NAME``), known without importing it."""
    return _COMMAND_NAMES.get(modname, modname.rsplit(".", 1)[1].replace("_", "-"))


_COMMAND_NAMES = {"tfc.commands.list_builtins": "list"}


def selected_commands(argv: list[str] | None) -> list[str]:
    """The command modules a command line needs: only the one it names (start-up imports nothing
    of the others, so ``tfc --version`` and ``tfc check`` stay cheap); all for ``--help``, a bare
    ``tfc`` or an unknown command (whose message lists every choice)."""
    if argv is None:
        return list(COMMANDS)
    args = iter(argv)
    for a in args:
        if a == "--threads":
            next(args, None)
        elif not a.startswith("-"):
            named = [m for m in COMMANDS if command_name(m) == a]
            return named or list(COMMANDS)
    return [] if "--version" in argv and not {"-h", "--help"} & set(argv) else list(COMMANDS)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; with ``argv``, only the subcommand it names is imported and added."""
    parser = argparse.ArgumentParser(
        prog="tfc", description="Thermal flying-height control of hard-disk-drive sliders: air bearing, "
                                "FE slider body, HDI heat transfer, coupled TFC loop, contact and dynamics.")
    parser.add_argument("--version", action="version", version=f"tfc {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv: debug)")
    parser.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors, no progress bars")
    parser.add_argument("--threads", type=_positive_int, default=1, metavar="N",
                        help="BLAS threads of the solvers (default 1: fastest for tfc's sparse "
                             "solvers and fair to other processes)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for modname in selected_commands(argv):
        mod = importlib.import_module(modname)
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def configure_logging(verbose: int, quiet: bool) -> None:
    """Log lines to stderr.

    Off a terminal (a log file, CI) the default level is INFO: one line per power, case or model
    of a job; ``-v`` adds the solvers' iterations (:data:`tfc.progress.VERBOSE`), ``-vv`` debug
    lines. On a terminal a status line with a bar per running task replaces the INFO lines
    (warnings and errors are printed above it); ``-q`` leaves only warnings and errors.
    """
    from . import progress

    interactive = sys.stderr.isatty()
    if quiet:
        level = logging.WARNING
    elif verbose >= 2:
        level = logging.DEBUG
    elif verbose == 1:
        level = progress.VERBOSE
    elif not interactive:
        level = logging.INFO
    else:
        level = logging.WARNING
    if interactive and not quiet:
        bars = progress.TerminalBars(sys.stderr)
        handler: logging.Handler = progress.BarLogHandler(sys.stderr, bars)
        progress.set_reporter(bars.report)
    else:
        handler = logging.StreamHandler(sys.stderr)
        progress.set_reporter(None)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s", "%H:%M:%S"))
    for name in ("tfc", "fem_models"):  # (the FE body package logs under its own name)
        root = logging.getLogger(name)
        root.handlers[:] = [handler]
        root.setLevel(level)
        root.propagate = False


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 0
    configure_logging(args.verbose, args.quiet)
    previous = _terminate_as_interrupt()
    try:
        from .threads import apply_process_policy, set_solver_threads

        if args.command in NO_SOLVER_COMMANDS:   # the BLAS inspection would cost more than the command
            set_solver_threads(args.threads)
        else:
            apply_process_policy(args.threads)
        return int(args._run(args) or 0)
    except (ConfigError, InputFileError) as exc:
        print(f"tfc {args.command}: {exc}", file=sys.stderr)
        return 2
    except TfcError as exc:
        print(f"tfc {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        print(f"tfc {args.command}: interrupted", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
    except BrokenPipeError:  # output piped into `head` and the like: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:  # the OS refused: unwritable or full output, a file that vanished
        return _report(args, exc, _os_message(exc), 2 if exc.errno in _BAD_PATH_ERRNOS else 1)
    except MemoryError as exc:
        return _report(args, exc, "out of memory (use a coarser air-bearing grid or FE mesh)", 1)
    except Exception as exc:  # a failed computation: one line, the traceback only with -v
        return _report(args, exc, f"{type(exc).__name__}: {exc}", 1)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


# errors of a path the user gave (exit 2); other OS errors (disk full, I/O) are a failed run (exit 1)
_BAD_PATH_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOTDIR, errno.EISDIR, errno.EEXIST,
                    errno.ENOENT, errno.ENAMETOOLONG}


def _os_message(exc: OSError) -> str:
    from .resources import os_reason

    where = exc.filename if exc.filename is not None else ""
    return f"{where}: {os_reason(exc)}" if where else f"OS error: {os_reason(exc)}"


def _report(args: argparse.Namespace, exc: BaseException, message: str, code: int) -> int:
    if args.verbose:
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
    hint = "" if args.verbose else " (run with -v for the traceback)"
    print(f"tfc {args.command}: error: {message}{hint}", file=sys.stderr)
    return code


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that run records end ``interrupted`` with what they hold."""


def _terminate_as_interrupt():
    """Turn SIGTERM into :class:`Terminated` in the main thread; returns the previous handler."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise Terminated()
    return signal.signal(signal.SIGTERM, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
