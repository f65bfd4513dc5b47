# The software of every job: the incline package (this repository) and its dependencies,
# as pyproject.toml lists them. Used only with `snakemake --sw-deployment-method conda`;
# `make run` uses the virtual environment .venv instead.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
