"""The Bayesian calibration (jcfpm.studies.infer): its statistics on made-up outputs (an analytic posterior,
multiple-importance-sampling weights, the proposal, the noise model, credible intervals), the config's
checks, and the quick profile's `infer` target end to end (about 1.5-2 min on 2 cores: 48 runs of the
small box and a resumed half through `jcfpm infer`)."""
import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from jcfpm.io import InputError
from jcfpm.studies import infer
from jcfpm.studies.infer import smc

ROOT = Path(__file__).resolve().parents[2]
QUICK = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())
FULL = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _smc_loop(log_like_of, n, iterations, seed=1, dim=1):
    """The inference loop of jcfpm.studies.infer.steps on a made-up model: ``log_like_of(z)`` in place of runs
    (the weights are smc.mis_weights over the mixture of the iterations' proposals, as smc.weigh)."""
    zs, proposals, counts = [], [], []
    for t in range(iterations):
        if t == 0:
            z, prop, _ = smc.propose(0, n, dim, seed)
        else:
            z_all = np.concatenate(zs)
            w = smc.mis_weights(log_like_of(z_all), smc.log_mixture(proposals, counts, z_all))
            z, prop, _ = smc.propose(t, n, dim, seed, z_all, w)
        zs.append(z)
        proposals.append(prop)
        counts.append(n)
    z_all = np.concatenate(zs)
    return z_all, smc.mis_weights(log_like_of(z_all), smc.log_mixture(proposals, counts, z_all)), proposals, counts


def test_posterior_of_a_gaussian_likelihood_on_a_uniform_prior_is_the_truncated_normal():
    """Target 0.1 with a relative uncertainty of 1.5 (σ = 0.15 in the parameter) on a uniform prior on [0, 1]:
    the posterior is N(0.1, 0.15) truncated to [0, 1], mean 0.164, std 0.107 (the truncation at -0.67 σ moves
    them well away from 0.1 and 0.15).  Tolerance: 4 standard errors of a self-normalised importance estimate,
    std / sqrt(ESS) for the mean and std / sqrt(2 ESS) for the std (ESS of the run itself, about 300-500)."""
    target = {"x": {"value": 0.1, "uncertainty": 1.5}}

    def log_like(z):
        mean = {"x": z[:, 0]}
        noise = smc.noise_model(mean, {"x": np.full(len(z), np.nan)}, {"x": np.ones(len(z))}, target, 1)
        return smc.log_likelihood(mean, target, noise)

    z, w, _, _ = _smc_loop(log_like, n=200, iterations=3)
    truth = stats.truncnorm(-0.1 / 0.15, 0.9 / 0.15, loc=0.1, scale=0.15)
    e = smc.ess(w)
    assert 200 < e <= 600  # 600 samples: the later iterations drawn near the posterior keep most of them
    mean = float(np.sum(w * z[:, 0]))
    std = math.sqrt(float(np.sum(w * (z[:, 0] - mean) ** 2)))
    tol_mean, tol_std = 4 * truth.std() / math.sqrt(e), 4 * truth.std() / math.sqrt(2 * e)
    assert mean == pytest.approx(truth.mean(), abs=tol_mean)
    assert std == pytest.approx(truth.std(), abs=tol_std)
    # the test can tell: the likelihood alone as weight (no division by the proposals) is off by more than that
    naive = np.exp(log_like(z) - log_like(z).max())
    naive /= naive.sum()
    naive_std = math.sqrt(float(np.sum(naive * (z[:, 0] - np.sum(naive * z[:, 0])) ** 2)))
    assert abs(naive_std - truth.std()) > tol_std


