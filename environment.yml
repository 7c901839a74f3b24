# Conda users: `conda env create -f environment.yml && conda activate actiondecomp`.
# Versions are the same as pyproject.toml (checked by tests/unit/test_environment_pins.py).
name: actiondecomp
channels:
  - conda-forge
  - bioconda
dependencies:
  - python=3.11
  - pip
  - snakemake==9.27.1
  - numpy==2.4.6
  - scipy==1.17.1
  - pandas==3.1.2
  - seaborn==0.13.2
  - matplotlib==3.11.2
  - statsmodels==0.15.0
  - ezc3d==1.7.2
  - numba==0.68.1
  - pytest==9.2.0
  - pytest-xdist==3.8.0
  - hypothesis==6.170.40
  - snakefmt==2.1.0
  - pip:
      - biomdp==0.11.2
      # statistical parametric mapping (actiondecomp.stats.spm), from PyPI
      - spm1d==0.4.55
      - -e .
      # cluster extra (pyproject.toml; Slurm runs, profiles/slurm), add if needed:
      #   snakemake-executor-plugin-slurm==2.8.0
      #   snakemake-executor-plugin-slurm-jobstep==0.6.1
