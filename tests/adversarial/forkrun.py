"""Run ``python -m iapf ARGS`` for many ARGS, one forked process each, imports paid once.

Reads a JSON list of argument lists on stdin; writes a JSON list of
``{"status", "stdout", "stderr", "seconds", "cpu_seconds"}`` on stdout, in the same order. Each
child runs the package's ``__main__`` exactly as ``python -m iapf`` does (an uncaught
exception prints its traceback and exits 1; a signal ends it as it would end the
command), with its own stdout and stderr files, and is killed after the time limit
given as the first argument [s] (status ``"timeout"``).
"""

from __future__ import annotations

import json
import os
import runpy
import signal
import sys
import tempfile
import time

from iapf.cli import build_parser


def _child(args: list[str], out: int, err: int) -> None:
    os.dup2(out, 1)
    os.dup2(err, 2)
    sys.argv = ["iapf", *args]
    try:
        runpy.run_module("iapf", run_name="__main__", alter_sys=True)
    except SystemExit as stop:
        code = stop.code
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code if isinstance(code, int) else 1)
    except BaseException:
        import traceback

        traceback.print_exc()
        sys.stderr.flush()
        os._exit(1)
    sys.stdout.flush()
    os._exit(0)


def _one(args: list[str], limit: float) -> dict[str, object]:
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        started = time.monotonic()
        pid = os.fork()
        if pid == 0:
            _child(args, out.fileno(), err.fileno())
        status: object = "timeout"
        cpu = float("nan")
        while time.monotonic() - started < limit:
            done, code, usage = os.wait4(pid, os.WNOHANG)
            if done:
                status = os.waitstatus_to_exitcode(code)
                cpu = usage.ru_utime + usage.ru_stime
                break
            time.sleep(0.005)
        else:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        seconds = time.monotonic() - started
        out.seek(0)
        err.seek(0)
        return {
            "status": status,
            "stdout": out.read().decode("utf-8", "replace"),
            "stderr": err.read().decode("utf-8", "replace"),
            "seconds": seconds,
            "cpu_seconds": cpu,
        }


def main() -> None:
    limit = float(sys.argv[1])
    build_parser()  # imports every subcommand once, here; the children inherit them
    jobs = json.load(sys.stdin)
    results = [_one(args, limit) for args in jobs]
    json.dump(results, sys.stdout)


if __name__ == "__main__":
    main()
