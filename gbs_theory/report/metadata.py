"""The run metadata written beside every report: when, by which command, with which software and code."""

import datetime
import platform

import cvxpy
import matplotlib
import networkx
import numpy
import scipy

from .. import __version__
from .cache import code_hash

__all__ = ["software_versions", "run_metadata"]


def software_versions():
    """Versions of gbs-theory, Python and the libraries a report's numbers depend on (name to str)."""
    return {"gbs-theory": __version__, "python": platform.python_version(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "networkx": networkx.__version__, "matplotlib": matplotlib.__version__,
            "cvxpy": cvxpy.__version__}


def run_metadata(command, parameters):
    """The metadata dict of one run: creation time (UTC), command, parameters, software versions, code hash."""
    return {"created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "command": command, "parameters": parameters, "versions": software_versions(), "code": code_hash()}
