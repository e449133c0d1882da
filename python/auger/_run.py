"""Runs the engine as a child process: its one-line errors become AugerError, its `warning:`
lines AugerWarning, its JSON progress lines a tqdm bar; a keyboard interrupt is forwarded as
SIGINT and the engine's own clean-up (nothing left that looks complete) is waited for."""
import json
import signal
import subprocess
import threading
import warnings

from ._bin import binary


class AugerError(Exception):
    """The engine refused or failed: the message is its one-line error."""


class AugerWarning(UserWarning):
    """A warning the engine printed (a plausible range, a coarse step, a diverged rod allowed)."""


class _Bar:
    """A tqdm bar per progress stage, where tqdm is installed; nothing otherwise."""

    def __init__(self, show):
        self.show = show
        self.bar = None
        self.stage = None
        try:
            from tqdm.auto import tqdm

            self.tqdm = tqdm
        except ImportError:
            self.tqdm = None

    def update(self, line):
        if not self.show or self.tqdm is None:
            return
        if line["stage"] != self.stage:
            self.close()
            self.stage = line["stage"]
            self.bar = self.tqdm(total=line["total"], desc=line["stage"], unit="rod")
        self.bar.total = line["total"]
        self.bar.n = line["done"]
        self.bar.set_postfix(diverged=line["diverged"], chunk=line.get("chunk") or "-", refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def run(args, progress=True):
    """Runs `auger ARGS --progress json`-style commands; returns stdout. `args` must already
    hold `--progress json` where the command takes it."""
    proc = subprocess.Popen(
        [binary(), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    errors, out_chunks = [], []
    bar = _Bar(progress)

    def read_stdout():
        out_chunks.append(proc.stdout.read())

    reader = threading.Thread(target=read_stdout, daemon=True)
    reader.start()
    try:
        for raw in proc.stderr:
            line = raw.rstrip("\n")
            if line.startswith("{") and '"stage"' in line:
                try:
                    bar.update(json.loads(line))
                    continue
                except (json.JSONDecodeError, KeyError):
                    pass
            if line.startswith("warning: "):
                warnings.warn(line[len("warning: "):], AugerWarning, stacklevel=3)
            elif line.startswith("error: "):
                errors.append(line[len("error: "):])
            elif line.strip():
                errors.append(line)
        proc.wait()
    except KeyboardInterrupt:
        # The engine removes what it was writing and exits 130; wait for that clean-up.
        proc.send_signal(signal.SIGINT)
        proc.wait()
        raise
    finally:
        bar.close()
        reader.join()
    if proc.returncode != 0:
        message = next((e for e in reversed(errors) if e), f"auger exited with {proc.returncode}")
        raise AugerError(message)
    return "".join(out_chunks)
