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
    # the scan at N = 100, not the study's 200 (a GG layer of 200 grains costs 33-53 s
    # static and 125-130 s flowing at 38 deg: the smoke study would take 10 min), bisected
    # to 6 deg only: RL and AV one round, GG two. The study keeps absolute angles, so that
    # its layers need not wait for the scan.
    alpha_c:
      preps: [GG, RL, AV]
      alphas: {GG: [20, 32], RL: [14, 20], AV: [14, 20]}
      seeds: [0, 1]
      resolution: 6
      max_rounds: 3
      n_grains: 100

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
    # 4800 dofs: the full spectrum with its vectors costs ~110 s a layer (a third of the
    # study's CPU); the 200 lowest modes by shift-invert, as at the paper's scale, ~3 s
    modes: {method: lowest, k: 200}
    alpha_c:
      preps: [GG, RL, AV]
      # the first bracket, around the measured transitions at N = 300 (RL 18.25, AV 18.2,
      # GG 27.0 deg, docs/prepare.md); bisected to 1 deg at the study's N = 1600
      alphas: {GG: [24, 30], RL: [15, 21], AV: [15, 21]}
      seeds: [0, 1, 2]
      resolution: 1

  # The paper's scale: N = 3600, h ~ 23 <d>, 10 angles per preparation from 0 to just
  # below its own alpha_c (scanned first at the same N), 10 layers x 13 loads = 130 loads
  # per alpha, the theta set of the fits.
  paper:
    preps: [GG, RL, AV]
    alpha_fractions: [0, 0.2, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98]
    seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
    n_grains: 3600
    aspect: 0.1667
    max_time: 1000
    n_loads: 13
    thetas: [-60, -30, 0, 30, 60]
    coarse_graining_w: 6.0
    # 10 800 dofs: the 200 lowest modes by shift-invert (docs/modes.md, "Speed and memory")
    modes: {method: lowest, k: 200}
    # AV's flow stage at 18 deg, not the default 20: at N = 3600 (h ~ 24) the flow at 20 deg
    # is too fast to be the steady flow the protocol asks for (KE/grain 18-23 and still
    # rising; grains at 11 sqrt(g<d>); 1 of 4 seeds stopped on an overlap above half a
    # radius); at 18 deg all 4 seeds flowed steadily (KE/grain 6-8) in 172-219 time units
    # (docs/prepare.md, "The AV flow stage at N = 3600"). Scan and study alike.
    prepare_options: {av_flow_alpha: 18}
    alpha_c:
      preps: [GG, RL, AV]
      # the first bracket, around the transitions measured at the same N and aspect by the
      # alpha_c study (variant h24: RL and AV 15.50 deg, static 4/4 at 14, 0/4 from 15.75;
      # docs/alpha_c.md; GG 22.50, static 4/4 at 21, 0/4 at 22.75 and 25, 1/4 at 23);
      # bisected to 0.25 deg. A bracket
      # that holds no transition is widened (up to 45 deg) and said so. (The former 13-19
      # and 21-27 ran 4 more flowing layers for RL and for AV and one more round for GG:
      # benchmarks/paper_walltime.py, docs/cluster.md.)
      alphas: {GG: [21, 25], RL: [14, 17], AV: [14, 17]}
      # 4 seeds, not 6: the scan's CPU two thirds (benchmarks/paper_walltime.py, docs/cluster.md)
      seeds: [0, 1, 2, 3]
      resolution: 0.25

  # The alpha_c study of issue 19 (docs/alpha_c.md): what sets alpha_c. Run it with
  #   snakemake --cores 2 --config scale=alpha_c -- alpha_c_study
  # and a subset with, e.g., --config scale=alpha_c 'alpha_c_study={preps: [RL], run: [h8, h12]}'.
  # The keys above alpha_c_study are a smoke-sized main study only, so that the scale's
  # default target stays cheap; the study itself is alpha_c_study.
  alpha_c:
    preps: [RL]
    alphas: [0]
    seeds: [0]
    n_grains: 200
    aspect: 0.25
    max_time: 150
    n_loads: 4
    thetas: [0, -60]
    coarse_graining_w: 3.0
    fit_options: {n_boot: 30}
    alpha_c: {preps: [RL], alphas: [14, 20], seeds: [0], resolution: 6, max_rounds: 2,
              n_grains: 100}
    alpha_c_study:
      preps: [GG, RL, AV]
      seeds: [0, 1, 2, 3]
      resolution: 0.25
      max_time: 1000
      # the first bracket of every variant that gives none (around the transitions measured
      # at N = 900: RL 16.75, AV 16.5, GG 24.5 deg, docs/prepare.md)
      alphas: {GG: [22, 27], RL: [15, 19], AV: [15, 19]}
      reference: h12
      variants:
        # alpha_c(h) (item 1): the paper's aspect h/L = 1/6 at every h (L = 6 h), so that only
        # the thickness changes; N = h^2 phi / (a aspect) with a = 0.796 <d^2>, phi ~ 0.82
        h8: {n_grains: 400, aspect: 0.1667,
             alphas: {GG: [24, 30], RL: [16, 22], AV: [16, 22]}}
        h12: {n_grains: 900, aspect: 0.1667}
        # h24: AV's flow stage at 18 deg as at the paper scale (20 deg is not a steady flow at
        # N = 3600, docs/prepare.md); h ~ 48 is measured in the box L ~ 2 h (h48_L2h, below)
        h24: {n_grains: 3600, aspect: 0.1667, av_flow_alpha: 18,
              alphas: {GG: [21, 25], RL: [14, 17], AV: [14, 17]}}
        # h = 48 at L = 6 h is 14 400 grains (a GG layer ~10 min per layer): defined, not run
        # here; h48_L2h is the cheaper box L ~ 2 h (4 800 grains), and h24_L2h (1 200 grains)
        # the same box at h ~ 24, to measure what the shorter period alone changes; AV's flow
        # stage at 18 deg as h24's
        h48: {n_grains: 14400, aspect: 0.1667, av_flow_alpha: 18,
              alphas: {GG: [20, 24], RL: [13, 16], AV: [13, 16]}}
        h48_L2h: {n_grains: 4800, aspect: 0.5, av_flow_alpha: 18,
                  alphas: {GG: [20, 24], RL: [13, 16], AV: [13, 16]}}
        h24_L2h: {n_grains: 1200, aspect: 0.5, av_flow_alpha: 18,
                  alphas: {GG: [21, 25], RL: [14, 17], AV: [14, 17]}}
        # RL at h ~ 48: the paper's single rain cannot land at kn = 1e3 (its impacts overlap
        # the lowest rows beyond half a radius); rained in 6 slices of ~8 <d> it does (3 slices
        # land at 13 deg but not always on a flowing deposit at 16; AV's flow stage at 16.5-18 deg
        # fails with 3 or 6, docs/alpha_c.md). h24_L2h_s2 and h24_L2h_s3 (slices of ~12 and
        # ~8 <d> at h ~ 24) measure what the slices change
        h48_L2h_s6: {n_grains: 4800, aspect: 0.5, rl_slices: 6, preps: [RL],
                     alphas: {RL: [13, 16]}}
        h24_L2h_s2: {n_grains: 1200, aspect: 0.5, av_flow_alpha: 18, rl_slices: 2,
                     preps: [RL, AV], alphas: {RL: [14, 17], AV: [14, 17]}}
        h24_L2h_s3: {n_grains: 1200, aspect: 0.5, rl_slices: 3, preps: [RL],
                     alphas: {RL: [14, 17]}}
        # at kn = 1e4 the paper's single rain lands at h ~ 48 (RL and AV, one layer each,
        # docs/alpha_c.md): the thickness series at that stiffness, with kn1e4 (h ~ 12)
        h24_L2h_kn1e4: {n_grains: 1200, aspect: 0.5, kn: 10000, av_flow_alpha: 18,
                        preps: [RL, AV], alphas: {RL: [14, 17], AV: [14, 17]}}
        h48_L2h_kn1e4: {n_grains: 4800, aspect: 0.5, kn: 10000, av_flow_alpha: 18,
                        preps: [RL, AV], alphas: {RL: [14, 17], AV: [14, 17]}}
        # AV at h ~ 12 and kn = 1e4 with the flow stage of h24_L2h_kn1e4 and h48_L2h_kn1e4 (18
        # deg): the third thickness of AV's kn = 1e4 series (kn1e4 flows at the default 20)
        kn1e4_f18: {n_grains: 900, aspect: 0.1667, kn: 10000, av_flow_alpha: 18, preps: [AV]}
        # sensitivity (item 4), each one option changed from h12 (N = 900, h ~ 12); the time
        # step follows the contact time (dt_over_tc fixed), so kn 1e5 costs 10x kn 1e3
        kn1e4: {n_grains: 900, aspect: 0.1667, kn: 10000}
        kn1e5: {n_grains: 900, aspect: 0.1667, kn: 100000}
        e01: {n_grains: 900, aspect: 0.1667, restitution: 0.1}
        e09: {n_grains: 900, aspect: 0.1667, restitution: 0.9}
        ktkn025: {n_grains: 900, aspect: 0.1667, kt_over_kn: 0.25}
        ktkn1: {n_grains: 900, aspect: 0.1667, kt_over_kn: 1.0}
        # the base: centres 0.8 <d> apart (denser, smoother) or 1.3 (gaps up to 0.5 <d>);
        # base discs 0.6 or 1.5 times the grains' size at the default spacing 1 <d>
        base_sp08: {n_grains: 900, aspect: 0.1667, base_spacing: 0.8}
        base_sp13: {n_grains: 900, aspect: 0.1667, base_spacing: 1.3}
        base_d06: {n_grains: 900, aspect: 0.1667, base_d_scale: 0.6}
        base_d15: {n_grains: 900, aspect: 0.1667, base_d_scale: 1.5}
        # rolling resistance (item 5): the torque limited by mu_r R_eff fn (docs/dem.md)
        mu_r002: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.02}
        mu_r005: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.05}
        mu_r01: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.1}
        mu_r02: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.2}
        # AV with mu_r 0.1 and 0.2: its flow stage must be a steady flow above the layer's own
        # arrest angle (RL's alpha_c 20.0 and 22.5 at these mu_r; at the default 20 deg mu_r 0.2
        # does not flow steadily), so these two have their own av_flow_alpha, about 4 deg above
        # RL's alpha_c as the default 20 is above h12's 16.8
        mu_r01_av: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.1, av_flow_alpha: 24,
                    preps: [AV], alphas: {AV: [18, 22]}}
        mu_r02_av: {n_grains: 900, aspect: 0.1667, rolling_friction: 0.2, av_flow_alpha: 26,
                    preps: [AV], alphas: {AV: [20, 25]}}
        # how a layer is arrested (items 2, 3; docs/alpha_c.md): AV damped until static, GG
        # drops under their own dynamics
        av_until_static: {n_grains: 900, aspect: 0.1667, av_arrest: until_static, preps: [AV]}
        av_zero_velocities: {n_grains: 900, aspect: 0.1667, av_arrest: zero_velocities,
                             preps: [AV]}
        # today's arrest (damp_release) damped 10 times longer (av_quench_time 100) or 10 times
        # harder (av_quench_gamma 20 against gamma_relax 2); until_static with 3 times the time
        # for its damped creep to jam (max_time 3000 against the study's 1000)
        av_quench_t100: {n_grains: 900, aspect: 0.1667, av_quench_time: 100, preps: [AV]}
        av_quench_g20: {n_grains: 900, aspect: 0.1667, av_quench_gamma: 20, preps: [AV]}
        av_until_static_t3000: {n_grains: 900, aspect: 0.1667, av_arrest: until_static,
                                max_time: 3000, preps: [AV]}
        gg_own: {n_grains: 900, aspect: 0.1667, gg_dynamics: own, preps: [GG]}
        # GG with the full reference scheme (the whole layer relaxed after every drop) at h ~ 8,
        # where it costs ~6x the local scheme (~N^2): the local scheme's share of GG's alpha_c
        gg_full_h8: {n_grains: 400, aspect: 0.1667, gg_scheme: full, preps: [GG],
                     alphas: {GG: [22, 28]}}
        gg_full_h12: {n_grains: 900, aspect: 0.1667, gg_scheme: full, preps: [GG],
                      alphas: {GG: [20, 26]}}
