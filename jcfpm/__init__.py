"""jcfpm: a numba-compiled Jointed Cohesive Frictional Particle Model (JCFPM) solver
for the uniaxial compression of plain-concrete cylinders, with packing generators
and a Snakemake parameter-study pipeline."""
__version__ = "0.1.0"
