"""``python -m jcfpm``: the same command line as ``jcfpm`` (jcfpm.cli)."""
import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
