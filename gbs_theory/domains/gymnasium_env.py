"""Bring your own MDP: a Gymnasium environment that exposes its model, as a domain.

Gymnasium's toy-text environments (``FrozenLake-v1`` 4 x 4 or 8 x 8, slippery or not,
``FrozenLake8x8-v1``, ``CliffWalking-v1``, ``Taxi-v4``) publish their dynamics as
``env.unwrapped.P``; :meth:`~gbs_theory.mdp.FiniteMDP.from_gymnasium` reads it into a
:class:`~gbs_theory.mdp.FiniteMDP` and the expected reward ``r[x, a]``, with the terminal
states made absorbing. :func:`gymnasium_env` takes that reward as the expert's r* and
samples the other rewards as the paper's domains do
(:func:`~gbs_theory.domains._rewards.sample_rewards`: similar range and sparsity, prior
proportional to sparsity), so that the environment can be studied like any other domain.
As there, the support of a sampled reward is uniform over all state-action pairs, terminal
states included: a sampled reward may pay where r* cannot (an absorbing state), and then
has a strict optimal action there, where r* ties them all.
``get_domain("gymnasium:FrozenLake-v1")`` resolves to it.

Gymnasium is an optional dependency: ``pip install -e ".[gym]"``. Without it these
functions raise :class:`~gbs_theory.errors.OptionalDependencyError` (an ``ImportError``)
naming the extra.
"""

import functools
import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar, fail
from ..errors import OptionalDependencyError
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards

__all__ = ["gymnasium_env", "gymnasium_domain", "make_gymnasium", "GYMNASIUM_PREFIX"]

GYMNASIUM_PREFIX = "gymnasium:"
"""``get_domain(GYMNASIUM_PREFIX + env_id)`` is :func:`gymnasium_env` for ``env_id``."""


def _gymnasium(owner):
    try:
        import gymnasium
    except ImportError as exc:
        raise OptionalDependencyError(
            f"{owner} needs the optional package gymnasium, which is not installed: install the 'gym' extra "
            f"with pip install -e \".[gym]\" (from the repository) or pip install \"gbs-theory[gym]\".") from exc
    return gymnasium


def _check_registered(gymnasium, env_id, owner, name="env_id"):
    if not isinstance(env_id, str):
        fail(name, owner, "be a Gymnasium environment id (a string such as 'FrozenLake-v1')", repr(env_id))
    try:
        gymnasium.spec(env_id)
    except gymnasium.error.Error as exc:
        fail(name, owner, "name a registered Gymnasium environment with a finite model, such as 'FrozenLake-v1', "
             f"'FrozenLake8x8-v1', 'CliffWalking-v1' or 'Taxi-v4' ({exc})", repr(env_id))


def make_gymnasium(env_id, owner="make_gymnasium", **make_kwargs):
    """``gymnasium.make(env_id, **make_kwargs)``, with our errors for a missing package or a bad id.

    Raises
    ------
    OptionalDependencyError
        If gymnasium is not installed (the message names the ``gym`` extra).
    InvalidInputError
        If ``env_id`` is not registered, or Gymnasium refuses ``make_kwargs``.

    Examples
    --------
    >>> int(make_gymnasium("FrozenLake-v1").unwrapped.observation_space.n)
    16
    """
    gymnasium = _gymnasium(owner)
    _check_registered(gymnasium, env_id, owner)
    try:
        return gymnasium.make(env_id, **make_kwargs)
    except (gymnasium.error.Error, TypeError) as exc:
        fail("make_kwargs", owner, f"be keyword arguments gymnasium.make({env_id!r}, ...) accepts ({exc})",
             repr(make_kwargs))


