"""``python -m shearer_doe`` runs the command-line interface."""

import sys

from shearer_doe.cli import main

if __name__ == "__main__":
    sys.exit(main())
