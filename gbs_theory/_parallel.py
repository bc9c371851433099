"""Calls of one function spread over local worker processes or a Dask cluster.

:func:`parallel_calls` is the one executor behind :func:`gbs_theory.run_experiment` (its
batches of trials) and ``gbs-theory figures`` (its problems): in this process, with
joblib's worker processes, or on a Dask client, which need not be the default one.
"""

__all__ = ["parallel_calls"]


def parallel_calls(fn, calls, *, n_jobs=1, client=None, common=()):
    """Yield ``(j, fn(*common, *calls[j]))`` for every call, as each finishes.

    Parameters
    ----------
    fn : callable
        Picklable (a module-level function) when run elsewhere than in this process.
    calls : sequence of tuple
        The arguments of each call after ``common``.
    n_jobs : int, default 1
        joblib worker processes; with 1, or a single call, the calls run here, in order.
    client : dask.distributed.Client, optional
        Run on this cluster instead (``n_jobs`` is then ignored); ``common`` is sent to
        every worker once, and results come in the order they finish.
    common : tuple
        Leading arguments shared by every call.

    Examples
    --------
    >>> list(parallel_calls(pow, [(2,), (3,)], common=(10,)))
    [(0, 100), (1, 1000)]
    """
    if client is not None:
        from dask.distributed import as_completed

        shared = [client.scatter(c, broadcast=True) for c in common]
        futures = {client.submit(fn, *shared, *args, pure=False): j for j, args in enumerate(calls)}
        for future in as_completed(futures, loop=client.loop):
            yield futures[future], future.result()
    elif n_jobs == 1 or len(calls) <= 1:
        for j, args in enumerate(calls):
            yield j, fn(*common, *args)
    else:
        from joblib import Parallel, delayed

        results = Parallel(n_jobs=n_jobs, return_as="generator")(delayed(fn)(*common, *args) for args in calls)
        yield from enumerate(results)