def test_mis_weights_with_two_proposals_are_prior_times_likelihood_over_the_mixture():
    rng = np.random.default_rng(3)
    kde = smc.WeightedKDE([[0.2], [0.3]], [0.5, 0.5], prior_weight=0.0, cov=[[0.01]])
    kde.estimate_box_mass(rng)
    q1 = kde.to_dict()
    z0 = smc.sobol(64, 1, 1)
    z1, _ = kde.sample_in_box(192, rng)
    z = np.concatenate([z0, z1])
    counts = [64, 192]
    # q_1 by hand: two normals of std 0.1 at 0.2 and 0.3, over their mass inside [0, 1]
    mass = 0.5 * sum(stats.norm(m, 0.1).cdf(1) - stats.norm(m, 0.1).cdf(0) for m in (0.2, 0.3))
    assert kde.box_mass == pytest.approx(mass, abs=3e-3)  # 200 000 draws: standard error 0.001
    q1_hand = 0.5 * (stats.norm(0.2, 0.1).pdf(z[:, 0]) + stats.norm(0.3, 0.1).pdf(z[:, 0])) / kde.box_mass
    q_mix = 0.25 * 1.0 + 0.75 * q1_hand
    assert np.exp(smc.log_mixture([{"kind": "prior"}, q1], counts, z)) == pytest.approx(q_mix, rel=1e-9)
    like = np.exp(-0.5 * ((z[:, 0] - 0.4) / 0.2) ** 2)
    w = smc.mis_weights(np.log(like), np.log(q_mix))
    assert w == pytest.approx(like / q_mix / np.sum(like / q_mix), rel=1e-9) and w.sum() == pytest.approx(1.0)
    # a sample without an output (log L = -inf) gets no weight; none at all is refused
    assert smc.mis_weights(np.r_[-np.inf, 0.0], np.r_[0.0, 0.0])[0] == 0.0
    with pytest.raises(ValueError, match="likelihood above 0"):
        smc.mis_weights(np.r_[-np.inf, -np.inf], np.r_[0.0, 0.0])
    # flat likelihood: the weighted samples are the prior again (mean 1/2, second moment 1/3), though three
    # quarters of them were drawn near 0.25
    flat = smc.mis_weights(np.zeros(len(z)), np.log(q_mix))
    assert np.sum(flat * z[:, 0]) == pytest.approx(0.5, abs=0.04)
    assert np.sum(flat * z[:, 0] ** 2) == pytest.approx(1 / 3, abs=0.04)
    assert np.mean(z[:, 0]) < 0.36  # unweighted they are not


def test_the_kde_is_scipys_weighted_gaussian_kde_without_the_prior_term():
    rng = np.random.default_rng(5)
    pts, w = rng.random((40, 3)), rng.random(40)
    z = rng.random((25, 3))
    ours = smc.WeightedKDE(pts, w, prior_weight=0.0).logpdf(z)
    theirs = stats.gaussian_kde(pts.T, weights=w).logpdf(z.T)
    assert ours == pytest.approx(theirs, rel=1e-9, abs=1e-9)
    # one sample with all the weight: scipy's covariance is singular, ours is the prior's, scaled
    one = smc.WeightedKDE(pts, np.r_[1.0, np.zeros(39)])
    assert np.allclose(one.cov, np.eye(3) / 12.0 / 2.0)  # (1 * 0 + 1 * I/12) / (1 + 1), Scott's factor 1


def test_proposals_stay_in_the_box_and_are_deterministic_for_a_seed():
    z_prev = np.column_stack([np.linspace(0.0, 0.05, 30), np.linspace(0.95, 1.0, 30)])  # a corner of the box
    w = np.linspace(1.0, 2.0, 30)
    w /= w.sum()
    a, qa, ia = smc.propose(1, 500, 2, 7, z_prev, w)
    b, qb, ib = smc.propose(1, 500, 2, 7, z_prev, w)
    c, _, _ = smc.propose(1, 500, 2, 8, z_prev, w)
    assert a.shape == (500, 2) and smc.inside(a).all()
    assert np.array_equal(a, b) and qa == qb and ia == ib
    assert not np.array_equal(a, c)
    assert ia["draws"] > 500 and 0.1 < ia["box_mass"] < 0.6  # draws outside the box were redrawn
    assert smc.proposal_log_pdf(qa, [[1.5, 0.5]])[0] == -np.inf
    # iteration 0: scrambled Sobol points of the cube, the same for the same seed
    s1, q0, _ = smc.propose(0, 24, 4, 1)
    assert np.array_equal(s1, smc.propose(0, 24, 4, 1)[0]) and q0 == {"kind": "prior"} and smc.inside(s1).all()
    assert not np.array_equal(s1, smc.propose(0, 24, 4, 2)[0])


