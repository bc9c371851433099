"""``python -m gbs_theory``: the ``gbs-theory`` command (:mod:`gbs_theory.cli`)."""

import sys

from .cli import main

sys.exit(main())
