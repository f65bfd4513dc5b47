# Configuration of the study. Validated at start against workflow/schemas/config.schema.yaml
# (which documents every key, with units); missing keys of a scale get the schema's defaults.
#
# Choose a scale:            snakemake --cores 2 --config scale=small
# Override any parameter:    snakemake --cores 2 --config scale=small n_grains=400 mu=0.3 \
#                                      'alphas=[0,10,20]' 'thetas=[0,-60,60]'
# A top-level parameter (n_grains, mu, alphas, ...) overrides the chosen scale's value; the
# mappings (alpha_c, prepare_options, fit_options, resources) are merged key by key.
#
# Resources (mem_mb, runtime in minutes) of every rule are derived from its cost model,
# fitted to the benchmarks (workflow/resources.yaml, docs/cluster.md), at the chosen scale;
# a scale's `resources: {prepare: {runtime: 120}}` or --set-resources prepare:runtime=120
# overrides them.

scale: smoke

scales:
  # The whole pipeline, figures and report included, in a few minutes on 2 cores.
  smoke:
    preps: [GG, RL, AV]
    alphas: [0, 15]
    seeds: [0]
    n_grains: 200
    aspect: 0.25
    max_time: 150
    n_loads: 4
    thetas: [0, -60]
    coarse_graining_w: 3.0
    fit_options: {n_boot: 30}
    modes: {method: full}
    alpha_c:
      preps: [GG, RL, AV]
      alphas: [14, 20, 26]
      seeds: [0, 1]
      n_grains: 100
      aspect: 0.25
      max_time: 150

  # About an hour on 2 cores: enough layers and loads for visibly converged averages.
  small:
    preps: [GG, RL, AV]
    alphas: [0, 5, 10, 15, 18, 20]
    seeds: [0, 1, 2, 3]
    n_grains: 1600
    aspect: 0.1667
    max_time: 1000
    n_loads: 12
    thetas: [0, -60, 60]
    coarse_graining_w: 4.0
    modes: {method: full}
    alpha_c:
      preps: [GG, RL, AV]
      # brackets the measured transitions at N = 300 (RL 18.25, AV 18.2, GG 27.0 deg,
      # docs/prepare.md); one list serves the three preparations
      alphas: [14, 16, 18, 20, 24, 26, 28]
      seeds: [0, 1, 2]
      n_grains: 300
      aspect: 0.1667
      max_time: 1000

  # The paper's scale: N = 3600, h ~ 23 <d>, alpha grids up to (and across) alpha_c,
  # 10 layers x 13 loads = 130 loads per alpha, the theta set of the fits.
  paper:
    preps: [GG, RL, AV]
    alphas:
      GG: [0, 2, 4, 6, 8, 9, 10, 12, 14, 16, 18, 19, 20, 20.5]
      RL: [0, 4, 8, 12, 14, 16, 17.25, 18, 20]
      AV: [0, 4, 8, 12, 14, 16, 18, 19, 20, 20.5]
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    n_grains: 3600
    aspect: 0.1667
    max_time: 1000
    n_loads: 13
    thetas: [-60, -30, 0, 30, 60]
    coarse_graining_w: 6.0
    # 10 800 dofs: the 200 lowest modes by shift-invert (docs/modes.md, "Speed and memory")
    modes: {method: lowest, k: 200}
    alpha_c:
      preps: [GG, RL, AV]
      # brackets the measured transitions at N = 900 (RL 16.75, AV 16.5, GG 24.5 deg,
      # docs/prepare.md), not the paper's 20.8; one list serves the three preparations
      alphas: [15, 15.5, 16, 16.5, 17, 17.5, 18, 22, 23, 24, 25, 26]
      seeds: [0, 1, 2, 3, 4, 5]
      n_grains: 900
      aspect: 0.1667
      max_time: 1000