def test_box_maps_log_and_linear_scales_to_the_unit_cube():
    box = smc.Box({"cohesion": {"range": [1e6, 1e8], "scale": "log"}, "gamma": {"range": [1.2, 1.6], "scale": "linear"}})
    x = box.to_params([[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]])
    assert x[:, 0] == pytest.approx([1e6, 1e7, 1e8]) and x[:, 1] == pytest.approx([1.2, 1.4, 1.6])
    assert box.to_cube(x) == pytest.approx(np.array([[0, 0], [0.5, 0.5], [1, 1]]), abs=1e-12)


def test_noise_model_takes_the_seed_scatter_measured_on_the_runs():
    targets = {"ucs": {"value": 20.0, "uncertainty": 0.02}, "curve": {"value": 0.0, "uncertainty": 0.0}}
    mean = {"ucs": np.array([10.0, 20.0, 40.0, 30.0]), "curve": np.array([0.1, 0.2, 0.3, 0.4])}
    std = {"ucs": np.array([1.0, 1.0, 4.0, np.nan]), "curve": np.array([0.01, 0.03, np.nan, 0.02])}
    n = {"ucs": np.array([3, 3, 3, 1]), "curve": np.array([3, 3, 1, 3])}
    nm = smc.noise_model(mean, std, n, targets, 3)
    s_ucs = math.sqrt((0.1 ** 2 + 0.05 ** 2 + 0.1 ** 2) / 3)  # relative std of each sample with 2+ seeds
    assert nm["ucs"]["seed_scatter"] == pytest.approx(s_ucs) and nm["ucs"]["samples"] == 3
    assert nm["ucs"]["sigma"] == pytest.approx(math.sqrt(s_ucs ** 2 / 3 + 0.02 ** 2))
    s_curve = math.sqrt((0.01 ** 2 + 0.03 ** 2 + 0.02 ** 2) / 3)  # the misfit is relative already
    assert nm["curve"]["sigma"] == pytest.approx(s_curve / math.sqrt(3))
    # one seed: no scatter measured; the stated uncertainty alone, and none is refused
    one = smc.noise_model(mean, std, {k: np.ones(4) for k in n}, {"ucs": targets["ucs"]}, 1)
    assert one["ucs"]["seed_scatter"] is None and one["ucs"]["sigma"] == pytest.approx(0.02)
    with pytest.raises(ValueError, match="uncertainty > 0"):
        smc.noise_model(mean, std, {k: np.ones(4) for k in n}, {"curve": targets["curve"]}, 1)
    # the likelihood: Gaussian in the relative error, -inf for a missing output
    ll = smc.log_likelihood({"ucs": np.array([20.0, 22.0, np.nan])}, {"ucs": targets["ucs"]}, nm)
    sig = nm["ucs"]["sigma"]
    assert ll[0] - ll[1] == pytest.approx(0.5 * (0.1 / sig) ** 2) and ll[2] == -np.inf


def test_credible_intervals_are_weighted_quantiles():
    x = np.arange(100.0)
    assert smc.weighted_quantile(x, np.ones(100), [0.05, 0.95]) == pytest.approx(
        np.quantile(x, [0.05, 0.95], method="hazen"))
    # uniform points weighted by a Beta(2, 5) density: the Beta's 90 % interval
    u = smc.sobol(4096, 1, 3)[:, 0]
    w = stats.beta(2, 5).pdf(u)
    summ = smc.weighted_summary(u, w / w.sum())
    assert summ["interval"] == pytest.approx(stats.beta(2, 5).ppf([0.05, 0.95]), abs=0.005)
    assert summ["mean"] == pytest.approx(2 / 7, abs=0.003)
    # a missing output (NaN) or a weight of 0 is left out
    assert smc.weighted_summary([1.0, 2.0, np.nan, 7.0], [0.5, 0.5, 0.3, 0.0]) == smc.weighted_summary([1.0, 2.0], [0.5, 0.5])


