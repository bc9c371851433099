"""The BLAS thread count of a benchmark, set from ``--blas-threads`` before numpy loads.

On a loaded machine BLAS's idle threads spin and inflate the process CPU time several-fold,
unevenly between the code and its baseline; a benchmark that reports CPU time calls
:func:`limit_blas` on its arguments before it imports numpy (default: one thread).
"""

import os


def limit_blas(argv):
    """Set the BLAS thread count of ``--blas-threads`` (default 1) in the environment, before numpy loads."""
    n = "1"
    for i, a in enumerate(argv):
        if a.startswith("--blas-threads="):
            n = a.split("=", 1)[1]
        elif a == "--blas-threads" and i + 1 < len(argv):
            n = argv[i + 1]
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = n
