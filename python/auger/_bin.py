"""Where the engine's binary is: the one this wheel installed (the scripts folder of this
Python), else AUGER_BIN, else `auger` on PATH."""
import os
import shutil
import sys
import sysconfig
from pathlib import Path

_NAME = "auger.exe" if sys.platform == "win32" else "auger"


def binary() -> str:
    """The path of the `auger` executable."""
    candidates = []
    env = os.environ.get("AUGER_BIN")
    if env:
        candidates.append(Path(env))
    for scheme in (None, f"{os.name}_user"):
        try:
            scripts = sysconfig.get_path("scripts", scheme) if scheme else sysconfig.get_path("scripts")
        except KeyError:
            continue
        candidates.append(Path(scripts) / _NAME)
    candidates.append(Path(sys.executable).parent / _NAME)
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return str(c)
    found = shutil.which(_NAME)
    if found:
        return found
    raise FileNotFoundError(
        "the auger binary was not found: install the wheel (pip install .) or set AUGER_BIN"
    )
