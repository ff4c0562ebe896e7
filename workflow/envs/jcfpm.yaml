# Software of every rule (snakemake --sdm conda), at the versions the test suite passed with
# (workflow/envs/requirements.lock; both written by `python workflow/envs/lock.py`). The jcfpm
# package itself is imported from this repository (the Snakefile puts its folder on sys.path),
# so jobs on a cluster need only these.
channels:
  - conda-forge
dependencies:
  - python =3.11
  - h5py =3.16.0
  - jsonschema =4.26.0
  - matplotlib =3.11.2
  - meshio =5.3.5
  - numba =0.68.1
  - numpy =2.4.6
  - pandas =3.1.2
  - pyyaml =6.0.3
  - rich =15.0.0
  - salib =1.6.0
  - scipy =1.17.1
