"""jcfpm.studies.resources: what a cluster job asks for (no SLURM needed)."""
import pytest

from jcfpm.studies import resources as R

BOX = dict(shape="box", box=[0.01, 0.01, 0.02])


@pytest.mark.parametrize("method, radius, fuzz, count", [
    # README "Packings", 50 x 100 mm cylinder, seed 1
    ("random", 0.25e-3, 0.0, 1_602_268), ("random", 0.5e-3, 0.0, 195_525), ("random", 0.75e-3, 0.0, 56_461),
    ("random", 1.0e-3, 0.0, 23_265), ("random", 1.25e-3, 0.0, 11_556), ("random", 1.25e-3, 0.2, 11_100),
    ("random", 1.25e-3, 0.4, 9_996), ("random", 1.25e-3, 0.6, 8_513),
    ("hexagonal", 0.25e-3, 0.0, 2_168_672), ("hexagonal", 0.5e-3, 0.0, 263_054), ("hexagonal", 1.25e-3, 0.0, 15_648),
    ("rsa", 0.5e-3, 0.0, 115_601),
])
def test_expected_spheres_cylinder(method, radius, fuzz, count):
    assert R.expected_spheres(method, radius, fuzz) == pytest.approx(count, rel=0.005)


@pytest.mark.parametrize("method, radius, fuzz, count", [
    # the quick profile's box (config/quick.yaml), seed 1
    ("random", 1.0e-3, 0.0, 150), ("random", 1.0e-3, 0.3, 135), ("random", 0.8e-3, 0.0, 330), ("hexagonal", 1.0e-3, 0.0, 196),
])
def test_expected_spheres_box(method, radius, fuzz, count):
    assert R.expected_spheres(method, radius, fuzz, **BOX) == pytest.approx(count, rel=0.05)


def test_run_steps():
    # dt = 0.8 * 1 mm * sqrt(2400 / 17e9) = 3.0059e-7 s (the quick runs' dt); 0.006 / (0.5 dt) = 39 922
    assert R.run_steps({"max_strain": 0.006}, 1.0e-3) == 39_922
    assert R.run_steps({"max_strain": 0.006}, 1.0e-3, fuzz=0.3) == pytest.approx(39_922 / 0.7, abs=1)
    assert R.run_steps({"max_steps": 1000}, 1.0e-3) == 1000


