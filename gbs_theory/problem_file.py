"""A problem file: one :class:`~gbs_theory.problem.Problem` in a versioned NumPy ``.npz``.

The file holds what builds the problem, not the hypothesis space, which
:func:`load_problem` recomputes (with :func:`~gbs_theory.problem.make_problem`'s default
tie tolerances) and which is therefore equal to the saved problem's. Every field is a
plain array (no pickled object: files are read with ``allow_pickle=False``); strings are
0-d unicode arrays, scalars 0-d arrays.

Format version 1, its fields:

==================== ================================ =============================================
field                dtype, shape                     meaning
==================== ================================ =============================================
``format``           str                              always ``"gbs-theory problem"``
``format_version``   int64, ()                        1
``name``             str                              ``Problem.name``
``description``      str                              ``Problem.description``
``gamma``            float64, ()                      discount of the MDP
``next_state``       int64, (X, A)                    deterministic MDPs: ``next_state[x, a]`` is
                                                      the state reached from ``x`` under ``a``
``P``                float64, (A, X, X)               otherwise: dense transitions ``P[a, x, y]``
``rewards``          float64, (K, X) or (K, X, A)     the reward sample ``R_rho``
``prior``            float64, (K,)                    ``p_0(r_k)``
``true_reward_index`` int64, ()                       row of ``rewards`` that is r*
``noise_model``      str                              ``"per_action"`` or ``"aggregated"``
``noise_gamma_star`` float64, () or (N,)              the :class:`~gbs_theory.noise.NoiseModel`'s
``noise_beta_star``  float64, () or (N,)              values, constant or per cell
``noise_gamma_hat``  float64, () or (N,)
``noise_beta_hat``   float64, () or (N,)
``noise_n_actions``  int64, ()                        ``n_actions``, or -1 for none
``noise_atol``       float64, ()                      tolerance of the noise's normalisation
``params``           str                              ``Problem.params`` as JSON (tuples come back
                                                      as lists)
==================== ================================ =============================================

Exactly one of ``next_state`` and ``P`` is present. A file with a missing or unknown
field, another format or another version is refused with an
:class:`~gbs_theory.errors.InvalidInputError` naming the field; the arrays are then
validated by the constructors (:class:`~gbs_theory.mdp.FiniteMDP`,
:class:`~gbs_theory.noise.NoiseModel`, :func:`~gbs_theory.problem.make_problem`), whose
messages are kept, prefixed by the file's path.
"""

import json
import os
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np

from .errors import AxisOrderWarning, InvalidInputError
from .mdp import FiniteMDP
from .noise import NoiseModel
from .problem import Problem, make_problem

__all__ = ["save_problem", "load_problem", "FORMAT", "FORMAT_VERSION"]

#: The ``format`` field of every problem file.
FORMAT = "gbs-theory problem"
#: The only ``format_version`` of a problem file this version writes and reads.
FORMAT_VERSION = 1

_NOISE_VALUES = ("gamma_star", "beta_star", "gamma_hat", "beta_hat")
_COMMON = ("format", "format_version", "name", "description", "gamma", "rewards", "prior", "true_reward_index",
           "noise_model", *(f"noise_{v}" for v in _NOISE_VALUES), "noise_n_actions", "noise_atol", "params")
_TRANSITIONS = ("next_state", "P")


def save_problem(problem, path):
    """Write ``problem`` to ``path`` as a problem file (module docstring), atomically.

    The file is written to a temporary file in the same directory, then moved onto
    ``path`` with :func:`os.replace`: a reader never sees a partial file, and an existing
    file is left intact if writing fails.

    Parameters
    ----------
    problem : Problem
    path : str or os.PathLike
        Written as given (NumPy's ``.npz`` suffix is not added).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InvalidInputError
        If ``problem`` is not a :class:`Problem`, its name or description holds a NUL
        character, or its ``params`` are not JSON-serialisable.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gbs_theory.domains import chain_world
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "chain.npz"
    >>> save_problem(chain_world(4, true_boundary=2), path).name
    'chain.npz'
    >>> load_problem(path).hypotheses.n_hypotheses
    3
    """
    owner = "save_problem"
    if not isinstance(problem, Problem):
        raise InvalidInputError(f"The 'problem' parameter of {owner} must be a Problem; "
                                f"got an object of type {type(problem).__name__} instead.")
    for text, label in ((problem.name, "name"), (problem.description, "description")):
        if "\x00" in text:  # NumPy's unicode arrays drop trailing NULs: the text would not come back
            raise InvalidInputError(f"The 'problem' parameter of {owner} must have a {label} without NUL "
                                    f"characters; got {text!r} instead.")
    path = Path(path)
    try:
        params = json.dumps(problem.params, sort_keys=True, default=_json_scalar)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"The 'problem' parameter of {owner} must have JSON-serialisable params; "
                                f"got {problem.params!r} instead ({exc}).") from None
    mdp, noise = problem.mdp, problem.noise
    fields = {
        "format": np.array(FORMAT), "format_version": np.array(FORMAT_VERSION, dtype=np.int64),
        "name": np.array(problem.name), "description": np.array(problem.description),
        "gamma": np.array(mdp.gamma, dtype=np.float64),
        "rewards": np.asarray(problem.rewards, dtype=np.float64), "prior": np.asarray(problem.prior, dtype=np.float64),
        "true_reward_index": np.array(problem.true_reward_index, dtype=np.int64),
        "noise_model": np.array(noise.model),
        **{f"noise_{v}": np.asarray(getattr(noise, v), dtype=np.float64) for v in _NOISE_VALUES},
        "noise_n_actions": np.array(-1 if noise.n_actions is None else noise.n_actions, dtype=np.int64),
        "noise_atol": np.array(noise.atol, dtype=np.float64),
        "params": np.array(params),
    }
    if mdp.is_deterministic:
        fields["next_state"] = np.asarray(mdp.next_state, dtype=np.int64)
    else:
        fields["P"] = np.asarray(mdp.dense_transitions(), dtype=np.float64)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez_compressed(f, **fields)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