def test_the_summary_reports_map_intervals_and_errors_from_the_weights():
    s = {"free": {"cohesion": {"range": [1e6, 1e7], "scale": "log", "unit": "Pa"}},
         "targets": {"ucs": {"value": 10.0, "uncertainty": 0.1, "unit": "Pa"}}, "seeds": 2,
         "packing": {}, "samples_per_iteration": 4, "iterations": 1, "sampler_seed": 1, "tests": {}, "confining_pressures": None}
    import pandas as pd

    df = pd.DataFrame({"iteration": [0] * 4, "sample": range(4), "cohesion": [1e6, 2e6, 4e6, 8e6],
                       "ucs": [8.0, 10.5, 12.0, np.nan], "runs": [2] * 4, "wall_time_s": [1.0] * 4})
    ll = np.array([-2.0, -0.1, -1.5, -np.inf])
    w = np.exp(ll - ll[np.isfinite(ll)].max())
    w /= w.sum()
    post = {"weights": w, "log_likelihood": ll, "ess": smc.ess(w),
            "noise": {"ucs": {"seed_scatter": 0.05, "uncertainty": 0.1, "sigma": 0.1, "samples": 3, "n_seeds": 2}}}
    out = infer.summarise(s, df, [{"kind": "prior"}], [4], post)
    assert out["map"]["sample"] == 1 and out["parameters"]["cohesion"]["map"] == 2e6
    assert out["targets"]["ucs"]["error_map"] == pytest.approx(0.05)
    assert out["targets"]["ucs"]["interval_90"] == pytest.approx(smc.weighted_quantile(df.ucs[:3], w[:3], [0.05, 0.95]))
    assert out["parameters"]["cohesion"]["interval_90"][0] >= 1e6 and out["samples_with_outputs"] == 3
    assert out["noise_model"]["targets"]["ucs"]["seed_scatter"] == 0.05 and out["runs"] == 8
    # the reach of the samples, whatever their weight: 8-12 around the target 10, the closest at +5 %
    t = out["targets"]["ucs"]
    assert (t["samples_min"], t["samples_max"], t["within_samples"]) == (8.0, 12.0, True)
    assert t["closest_error"] == pytest.approx(0.05)
    df2 = df.assign(ucs=[8.0, 8.5, 9.0, np.nan])  # every sample below the target: outside, closest -10 %
    t2 = infer.summarise(s, df2, [{"kind": "prior"}], [4], post)["targets"]["ucs"]
    assert not t2["within_samples"] and t2["closest_error"] == pytest.approx(-0.1)
    from jcfpm.studies.infer.report import report_text
    prior = {"kind": "prior", "draws": 4, "box_mass": 1.0}
    assert "(target outside)" in report_text(infer.summarise(s, df2, [prior], [4], post))
    assert out["diverged"]["runs"] == 0
    assert "Warning" not in report_text(infer.summarise(s, df, [prior], [4], post))
    # a diverged run is a numerical failure: counted, and the report warns
    df3 = df.assign(diverged_runs=[0, 0, 0, 2])
    out3 = infer.summarise(s, df3, [prior], [4], post)
    assert out3["diverged"]["runs"] == 2 and out3["diverged"]["samples"] == 1
    assert "Warning: 2 runs of 1 samples diverged" in report_text(out3)


def _quick(**over):
    cfg = copy.deepcopy(QUICK)
    for dotted, v in over.items():
        node = cfg["infer"]
        *parents, key = dotted.split("__")
        for p in parents:
            node = node.setdefault(p, {})
        if v is None:
            node.pop(key, None)
        else:
            node[key] = v
    return cfg