def test_request_grows_with_size_and_attempt():
    small = R.run_request(dict(packing=dict(method="random", radius=1.25e-3, fuzz=0.0), params={}))
    big = R.run_request(dict(packing=dict(method="random", radius=0.5e-3, fuzz=0.0), params={}))
    assert small["threads"] == 1 and big["threads"] == big["spheres"] // R.SPHERES_PER_THREAD == 9
    assert big["priority"] > small["priority"] > 0
    assert big["runtime"] > small["runtime"] >= R.RUNTIME_MIN
    assert isinstance(big["runtime"], int) and isinstance(big["mem_mb"], int) and big["mem_mb"] % 100 == 0
    retry = R.run_request(dict(packing=dict(method="random", radius=0.5e-3, fuzz=0.0), params={}), attempt=2)
    assert retry["runtime"] == 2 * big["runtime"] and retry["mem_mb"] > big["mem_mb"]
    one = R.run_request(dict(packing=dict(method="random", radius=0.5e-3, fuzz=0.0), params={}), threads=1)
    assert one["threads"] == 1 and one["runtime"] > big["runtime"]
    # 0.25 mm: 1.6 M spheres need several GB; the runtime bound follows N * steps * T_STEP / speedup(threads)
    huge = R.run_request(dict(packing=dict(method="random", radius=0.25e-3, fuzz=0.0), params={}))
    assert 4000 <= huge["mem_mb"] <= 8000
    wall = R.simulate_wall_s(huge["spheres"], huge["steps"], huge["threads"])
    assert huge["runtime"] == -(-R.MARGIN * wall // 60)


def test_pack_request_and_table():
    q = R.packing_request("random", 0.25e-3)
    assert q["runtime"] >= R.RUNTIME_MIN and q["mem_mb"] >= R.MEM_MIN and q["spheres"] > 1_500_000
    table = R.request_table()
    assert table.count("\n") == 11 and "| random | 0.5 mm |" in table


def test_confined_runs_ask_for_their_hydrostatic_phase():
    """20 P-wave transits of the 97.5 mm the centres span: (H - 2r) / (dt_safety r) per transit
    (dt = dt_safety r / c), 97.5 steps at 1.25 mm, so 1 950 steps on top of the axial phase."""
    from jcfpm.studies.resources import run_request

    pk = dict(method="random", radius=1.25e-3, fuzz=0.0)
    zero = run_request(dict(packing=pk, params=dict(scene="confined", confining_pressure=0.0)))
    conf = run_request(dict(packing=pk, params=dict(scene="confined", confining_pressure=2e6)))
    uni = run_request(dict(packing=pk, params={}))
    assert zero["steps"] == uni["steps"]  # p = 0 is the uniaxial test
    assert conf["steps"] - uni["steps"] == 1950


def test_runtime_capped_at_the_partition_limit_and_the_submissions_it_takes():
    run = dict(packing=dict(method="random", radius=0.25e-3, fuzz=0.0), params={})
    free = R.run_request(run, threads=2)
    assert free["runtime"] > 1440  # the 0.25 mm cylinder on two cores: more than a day's request uncapped
    for attempt in (1, 2, 3):
        assert R.run_request(run, attempt=attempt, threads=2, max_runtime=1440)["runtime"] == 1440
    small = R.run_request(dict(packing=dict(method="random", radius=1.25e-3, fuzz=0.0), params={}), max_runtime=1440)
    assert small["runtime"] == R.run_request(dict(packing=dict(method="random", radius=1.25e-3, fuzz=0.0), params={}))["runtime"]
    # each capped submission does max_runtime - CHECKPOINT_LOSS_MIN of work
    need = R.attempts_needed(free, 1440)
    assert need == -(-free["runtime"] // (1440 - R.CHECKPOINT_LOSS_MIN)) and need >= 2
    assert R.attempts_needed(free, None) == 1 and R.attempts_needed(small, 1440) == 1
    assert R.packing_request("random", 0.25e-3, max_runtime=5)["runtime"] == 5


def test_short_jobs_form_one_group_and_long_ones_none():
    short = R.run_request(dict(packing=dict(method="random", radius=1e-3, fuzz=0.0), params={}), BOX)
    long = R.run_request(dict(packing=dict(method="random", radius=0.5e-3, fuzz=0.0), params={}))
    assert short["runtime"] <= 10 < long["runtime"]
    assert R.job_group(short, 10) == "short_runs" and R.job_group(long, 10) is None
    assert R.job_group(short, 0) is None  # 0: no grouping


def test_cluster_settings_defaults_where_the_config_is_silent():
    assert R.cluster_settings({}) == R.CLUSTER_DEFAULTS
    assert R.cluster_settings({"cluster": {"max_runtime_min": 720}})["max_runtime_min"] == 720
    assert R.cluster_settings({"cluster": {"max_runtime_min": 720}})["group_short_min"] == R.CLUSTER_DEFAULTS["group_short_min"]


def test_numba_cache_folder_for_the_jobs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cluster = R.cluster_settings({})
    assert R.numba_cache_environment(cluster, False, {}) == {}  # a local run: the package's own cache
    assert R.numba_cache_environment(cluster, True, {}) == {"NUMBA_CACHE_DIR": str(tmp_path / ".snakemake/numba-cache")}
    mine = R.cluster_settings({"cluster": {"numba_cache_dir": "cache"}})
    assert R.numba_cache_environment(mine, False, {}) == {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    assert R.numba_cache_environment(mine, True, {"NUMBA_CACHE_DIR": "/scratch/x"}) == {}  # the user's wins


def test_threads_follow_the_size_and_the_speedup_model_the_two_thread_measurement():
    assert [R.simulate_threads(n) for n in (1, 39_999, 40_000, 195_389)] == [1, 1, 2, 9]
    assert R.speedup(1) == 1.0 and R.speedup(2) == pytest.approx(1.88)  # results/threads.json
    s = [R.speedup(t) for t in (1, 2, 4, 8, 16, 32, 128)]
    assert all(b > a for a, b in zip(s, s[1:])) and s[-1] < 1.0 / R.SERIAL  # Amdahl's bound
    # a capped request (profiles/slurm max-threads 16) asks for the time of the threads it gets
    run = dict(packing=dict(method="random", radius=0.25e-3, fuzz=0.0), params={})
    assert R.run_request(run, threads=16)["runtime"] < R.run_request(run, threads=2)["runtime"]
