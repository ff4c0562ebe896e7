# Software of every rule (snakemake --sdm conda). The jcfpm package itself is imported from this
# repository (the Snakefile puts its folder on sys.path), so jobs on a cluster need only these.
channels:
  - conda-forge
dependencies:
  - python >=3.10
  - numpy >=1.24
  - numba >=0.58
  - scipy >=1.10
  - h5py >=3.8
  - pandas >=2.0
  - matplotlib >=3.7
  - pyyaml >=6
  - jsonschema >=4
  - meshio >=5
  - salib >=1.4