@pytest.mark.parametrize("over, message", [
    ({"free__cohesoin": {"range": [1e6, 2e6], "scale": "log"}}, r"infer.free.cohesoin: cannot be free \(did you mean 'cohesion'"),
    ({"free__cohesion__scale": None}, r"infer.free.cohesion.scale = None: required, one of log"),
    ({"free__young__range": [2e10, 1e10]}, r"infer.free.young.range = \[2e\+10, 1e\+10\] \[Pa\]: the lower bound"),
    ({"free__friction_deg": {"range": [0.0, 40.0], "scale": "log"}}, r"scale log needs a range above 0"),
    ({"free__gamma__range": [0.5, 1.5]}, r"infer.free.gamma.range = \[0.5, 1.5\]: gamma"),
    ({"targets__ucs__uncertainty": None}, r"infer.targets.ucs.uncertainty = None: required"),
    ({"targets__ucs__uncertainty": 1.5}, r"from 0 to 1"),
    ({"targets__young_modolus": {"value": 1e9, "uncertainty": 0.1}}, r"infer.targets.young_modolus: unknown target \(did you mean 'young_modulus'"),
    ({"targets__ucs__value": -5}, r"infer.targets.ucs.value = -5: required, a number > 0 \[Pa\]"),
    ({"targets__k": {"value": 4.0, "uncertainty": 0.1}}, r"infer.confining_pressures = None: the target k needs"),
    ({"confining_pressures": [1e6, 2e6]}, r"only with the target k"),
    ({"targets__f_sp": {"value": 1e6, "uncertainty": 0.1}}, r"needs a cylinder specimen"),
    ({"targets__curve": {"file": "no/such.csv", "uncertainty": 0.05}}, r"no/such.csv"),
    ({"samples_per_iteration": 1}, r"infer.samples_per_iteration = 1: must be an integer from 2 to 10000"),
    ({"iterations": 0}, r"infer.iterations = 0: must be an integer from 1 to 100"),
    ({"seeds": 1, "targets__ucs__uncertainty": 0.0}, r"needs at least 2 seeds"),
    ({"samples": 5}, r"infer.samples: unknown key; allowed: enabled, packing"),
    ({"packing__radius": -1.0}, r"infer.packing"),
    ({"temper_ess": 1.5}, r"infer.temper_ess = 1.5: must be a number in \(0, 1\]"),
    ({"temper_ess": 0}, r"infer.temper_ess = 0: must be a number in \(0, 1\]"),
    ({"kernel_scale": 0}, r"infer.kernel_scale = 0: must be a number in \(0, 1\]"),
    ({"kernel_scale": 2.0}, r"infer.kernel_scale = 2.0: must be a number in \(0, 1\]"),
])
def test_bad_infer_sections_are_refused_with_the_key_named(over, message):
    with pytest.raises(InputError, match=message):
        infer.config.settings(_quick(**over))


def test_the_schema_checks_the_infer_section_too():
    validate = pytest.importorskip("snakemake.utils").validate
    schema = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")
    validate(copy.deepcopy(QUICK), schema)
    validate(copy.deepcopy(FULL), schema)
    for bad in ({"free__cohesion__scale": None}, {"targets__ucs__uncertainty": None}, {"iterations": 0},
                {"free__cohesion__scale": "ln"}):
        with pytest.raises(Exception, match="validating config"):
            validate(_quick(**bad), schema)


def test_the_shipped_configs_infer_sections():
    q, f = infer.settings(QUICK), infer.settings(FULL)
    assert len(q["free"]) >= 4 and q["iterations"] == 2 and 8 <= q["samples_per_iteration"] <= 12 and q["seeds"] <= 2
    assert q["specimen"]["shape"] == "box" and q["tests"] == {"uniaxial": {"scene": "uniaxial"}}
    assert set(f["free"]) == {"cohesion", "tensile_strength", "young"}  # gamma 1.45, the thesis'
    # one lab test, no stated uncertainty: the noise is the packings' measured scatter (3 seeds)
    assert f["targets"]["ucs"] == {"value": 13.7206e6, "uncertainty": 0.0, "unit": "Pa"}
    assert f["targets"]["strain_at_peak"]["uncertainty"] == 0.0 and "young_modulus" not in f["targets"]
    assert f["packing"]["radius"] == 1.25e-3 and f["seeds"] == 3
    # the tests follow from the targets; the confined scene once per pressure
    t = infer.tests_of({"ucs": 0, "uts": 0, "k": 0}, [4e6, 0.0])
    assert list(t) == ["uniaxial", "tension", "confined~0", "confined~4e+06"]
    assert t["confined~4e+06"] == {"scene": "confined", "confining_pressure": 4e6}
    # a cluster request: an upper bound over the box (the most steps: the largest E)
    req = infer.request_run(FULL, "uniaxial")
    assert req["params"]["young"] == 40e9 and req["packing"]["radius"] == 1.25e-3
    assert infer.run_requests(FULL) == [] and not infer.in_all(FULL)


