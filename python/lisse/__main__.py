"""`python -m lisse ...`: the `lisse` command."""
import sys

from .cli import main

sys.exit(main())
