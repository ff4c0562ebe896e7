"""The statistics of the inference: plain numpy and scipy, no files, no runs.

Sampling space
    Every free parameter is mapped to ``z`` in [0, 1]: ``z = (x - lo) / (hi - lo)`` on a linear scale,
    ``z = (ln x - ln lo) / (ln hi - ln lo)`` on a log scale (:class:`Box`).  The prior is uniform in
    ``z`` (so log-uniform for ``scale: log``) on the unit cube, density 1; every density below is in
    ``z`` (the Jacobian to the parameters is the same for every density and cancels in the weights).

Iterations (adaptive multiple importance sampling, Cornuet, Marin, Mira & Robert 2012, in the spirit of
GrainLearning's iterative Bayesian filter)
    0: ``N`` points of a scrambled Sobol sequence (scipy.stats.qmc.Sobol, seeded): the prior, ``q_0 = 1``.
    t >= 1: ``N`` draws from ``q_t``, a weighted Gaussian KDE (:class:`WeightedKDE`) of every sample of
    iterations ``0 .. t-1`` with their posterior weights, truncated to the cube (a draw outside is
    redrawn), so ``q_t(z) = kde_t(z) / P_t`` with ``P_t`` the KDE's mass inside the cube.

Weights (multiple importance sampling, the balance heuristic: Veach & Guibas 1995, Owen & Zhou 2000)
    over ALL samples ``k`` of all iterations::

        w_k ∝ prior(z_k) L(z_k) / q_mix(z_k),    q_mix = Σ_t (N_t / N_total) q_t,

    normalised to Σ w = 1; the effective sample size is ``ESS = 1 / Σ w_k²``.  ``q_0 = 1`` inside
    ``q_mix`` bounds every weight by ``L N_total / N_0``: a proposal that missed part of the posterior
    does not give one sample all the weight there.

Likelihood (independent Gaussians on the targets' relative errors)::

    ln L = Σ_i [ -e_i² / (2 σ_i²) - ln σ_i - ln(2π) / 2 ],   e_i = (y_i - T_i) / T_i   (the curve: e = misfit)
    σ_i² = s_i² / n_seeds + u_i²

``y_i`` the sample's seed mean, ``T_i`` the target, ``u_i`` the lab's stated relative uncertainty and
``s_i`` the seed-to-seed relative scatter measured on the runs: the root mean square, over the samples
so far, of each sample's relative sample std over its seeds (:func:`noise_model`).  A sample without an
output (a run that did not reach its peak or diverged) has ``L = 0``.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.special import logsumexp

#: pseudo-samples of the prior in the KDE's covariance: Σ = (ESS Σ_w + ν Σ_0) / (ESS + ν), Σ_0 = I / 12 the
#: covariance of the uniform prior on the cube (:class:`WeightedKDE`)
PRIOR_PSEUDO_SAMPLES = 1.0
#: draws of the KDE that estimate its mass inside the cube (standard error at most 0.5 / sqrt(M))
BOX_MASS_DRAWS = 200_000
#: a proposal whose mass inside the cube is below this is refused (its draws would all be redrawn)
MIN_BOX_MASS = 1e-3
QUANTILES = (0.05, 0.95)  # the 90 % credible interval


class Box:
    """The prior box: parameter names, ranges [their unit] and scales, and the map to the unit cube."""

    def __init__(self, free):
        self.names = list(free)
        self.scale = [free[k]["scale"] for k in self.names]
        lo = np.array([float(free[k]["range"][0]) for k in self.names])
        hi = np.array([float(free[k]["range"][1]) for k in self.names])
        self.log = np.array([s == "log" for s in self.scale])
        self.lo = np.where(self.log, np.log(np.where(self.log, lo, 1.0)), lo)
        self.hi = np.where(self.log, np.log(np.where(self.log, hi, 1.0)), hi)

    @property
    def dim(self):
        return len(self.names)

    def to_params(self, z):
        """(n, d) points of the cube -> (n, d) parameter values [their unit]."""
        s = self.lo + np.asarray(z, float) * (self.hi - self.lo)
        return np.where(self.log, np.exp(s), s)

    def to_cube(self, x):
        """(n, d) parameter values -> (n, d) points of the cube."""
        x = np.asarray(x, float)
        s = np.where(self.log, np.log(np.where(self.log, x, 1.0)), x)
        return (s - self.lo) / (self.hi - self.lo)


def inside(z):
    """Mask of the rows of ``z`` inside the closed unit cube."""
    z = np.atleast_2d(z)
    return np.all((z >= 0.0) & (z <= 1.0), axis=1)


def sobol(n, dim, seed):
    """``n`` points of a scrambled Sobol sequence in the unit cube (deterministic for ``seed``)."""
    from scipy.stats import qmc  # imported here: scipy.stats costs 0.4 s, which every Snakemake start paid

    rng = np.random.default_rng(seed)
    try:
        engine = qmc.Sobol(dim, scramble=True, rng=rng)
    except TypeError:  # scipy < 1.15 names it seed
        engine = qmc.Sobol(dim, scramble=True, seed=rng)
    with warnings.catch_warnings():  # n not a power of 2: the balance is lost at the end, fine for a prior
        warnings.filterwarnings("ignore", message=".*balance properties of Sobol.*")
        return engine.random(n)


class WeightedKDE:
    """A weighted Gaussian kernel density estimate in the cube: one Gaussian per sample ``z_k`` of weight
    ``w_k``, all with the covariance ``H = f² Σ``, ``f = ESS^(-1/(d+4))`` Scott's factor and

        Σ = (ESS Σ_w + ν Σ_0) / (ESS + ν),

    ``Σ_w`` the weighted sample covariance (unbiased, ``np.cov(aweights=w)``), ``Σ_0 = I / 12`` the
    covariance of the uniform prior on the cube and ``ν = prior_weight`` pseudo-samples of it.  With
    ``ν = 0`` it is the estimator of ``scipy.stats.gaussian_kde(points, weights=w)``
    (tests/studies/test_infer.py checks the densities agree); it is written out for the ``ν`` term and
    the truncation to the cube.  ``ν`` keeps ``H`` regular and wide while few samples carry the weight
    (gaussian_kde's covariance is singular when one sample carries it, and it raises; and a posterior
    seen through an ESS of 1 or 2 says nothing about its own width), and vanishes against ``Σ_w`` as
    the ESS grows.  ``box_mass``: its mass inside the cube (None: not yet estimated,
    :meth:`estimate_box_mass`)."""

    def __init__(self, points, weights, prior_weight=PRIOR_PSEUDO_SAMPLES, cov=None, box_mass=None):
        points, weights = np.atleast_2d(np.asarray(points, float)), np.asarray(weights, float)
        keep = weights > 0
        if not keep.any():
            raise ValueError("WeightedKDE: every weight is 0")
        self.points, self.weights = points[keep], weights[keep] / weights[keep].sum()
        d = self.points.shape[1]
        if cov is None:
            neff = 1.0 / float(np.sum(self.weights ** 2))
            if len(self.points) > 1 and neff > 1.0 + 1e-12:
                sigma = np.atleast_2d(np.cov(self.points.T, aweights=self.weights, ddof=1))
            else:
                sigma = np.zeros((d, d))
            nu = float(prior_weight)
            sigma = (neff * sigma + nu * np.eye(d) / 12.0) / (neff + nu)
            cov = neff ** (-2.0 / (d + 4)) * sigma
        self.cov = np.atleast_2d(np.asarray(cov, float))
        self.chol = np.linalg.cholesky(self.cov)
        self.box_mass = box_mass

    @property
    def dim(self):
        return self.points.shape[1]

    def logpdf(self, z):
        """ln of the (untruncated) KDE density at the rows of ``z``."""
        from scipy.linalg import solve_triangular

        z = np.atleast_2d(np.asarray(z, float))
        d = self.dim
        log_det = 2.0 * float(np.sum(np.log(np.diag(self.chol))))
        out = np.empty(len(z))
        for i0 in range(0, len(z), 256):  # blocks: (block, n_points, d) differences at most
            diff = z[i0:i0 + 256, None, :] - self.points[None, :, :]
            y = solve_triangular(self.chol, diff.reshape(-1, d).T, lower=True)
            maha = np.sum(y * y, axis=0).reshape(diff.shape[:2])
            out[i0:i0 + 256] = logsumexp(np.log(self.weights)[None, :] - 0.5 * maha, axis=1)
        return out - 0.5 * (d * math.log(2.0 * math.pi) + log_det)

    def sample(self, n, rng):
        """``n`` draws of the (untruncated) KDE."""
        idx = rng.choice(len(self.points), size=n, p=self.weights)
        return self.points[idx] + rng.standard_normal((n, self.dim)) @ self.chol.T

    def estimate_box_mass(self, rng, draws=BOX_MASS_DRAWS):
        """Its mass inside the cube, the fraction of ``draws`` draws inside (stored in ``box_mass``)."""
        self.box_mass = float(np.mean(inside(self.sample(draws, rng))))
        return self.box_mass

    def sample_in_box(self, n, rng):
        """``n`` draws of the KDE truncated to the cube (a draw outside is redrawn) and how many draws it took."""
        if self.box_mass is None or self.box_mass < MIN_BOX_MASS:
            raise ValueError(f"proposal: mass {self.box_mass} inside the prior box; at least {MIN_BOX_MASS:g} needed")
        out, tried = [], 0
        while sum(len(o) for o in out) < n:
            batch = self.sample(max(2 * n, int(math.ceil(1.2 * n / self.box_mass))), rng)
            tried += len(batch)
            out.append(batch[inside(batch)])
        return np.concatenate(out)[:n], tried

    def log_truncated_pdf(self, z):
        """ln q(z) of the KDE truncated to the cube: ``ln kde(z) - ln P`` inside, -inf outside."""
        z = np.atleast_2d(z)
        return np.where(inside(z), self.logpdf(z) - math.log(self.box_mass), -np.inf)

    def to_dict(self):
        return {"kind": "weighted_kde", "points": self.points.tolist(), "weights": self.weights.tolist(),
                "cov": self.cov.tolist(), "box_mass": self.box_mass}

    @classmethod
    def from_dict(cls, d):
        return cls(d["points"], d["weights"], cov=d["cov"], box_mass=d["box_mass"])


def proposal_log_pdf(proposal, z):
    """ln q_t(z) of a stored proposal (``{"kind": "prior"}``: the uniform cube; else :class:`WeightedKDE`'s)."""
    z = np.atleast_2d(z)
    if proposal["kind"] == "prior":
        return np.where(inside(z), 0.0, -np.inf)
    return WeightedKDE.from_dict(proposal).log_truncated_pdf(z)


def log_mixture(proposals, counts, z):
    """ln q_mix(z) = ln Σ_t (N_t / N_total) q_t(z) over the proposals of the iterations so far."""
    counts = np.asarray(counts, float)
    terms = [math.log(c / counts.sum()) + proposal_log_pdf(q, z) for q, c in zip(proposals, counts) if c > 0]
    return logsumexp(np.vstack(terms), axis=0)


def mis_weights(log_like, log_q_mix, log_prior=None):
    """Normalised multiple-importance-sampling weights ``w ∝ prior L / q_mix`` from their logarithms
    (``log_prior`` None: the uniform prior, 0 in the cube); every sample of ``log_like = -inf`` gets 0.
    ValueError when no sample has a likelihood above 0."""
    log_like = np.asarray(log_like, float)
    lw = log_like - np.asarray(log_q_mix, float) + (0.0 if log_prior is None else np.asarray(log_prior, float))
    lw = np.where(np.isfinite(lw), lw, -np.inf)
    if not np.isfinite(lw).any():
        raise ValueError("no sample has a likelihood above 0 (every sample lacks an output: no run reached its "
                         "peak, or every one diverged)")
    return np.exp(lw - logsumexp(lw))


def tempered_weights(log_like, log_q_mix, ess_target):
    """Weights for fitting a proposal: ``w ∝ L^β / q_mix`` with the largest ``β`` in (0, 1] whose ESS is at
    least ``ess_target`` (a count), found by bisection (β = 1, the posterior's own weights, when those
    already keep it).  Tempering keeps a proposal as wide as a third (say) of the samples rather than the
    two or three a sharp likelihood leaves, so that the next iteration explores along a ridge instead of
    piling onto its first-found part (GrainLearning adapts its σ to an ESS target for the same reason).
    The posterior itself always uses β = 1 (:func:`mis_weights`).  Returns ``(weights, beta)``."""
    log_like = np.asarray(log_like, float)
    w1 = mis_weights(log_like, log_q_mix)
    if ess(w1) >= ess_target:
        return w1, 1.0
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if ess(mis_weights(np.where(np.isfinite(log_like), mid * log_like, -np.inf), log_q_mix)) >= ess_target:
            lo = mid
        else:
            hi = mid
    beta = lo
    return mis_weights(np.where(np.isfinite(log_like), beta * log_like, -np.inf), log_q_mix), float(beta)


def ess(weights):
    """Effective sample size 1 / Σ w² of normalised weights."""
    w = np.asarray(weights, float)
    return float(1.0 / np.sum((w / w.sum()) ** 2))


def noise_model(mean, std, n_valid, targets, n_seeds):
    """The noise of every target: ``{name: {"seed_scatter" s_i, "uncertainty" u_i, "sigma" σ_i,
    "samples"}}`` with ``σ_i² = s_i² / n_seeds + u_i²``.

    ``mean``, ``std``, ``n_valid``: ``{name: array over samples}`` of the seed mean, the seed sample std
    and the number of seeds that gave the output; ``s_i`` is the root mean square of ``std / |mean|``
    (the curve's misfit is relative to the lab peak already: ``std``) over the samples with 2 or more
    seeds (``samples``).  With none (one seed, or no sample with two valid seeds) ``s_i`` is None (not
    measured) and ``σ_i = u_i``; ValueError when that leaves ``σ_i = 0``."""
    out = {}
    for name, t in targets.items():
        m, s, n = (np.asarray(a[name], float) for a in (mean, std, n_valid))
        rel = s if name == "curve" else s / np.abs(m)
        ok = (n >= 2) & np.isfinite(rel)
        scatter = float(np.sqrt(np.mean(rel[ok] ** 2))) if ok.any() else None
        u = float(t["uncertainty"])
        sigma = math.sqrt((scatter or 0.0) ** 2 / n_seeds + u ** 2)
        if not sigma > 0:
            raise ValueError(f"targets.{name}: σ = 0: the seed scatter could not be measured (no sample with 2 seeds "
                             "that gave the output) and its uncertainty is 0; give an uncertainty > 0")
        out[name] = {"seed_scatter": scatter, "uncertainty": u, "n_seeds": int(n_seeds), "sigma": sigma,
                     "samples": int(ok.sum())}
    return out


def relative_errors(mean, targets):
    """``{name: array}`` of ``e_i = (y_i - T_i) / T_i`` (the curve: its misfit, target 0)."""
    return {name: (np.asarray(mean[name], float) if name == "curve"
                   else (np.asarray(mean[name], float) - t["value"]) / t["value"]) for name, t in targets.items()}


def log_likelihood(mean, targets, noise):
    """ln L of every sample (module docstring); -inf where an output is missing."""
    errs = relative_errors(mean, targets)
    out = 0.0
    for name, e in errs.items():
        sig = noise[name]["sigma"]
        out = out - 0.5 * (e / sig) ** 2 - math.log(sig) - 0.5 * math.log(2 * math.pi)
    out = np.asarray(out, float)
    return np.where(np.isfinite(out), out, -np.inf)


def weighted_quantile(x, weights, q):
    """Quantiles ``q`` of ``x`` under ``weights``: the weighted empirical distribution with the mass of
    each point centred on it (plotting positions ``(C_k - w_k / 2) / Σ w``), linearly interpolated;
    with equal weights ``np.quantile(x, q, method="hazen")``."""
    x, w = np.asarray(x, float), np.asarray(weights, float)
    keep = w > 0
    x, w = x[keep], w[keep]
    order = np.argsort(x, kind="stable")
    x, w = x[order], w[order]
    pos = (np.cumsum(w) - 0.5 * w) / w.sum()
    return np.interp(q, pos, x)


def weighted_summary(x, weights, q=QUANTILES):
    """``{"mean", "std", "interval"}`` of ``x`` under normalised ``weights`` (samples of weight 0 or a
    missing value left out)."""
    x, w = np.asarray(x, float), np.asarray(weights, float)
    ok = np.isfinite(x) & (w > 0)
    if not ok.any():
        return {"mean": math.nan, "std": math.nan, "interval": [math.nan, math.nan]}
    x, w = x[ok], w[ok] / w[ok].sum()
    mean = float(np.sum(w * x))
    return {"mean": mean, "std": float(math.sqrt(max(np.sum(w * (x - mean) ** 2), 0.0))),
            "interval": [float(v) for v in weighted_quantile(x, w, list(q))]}


def fit_proposal(z, weights, rng, kernel_scale=1.0):
    """Iteration t's proposal: the weighted KDE of the samples so far (:class:`WeightedKDE`), its kernels'
    standard deviations times ``kernel_scale`` (covariance times its square; 1: the KDE itself), its mass
    inside the cube estimated from ``rng``."""
    kde = WeightedKDE(z, weights)
    if kernel_scale != 1.0:
        kde = WeightedKDE(kde.points, kde.weights, cov=kde.cov * float(kernel_scale) ** 2)
    kde.estimate_box_mass(rng)
    if kde.box_mass < MIN_BOX_MASS:
        raise ValueError(f"proposal: only {kde.box_mass:.2g} of the KDE lies inside the prior box")
    return kde


def iteration_rng(seed, iteration, stream):
    """The random stream ``stream`` (0: the draws, 1: the box mass) of iteration ``iteration``."""
    return np.random.default_rng([int(seed), int(iteration), int(stream)])


def propose(iteration, n, dim, seed, z_so_far=None, weights=None, kernel_scale=1.0):
    """Iteration ``iteration``'s ``n`` points of the cube and its proposal (a dict, :func:`proposal_log_pdf`):
    Sobol points of the prior at iteration 0, else draws of the weighted KDE of ``z_so_far`` with
    ``weights`` (kernels scaled by ``kernel_scale``, :func:`fit_proposal`), truncated to the cube.
    Deterministic for ``seed`` and the inputs.  Returns ``(z, proposal, info)``, ``info``: the draws it
    took and the KDE's mass inside the cube.  The proposal stores the covariance it drew with, so the
    weights (:func:`log_mixture`) take each iteration's own density whatever the settings of later ones."""
    if iteration == 0:
        return sobol(n, dim, [int(seed), 0]), {"kind": "prior"}, {"draws": n, "box_mass": 1.0}
    kde = fit_proposal(z_so_far, weights, iteration_rng(seed, iteration, 1), kernel_scale)
    z, tried = kde.sample_in_box(n, iteration_rng(seed, iteration, 0))
    return z, kde.to_dict(), {"draws": int(tried), "box_mass": kde.box_mass}


def weigh(targets, n_seeds, mean, std, n_valid, z, proposals, counts):
    """The posterior over the samples so far: ``{"weights", "log_likelihood", "log_q_mix", "noise", "ess"}``
    (``mean``, ``std``, ``n_valid``: :func:`noise_model`'s; ``z``: (n, d) cube points of the samples, in
    the order of the iterations of ``proposals`` and ``counts``)."""
    noise = noise_model(mean, std, n_valid, targets, n_seeds)
    log_like = log_likelihood(mean, targets, noise)
    log_q = log_mixture(proposals, counts, z)
    w = mis_weights(log_like, log_q)
    return {"weights": w, "log_likelihood": log_like, "log_q_mix": log_q, "noise": noise, "ess": ess(w)}