def test_run_parameters_come_from_the_samples_file(tmp_path):
    s = infer.settings(QUICK)
    infer.propose_iteration(s, tmp_path, 0)
    smp = infer.read_samples(tmp_path / "iter~0" / "samples.csv")
    assert len(smp) == s["samples_per_iteration"] and set(s["free"]) <= set(smp.columns)
    p = infer.run_parameters(s, tmp_path / "iter~0" / "samples.csv", 3, "uniaxial")
    assert p["cohesion"] == smp.cohesion[3] and p["threads"] == 1 and p["max_strain"] == 0.01
    assert all(lo <= smp[k].min() and smp[k].max() <= hi for k, (lo, hi) in
               ((k, v["range"]) for k, v in s["free"].items()))
    assert json.loads((tmp_path / "iter~0" / "proposal.json").read_text())["kind"] == "prior"
    with pytest.raises(KeyError, match="sample 99"):
        infer.run_parameters(s, tmp_path / "iter~0" / "samples.csv", 99, "uniaxial")


def test_jcfpm_infer_refuses_a_missing_or_sectionless_config_before_any_work(tmp_path, capsys):
    from jcfpm import cli

    assert cli.main(["infer", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "none.yaml: config file not found" in capsys.readouterr().err
    (tmp_path / "c.yaml").write_text("params: {gamma: 1.4}\n")
    assert cli.main(["infer", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "no infer section" in capsys.readouterr().err
    bad = _quick(free__gamma__scale="ln")
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(bad))
    assert cli.main(["infer", str(tmp_path / "b.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "infer.free.gamma.scale = 'ln'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# ----------------------------------------------------------------------------- the quick profile end to end
@pytest.fixture(scope="module")
def quick_infer(tmp_path_factory):
    pytest.importorskip("snakemake")
    from conftest import copy_workflow, run_snakemake

    wd = copy_workflow(tmp_path_factory.mktemp("infer"))
    # 6 samples per iteration instead of the profile's 12 (the suite's time): the copy's quick.yaml, which
    # both the workflow and `jcfpm infer` below read
    quick = wd / "config" / "quick.yaml"
    text = quick.read_text()
    assert "  samples_per_iteration: 12 " in text
    quick.write_text(text.replace("  samples_per_iteration: 12 ", "  samples_per_iteration: 6 ", 1))
    r = run_snakemake(wd, "infer")
    assert r.returncode == 0, r.stderr[-4000:]
    return wd


def test_quick_infer_target_writes_the_posterior(quick_infer):
    """`snakemake -j2 infer` on the quick profile (6 samples per iteration): 2 iterations x 6 samples x 2 seeds,
    24 runs."""
    from jcfpm.reporting.tables import read_table

    res = quick_infer / "results" / "inference"
    s = json.loads((res / "summary.json").read_text())
    assert s["samples"] == 12 and s["runs"] == 24 and s["samples_with_outputs"] >= 6
    assert 1.0 <= s["ess"] <= 12.0
    for name, p in s["parameters"].items():
        lo, hi = p["range"]
        assert lo <= p["interval_90"][0] <= p["map"] <= hi or lo <= p["map"] <= p["interval_90"][1] <= hi, name
        assert lo <= p["mean"] <= hi
    for name in ("ucs", "young_modulus"):
        t = s["targets"][name]
        assert t["seed_scatter"] > 0 and t["sigma"] >= t["uncertainty"] == 0.03
        assert math.isfinite(t["error_map"]) and t["interval_90"][0] <= t["interval_90"][1]
    assert s["iterations"][0]["proposal"].startswith("prior") and s["iterations"][1]["draws"] >= 6
    post = read_table(res / "posterior.csv")
    assert len(post) == 12 and post.weight.sum() == pytest.approx(1.0, abs=1e-9)
    assert post.attrs["units"]["cohesion"] == "Pa" and post.attrs["units"]["ucs_std"] == "Pa"
    assert {"iteration", "sample", "weight", "ucs", "ucs_std", "young_modulus_std"} <= set(post.columns)
    for f in ("corner", "outputs"):
        assert (res / f"{f}.png").stat().st_size > 5000 and (res / f"{f}.pdf").exists()
    assert "effective sample size" in (res / "report.md").read_text()
    pin = s["pinning"]  # each target alone, and all of them: the joint posterior's ESS again
    assert set(pin) == {"ucs", "young_modulus", "all"} and pin["all"]["ess"] == pytest.approx(s["ess"])
    assert all(0.0 <= pin[k][p] <= 1.2 for k in pin for p in s["parameters"])
    assert "pin which parameters" in (res / "report.md").read_text()
    # a finished inference is not re-run
    from conftest import run_snakemake

    r = run_snakemake(quick_infer, "infer", "-n")
    assert "Nothing to be done" in r.stdout + r.stderr


def test_jcfpm_infer_resumes_the_workflows_first_iteration_and_proposes_the_same_second(quick_infer, tmp_path):
    """`jcfpm infer` in one process, given the workflow's iteration 0 (samples and runs): it keeps them, proposes
    iteration 1 as the workflow did (deterministic for the sampler seed and the outputs), runs its 12 runs and
    reports the same posterior."""
    import shutil
    import subprocess
    import sys

    res = quick_infer / "results" / "inference"
    out = tmp_path / "inference"
    shutil.copytree(res / "iter~0", out / "iter~0")
    r = subprocess.run([sys.executable, "-m", "jcfpm", "infer", "config/quick.yaml", "--out", str(out)],
                       cwd=quick_infer, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    assert "24 runs (12 computed now)" in r.stdout
    assert (out / "iter~1" / "samples.csv").read_text() == (res / "iter~1" / "samples.csv").read_text()
    mine, theirs = (json.loads((d / "summary.json").read_text()) for d in (out, res))
    assert mine["ess"] == pytest.approx(theirs["ess"], rel=1e-9) and mine["map"] == theirs["map"]


def test_pinning_finds_the_parameter_a_target_depends_on():
    """A target that depends on the first parameter only pins it and leaves the second at its prior."""
    import pandas as pd

    from jcfpm.studies.infer import smc
    from jcfpm.studies.infer.report import pinning

    z = smc.sobol(512, 2, [3, 0])
    y = 1.0 + 0.5 * z[:, 0]  # the output: target 1.25 met at z0 = 0.5
    df = pd.DataFrame({"z_cohesion": z[:, 0], "z_young": z[:, 1], "ucs": y, "ucs_std": 0.0 * y, "ucs_seeds": 2.0})
    s = {"free": {"cohesion": {}, "young": {}}, "seeds": 2,
         "targets": {"ucs": {"value": 1.25, "uncertainty": 0.02}}}
    pin = pinning(s, df, [{"kind": "prior"}], [len(df)])
    assert set(pin) == {"ucs"}
    # sigma 0.02 of 1.25 in y = 0.05 in z0: a 90 % interval of 2 x 1.645 x 0.05 = 0.16 of the cube, 0.18 of 0.9
    assert pin["ucs"]["cohesion"] == pytest.approx(2 * 1.645 * 0.05 / 0.9, rel=0.15)
    assert pin["ucs"]["young"] == pytest.approx(1.0, abs=0.05)
    assert pin["ucs"]["ess"] > 50


def test_tempered_weights_keep_the_asked_ess_and_leave_a_broad_posterior_alone():
    from jcfpm.studies.infer import smc

    z = smc.sobol(256, 2, [5, 0])
    log_q = np.zeros(len(z))  # the prior's samples
    sharp = -0.5 * ((z[:, 0] - 0.5) / 0.01) ** 2  # a likelihood far narrower than the sample spacing
    w1 = smc.mis_weights(sharp, log_q)
    assert smc.ess(w1) < 10
    w, beta = smc.tempered_weights(sharp, log_q, 0.3 * len(z))
    assert 0.0 < beta < 1.0 and smc.ess(w) == pytest.approx(0.3 * len(z), rel=0.02)
    assert np.argmax(w) == np.argmax(w1)  # the same order: a flattened posterior, not another one
    broad = -0.5 * ((z[:, 0] - 0.5) / 2.0) ** 2
    w, beta = smc.tempered_weights(broad, log_q, 0.3 * len(z))
    assert beta == 1.0 and np.array_equal(w, smc.mis_weights(broad, log_q))
    # a sample without an output keeps weight 0 at any beta
    missing = np.where(np.arange(len(z)) == 3, -np.inf, sharp)
    w, _ = smc.tempered_weights(missing, log_q, 0.3 * len(z))
    assert w[3] == 0.0


def test_every_key_a_proposal_reads_reaches_the_workflows_proposal_step():
    """The workflow hands infer_propose only the keys of STEP_KEYS: a key that propose_iteration reads but
    the step does not get would be silently off there (and a change of it would not rerun the step)."""
    from jcfpm.studies.infer import workflow as wf
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["infer"]["temper_ess"] = 0.3
    later = wf.propose_settings(cfg)(type("W", (), {"iteration": "2"})())
    assert later["temper_ess"] == 0.3
    first = wf.propose_settings(cfg)(type("W", (), {"iteration": "0"})())
    assert "temper_ess" not in first  # iteration 0 is the prior's Sobol points: tempering does not enter
    del cfg["infer"]["temper_ess"]  # off: the step's settings are those of before tempering existed (nothing reruns)
    assert "temper_ess" not in wf.propose_settings(cfg)(type("W", (), {"iteration": "2"})())
    cfg["infer"]["kernel_scale"] = 0.25
    assert wf.propose_settings(cfg)(type("W", (), {"iteration": "2"})())["kernel_scale"] == 0.25
    cfg["infer"]["kernel_scale"] = 1.0  # the default: not a key either
    assert "kernel_scale" not in wf.propose_settings(cfg)(type("W", (), {"iteration": "2"})())


def test_kernel_scale_narrows_the_proposal_and_its_stored_density_is_the_one_drawn_from():
    rng = np.random.default_rng(3)
    z = rng.random((40, 2))
    w = np.exp(-((z[:, 0] - 0.4) ** 2 + (z[:, 1] - 0.6) ** 2) / 0.02)
    full = smc.fit_proposal(z, w, smc.iteration_rng(1, 1, 1))
    narrow = smc.fit_proposal(z, w, smc.iteration_rng(1, 1, 1), kernel_scale=0.5)
    assert np.allclose(narrow.cov, 0.25 * full.cov)
    zs, prop, info = smc.propose(1, 400, 2, 1, z, w, kernel_scale=0.5)
    assert np.allclose(prop["cov"], narrow.cov)  # the density the weights will use is the one drawn from
    # draws stay nearer their kernels' centres: the mean distance to the nearest weighted point shrinks
    def spread(sample):
        d = np.sqrt(((sample[:, None, :] - z[None, w > 1e-3 * w.max(), :]) ** 2).sum(-1)).min(1)
        return d.mean()
    zf, _, _ = smc.propose(1, 400, 2, 1, z, w)
    assert spread(zs) < 0.75 * spread(zf)
    assert np.all((zs >= 0) & (zs <= 1))


def test_a_diverged_run_gives_no_output_and_is_counted(monkeypatch):
    import importlib
    outputs = importlib.import_module("jcfpm.studies.infer.outputs")  # the module (the package exports a function of that name)
    s = {"targets": {"ucs": {"value": 1.0, "uncertainty": 0.1}, "uts": {"value": 1.0, "uncertainty": 0.1}},
         "tests": {"uniaxial": {}, "tension": {}}, "seeds": 2}
    status = {("uniaxial", 1): "ok", ("tension", 1): "ok", ("uniaxial", 2): "ok",
              ("tension", 2): "diverged at step 40: kinetic energy 0.1 J exceeds the work put in"}
    monkeypatch.setattr(outputs, "run_path", lambda root, t, k, test, seed: (test, seed))
    monkeypatch.setattr(outputs, "read_file_attrs", lambda f: {"status": status[f], "peak_stress": 2.0,
                                                               "wall_time_s": 1.0})
    row = outputs.sample_outputs(s, None, 0, 0)
    assert row["diverged_runs"] == 1 and row["ucs"] == 2.0 and row["ucs_seeds"] == 2
    assert math.isnan(row["uts"]) and row["uts_seeds"] == 1
