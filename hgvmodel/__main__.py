"""Run the ``hgv`` command line as ``python -m hgvmodel``."""

import sys

from hgvmodel.cli import command

sys.exit(command())