def load_problem(path):
    """Read a problem file written by :func:`save_problem` and rebuild its :class:`Problem`.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Problem
        Equal to the saved one field by field (transitions as a dense array, or sparse
        for a deterministic MDP), its hypothesis space recomputed.

    Raises
    ------
    InvalidInputError
        If the file is missing or not a readable ``.npz``, is of another format or
        version, misses a field or holds an unknown one, a field has the wrong type, or
        the arrays fail the constructors' validation (their message, after the path).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gbs_theory.domains import chain_world
    >>> path = save_problem(chain_world(4, true_boundary=2), pathlib.Path(tempfile.mkdtemp()) / "chain.npz")
    >>> q = load_problem(path)
    >>> q.name, q.true_hypothesis
    ('chain', 1)
    """
    path = Path(path)
    if not path.is_file():
        raise InvalidInputError(f"The 'path' parameter of load_problem must name an existing problem file; "
                                f"got '{path}' instead.")
    if not zipfile.is_zipfile(path):
        raise InvalidInputError(f"The 'path' parameter of load_problem must name an .npz problem file (a zip archive "
                                f"written by save_problem); got '{path}', which is not a zip archive, instead.")
    try:
        npz = np.load(path, allow_pickle=False)  # a zip archive loads as an NpzFile
        with npz:
            data = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise InvalidInputError(f"The 'path' parameter of load_problem must name a readable .npz problem file; "
                                f"got '{path}' instead ({type(exc).__name__}: {exc}).") from None
    field = _Fields(data, path)
    if field.text("format") != FORMAT:
        field.fail("format", f"be {FORMAT!r}", repr(field.text("format")))
    version = field.integer("format_version")
    if version != FORMAT_VERSION:
        field.fail("format_version", f"be {FORMAT_VERSION} (the only version this gbs-theory reads)", repr(version))
    field.check_names()
    try:
        params = json.loads(field.text("params"))
    except json.JSONDecodeError as exc:
        field.fail("params", "be a JSON object", f"{field.text('params')!r} ({exc})")
    if not isinstance(params, dict):
        field.fail("params", "be a JSON object", repr(params))
    n_actions = field.integer("noise_n_actions")
    gamma, transitions = field.real("gamma"), field.array(*(k for k in _TRANSITIONS if k in data))
    noise_values = {v: _scalar_or_array(field.array(f"noise_{v}")) for v in _NOISE_VALUES}
    noise_model, noise_atol = field.text("noise_model"), field.real("noise_atol")
    name, description = field.text("name"), field.text("description")
    rewards, prior, k_true = field.array("rewards"), field.array("prior"), field.integer("true_reward_index")
    try:
        if "next_state" in data:
            with warnings.catch_warnings():  # the file's layout is fixed: no [a, x] table to suspect
                warnings.simplefilter("ignore", AxisOrderWarning)
                mdp = FiniteMDP.from_next_state(transitions, gamma)
        else:
            mdp = FiniteMDP(transitions, gamma)
        noise = NoiseModel(**noise_values, n_actions=None if n_actions == -1 else n_actions, model=noise_model,
                           atol=noise_atol)
        return make_problem(name, mdp, rewards, true_reward_index=k_true, prior=prior, noise=noise,
                            description=description, params=params)
    except InvalidInputError as exc:
        raise InvalidInputError(f"problem file '{path}': {exc}") from None


class _Fields:
    """Typed access to the arrays of one file, with messages naming the field."""

    def __init__(self, data, path):
        self.data, self.path = data, path

    def fail(self, name, rule, got):
        raise InvalidInputError(f"The '{name}' field of the problem file '{self.path}' must {rule}; "
                                f"got {got} instead.")

    def check_names(self):
        missing = [k for k in _COMMON if k not in self.data]
        if missing:
            self.fail(missing[0], f"be present (format version {FORMAT_VERSION})", "a file without it")
        present = [k for k in _TRANSITIONS if k in self.data]
        if len(present) != 1:
            self.fail("next_state' or 'P", "be present, exactly one of the two", f"fields {present}")
        unknown = sorted(set(self.data) - set(_COMMON) - set(_TRANSITIONS))
        if unknown:
            self.fail(unknown[0], f"not be present: it is not a field of format version {FORMAT_VERSION}",
                      "a file with it")

    def _get(self, name):
        if name not in self.data:
            self.fail(name, f"be present (format version {FORMAT_VERSION})", "a file without it")
        return self.data[name]

    def text(self, name):
        a = self._get(name)
        if a.dtype.kind != "U" or a.ndim != 0:
            self.fail(name, "be a string (a 0-d unicode array)", f"dtype {a.dtype} and shape {a.shape}")
        return str(a)

    def integer(self, name):
        a = self._get(name)
        if a.dtype.kind not in "iu" or a.ndim != 0:
            self.fail(name, "be an integer (a 0-d integer array)", f"dtype {a.dtype} and shape {a.shape}")
        return int(a)

    def real(self, name):
        a = self._get(name)
        if a.dtype.kind != "f" or a.ndim != 0:
            self.fail(name, "be a real number (a 0-d float array)", f"dtype {a.dtype} and shape {a.shape}")
        return float(a)

    def array(self, name):
        a = self._get(name)
        if a.dtype.kind not in "iuf":
            self.fail(name, "be a numeric array", f"dtype {a.dtype}")
        return a


def _scalar_or_array(a):
    return float(a) if a.ndim == 0 else a


def _json_scalar(value):
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")