def gymnasium_env(env_id, n_rewards=500, *, rng=None, gamma=0.95, gamma_star=0.9, sparsity_factor=2.0,
                  **make_kwargs):
    """The Gymnasium environment ``env_id`` as a domain, its own reward as r*.

    Parameters
    ----------
    env_id : str
        A registered environment with a finite model (``env.unwrapped.P``), e.g.
        ``"FrozenLake-v1"``, ``"CliffWalking-v1"``, ``"Taxi-v4"``.
    n_rewards : int, default 500
        Size of the reward sample, r* included.
    rng : seed or numpy.random.Generator, optional
        Draws the reward sample (the environment's model is not random).
    gamma : float, default 0.95
        Discount (Gymnasium's environments have none; 0.95 is the paper's).
    gamma_star : float, default 0.9
        Aggregated noise model of eq. (10) (docs/theory/claims.md, claim 12), exact.
    sparsity_factor : float, default 2.0
        See :func:`~gbs_theory.domains._rewards.sample_rewards`.
    **make_kwargs
        Passed to ``gymnasium.make``, e.g. ``map_name="8x8"``, ``is_slippery=False``.

    Returns
    -------
    Problem
        Named ``"gymnasium:<env_id>"``; ``true_reward`` is the expected reward
        ``r[x, a]`` of shape (X, A), 0 in the terminal states, which are absorbing (see
        :meth:`~gbs_theory.mdp.FiniteMDP.from_gymnasium`).

    Raises
    ------
    OptionalDependencyError
        If gymnasium is not installed.
    InvalidInputError
        If ``env_id`` is unknown or has no finite model, Gymnasium refuses ``make_kwargs``,
        or the environment's reward is zero everywhere (nothing to sample from).

    Examples
    --------
    >>> p = gymnasium_env("FrozenLake-v1", n_rewards=20, rng=0, map_name="4x4")
    >>> p.name, p.mdp.n_states, p.mdp.n_actions, p.mdp.is_deterministic
    ('gymnasium:FrozenLake-v1', 16, 4, False)
    """
    owner = "gymnasium_env"
    check_scalar(n_rewards, "n_rewards", owner, kind=numbers.Integral, low=1)
    env = make_gymnasium(env_id, owner, **make_kwargs)
    try:
        mdp, r_star, terminal = FiniteMDP.from_gymnasium(env, gamma)
    finally:
        env.close()
    if not r_star.any():
        fail("env_id", owner, "name an environment whose reward is not zero everywhere (r* is its reward)",
             repr(env_id))
    sample = sample_rewards(r_star, n_rewards, rng=as_generator(rng), sparsity_factor=sparsity_factor)
    noise = NoiseModel.aggregated(gamma_star, n_actions=mdp.n_actions)
    values = ", ".join(f"{v:.4g}" for v in np.unique(np.round(r_star[r_star != 0], 12)))
    options = ", ".join(f"{k}={v!r}" for k, v in make_kwargs.items())
    description = (f"Gymnasium {env_id}{f' ({options})' if options else ''}: {mdp.n_states} states, "
                   f"{mdp.n_actions} actions, {'deterministic' if mdp.is_deterministic else 'stochastic'} "
                   f"transitions read from env.unwrapped.P; terminal states {np.flatnonzero(terminal).tolist()} "
                   f"made absorbing; r* the expected reward r(x, a) ({np.count_nonzero(r_star)} non-zero entries, "
                   f"values {values}); {n_rewards} rewards of similar range and sparsity, prior proportional to "
                   f"sparsity; discount {gamma}.")
    return make_problem(GYMNASIUM_PREFIX + env_id, mdp, sample.rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"env_id": env_id, "make_kwargs": dict(make_kwargs), "n_rewards": n_rewards,
                                "gamma": gamma, "gamma_star": gamma_star, "sparsity_factor": sparsity_factor})


def gymnasium_domain(env_id):
    """The constructor of the domain ``"gymnasium:<env_id>"``: :func:`gymnasium_env` with ``env_id`` bound.

    Checks, before anything is built, that gymnasium is installed and ``env_id`` registered.

    Examples
    --------
    >>> make = gymnasium_domain("FrozenLake-v1")
    >>> make(rng=0, n_rewards=5).mdp.n_states
    16
    """
    _check_registered(_gymnasium("get_domain"), env_id, "get_domain", name="name")
    constructor = functools.partial(gymnasium_env, env_id)
    functools.update_wrapper(constructor, gymnasium_env)
    return constructor
