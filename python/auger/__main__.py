"""`python -m auger ARGS`: the engine's command line."""
import os
import sys

from ._bin import binary


def main():
    exe = binary()
    if os.name == "posix":
        os.execv(exe, [exe, *sys.argv[1:]])
    import subprocess

    sys.exit(subprocess.call([exe, *sys.argv[1:]]))


if __name__ == "__main__":
    main()
