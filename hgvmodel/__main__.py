import sys

from hgvmodel.cli import command

sys.exit(command())
