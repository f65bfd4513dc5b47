# Per-rule cost models of the workflow, fitted to the rules' benchmark files by
#   incline resources results/smoke/benchmarks results/small/benchmarks /tmp/incline-bench/results/small/benchmarks --out workflow/resources.yaml
# (src/incline/workflow/resources.py; docs/cluster.md, "How the values were chosen").
# The workflow (workflow/rules/common.smk, resource()) turns them and the chosen scale's
# parameters into each rule's runtime (minutes) and mem_mb; config.yaml `resources` and
# --set-resources win.
# Features: n = N / 1000; T simulated time (worst case: max_time, + the AV flow time);
# loads x thetas of one response job; files read by a fan-in rule.  runtime_s in seconds,
# mem_mb in MB; fit_ratio = fitted / measured wall time over the jobs of the fit.
created: '2026-12-13T18:52:35Z'
git_commit: 79311db3f5fc
command: incline resources results/smoke/benchmarks results/small/benchmarks /tmp/incline-bench/results/small/benchmarks
  --out workflow/resources.yaml
note: 'All runs on the project''s 2-core machine, shared with other work (wall times inflated up to
  2-3x). /tmp/incline-bench: the small scale''s GG layers at alpha 0 and 20, seed 0 (N = 1600), run
  for this fit with --cores 1 at commit ff16a95 and deleted after it (shared machine); its jobs are
  the ''prepare GG N=1600'' row.'
sources:
- dir: results/smoke/benchmarks
  scale: smoke
  jobs: 61
  layer_commits:
  - cb52c7e
  - e619381
  - e97a325
  summary:
  - 'alpha_c AV: 1 jobs, wall median 3.6 s, max 3.6 s, max_rss 182 MB'
  - 'alpha_c GG: 1 jobs, wall median 4.5 s, max 4.5 s, max_rss 182 MB'
  - 'alpha_c RL: 1 jobs, wall median 3.3 s, max 3.3 s, max_rss 182 MB'
  - 'collect: 1 jobs, wall median 1.4 s, max 1.4 s, max_rss 185 MB'
  - 'figures: 1 jobs, wall median 9.2 s, max 9.2 s, max_rss 264 MB'
  - 'fit AV: 2 jobs, wall median 19.3 s, max 21.9 s, max_rss 201 MB'
  - 'fit GG: 2 jobs, wall median 16.5 s, max 17.9 s, max_rss 201 MB'
  - 'fit RL: 2 jobs, wall median 14.1 s, max 16.2 s, max_rss 201 MB'
  - 'micro AV N=200: 2 jobs, wall median 3.9 s, max 4.0 s, max_rss 183 MB'
  - 'micro GG N=200: 2 jobs, wall median 1.8 s, max 1.9 s, max_rss 183 MB'
  - 'micro RL N=200: 2 jobs, wall median 3.8 s, max 5.0 s, max_rss 183 MB'
  - 'micro_aggregate AV: 2 jobs, wall median 4.3 s, max 5.1 s, max_rss 185 MB'
  - 'micro_aggregate GG: 2 jobs, wall median 4.8 s, max 4.9 s, max_rss 185 MB'
  - 'micro_aggregate RL: 2 jobs, wall median 4.6 s, max 5.7 s, max_rss 185 MB'
  - 'outcomes: 1 jobs, wall median 4.4 s, max 4.4 s, max_rss 181 MB'
  - 'prepare AV N=200: 2 jobs, wall median 7.7 s, max 8.7 s, max_rss 230 MB'
  - 'prepare GG N=200: 2 jobs, wall median 38.8 s, max 54.4 s, max_rss 213 MB'
  - 'prepare RL N=200: 2 jobs, wall median 5.9 s, max 6.1 s, max_rss 230 MB'
  - 'prepare_scan AV N=100: 6 jobs, wall median 5.0 s, max 9.8 s, max_rss 230 MB'
  - 'prepare_scan GG N=100: 6 jobs, wall median 27.1 s, max 29.7 s, max_rss 213 MB'
  - 'prepare_scan RL N=100: 6 jobs, wall median 6.8 s, max 8.9 s, max_rss 230 MB'
  - 'profiles AV: 2 jobs, wall median 5.8 s, max 6.4 s, max_rss 181 MB'
  - 'profiles GG: 2 jobs, wall median 5.3 s, max 6.2 s, max_rss 181 MB'
  - 'profiles RL: 2 jobs, wall median 4.7 s, max 5.3 s, max_rss 181 MB'
  - 'respond AV N=200: 2 jobs, wall median 5.7 s, max 6.1 s, max_rss 227 MB'
  - 'respond GG N=200: 2 jobs, wall median 5.8 s, max 6.4 s, max_rss 227 MB'
  - 'respond RL N=200: 2 jobs, wall median 5.5 s, max 5.7 s, max_rss 227 MB'
  - 'table1: 1 jobs, wall median 2.5 s, max 2.5 s, max_rss 210 MB'
- dir: results/small/benchmarks
  scale: small
  jobs: 192
  layer_commits:
  - 029a115
  - 47345eb
  - aaae80d
  summary:
  - 'alpha_c AV: 1 jobs, wall median 4.3 s, max 4.3 s, max_rss 182 MB'
  - 'alpha_c RL: 1 jobs, wall median 1.7 s, max 1.7 s, max_rss 182 MB'
  - 'collect: 1 jobs, wall median 1.9 s, max 1.9 s, max_rss 187 MB'
  - 'figures: 1 jobs, wall median 7.4 s, max 7.4 s, max_rss 260 MB'
  - 'fit AV: 4 jobs, wall median 3.3 s, max 4.7 s, max_rss 201 MB'
  - 'fit RL: 4 jobs, wall median 3.0 s, max 3.6 s, max_rss 201 MB'
  - 'micro AV N=1600: 24 jobs, wall median 1.5 s, max 3.2 s, max_rss 183 MB'
  - 'micro RL N=1600: 24 jobs, wall median 1.4 s, max 3.5 s, max_rss 183 MB'
  - 'micro_aggregate AV: 6 jobs, wall median 1.9 s, max 6.4 s, max_rss 185 MB'
  - 'micro_aggregate RL: 6 jobs, wall median 1.7 s, max 4.7 s, max_rss 185 MB'
  - 'outcomes: 1 jobs, wall median 5.6 s, max 5.6 s, max_rss 181 MB'
  - 'prepare AV N=1600: 24 jobs, wall median 36.5 s, max 73.8 s, max_rss 231 MB'
  - 'prepare RL N=1600: 24 jobs, wall median 11.7 s, max 56.2 s, max_rss 232 MB'
  - 'prepare_scan AV N=300: 15 jobs, wall median 6.8 s, max 17.6 s, max_rss 230 MB'
  - 'prepare_scan RL N=300: 15 jobs, wall median 4.4 s, max 9.5 s, max_rss 230 MB'
  - 'profiles AV: 4 jobs, wall median 1.1 s, max 1.4 s, max_rss 182 MB'
  - 'profiles RL: 4 jobs, wall median 1.3 s, max 2.5 s, max_rss 182 MB'
  - 'respond AV N=1600: 16 jobs, wall median 2.3 s, max 6.0 s, max_rss 236 MB'
  - 'respond RL N=1600: 16 jobs, wall median 2.4 s, max 4.8 s, max_rss 236 MB'
  - 'table1: 1 jobs, wall median 1.5 s, max 1.5 s, max_rss 189 MB'
- dir: /tmp/incline-bench/results/small/benchmarks
  scale: small
  jobs: 2
  layer_commits:
  - ff16a95
  summary:
  - 'prepare GG N=1600: 2 jobs, wall median 100.9 s, max 106.4 s, max_rss 232 MB'
safety:
  runtime_factor: 3.0
  runtime_floor_min: 5
  grouped_floor_min: 2
  grouped_rules:
  - respond
  - micro
  mem_factor: 1.5
  mem_extra_mb: 200
dynamic_response_s_per_grain_load: 0.004111
# the incremental path per grain and (load, theta) on top of the linear model: measured at
# N = 3600 (benchmarks/response_cost.py: the mean job, 4.85 s CPU for 13 loads x 5 thetas,
# less the linear model's 2.34 s, / (3600 x 65)); written by `incline resources` from
# incline.workflow.resources.INCREMENTAL_S_PER_GRAIN_LOAD
incremental_response_s_per_grain_load: 1.073e-05
models:
  prepare:
    runtime_s:
      GG: 19.31
      RL: 2.623
      AV: 4.689
      T*n^p: 0.04863
      n*GG: 49.11
    mem_mb:
      '1': 231.8
      n: 0.0
    jobs: 104
    p: 1.39
    av_flow_time:
      f: 158.0
      r: 0.2133
      envelope: 1.331
    fit_ratio:
      median: 0.893
      min: 0.307
      max: 1.56
    N_range:
    - 100
    - 1600
  respond:
    runtime_s:
      '1': 2.338
      n*loads*thetas: 0.0
    mem_mb:
      '1': 226.8
      n: 6.079
    jobs: 38
    fit_ratio:
      median: 0.803
      min: 0.368
      max: 1.624
    N_range:
    - 200
    - 1600
  micro:
    runtime_s:
      '1': 1.287
      n: 0.0
    mem_mb:
      '1': 183.4
      n: 0.0
    jobs: 54
    fit_ratio:
      median: 0.839
      min: 0.257
      max: 1.48
    N_range:
    - 200
    - 1600
  outcomes:
    runtime_s:
      '1': 4.257
      files: 0.02714
    mem_mb:
      '1': 180.9
      files: 0.009048
    jobs: 2
    fit_ratio:
      median: 1.0
      min: 1.0
      max: 1.0
  alpha_c:
    runtime_s:
      '1': 2.632
      files: 0.0
    mem_mb:
      '1': 181.9
      files: 0.0
    jobs: 5
    fit_ratio:
      median: 0.739
      min: 0.589
      max: 1.539
  profiles:
    runtime_s:
      '1': 1.313
      files: 0.0
    mem_mb:
      '1': 181.6
      files: 0.0
    jobs: 14
    fit_ratio:
      median: 0.693
      min: 0.205
      max: 1.382
  micro_aggregate:
    runtime_s:
      '1': 1.747
      files: 0.0
    mem_mb:
      '1': 185.1
      files: 0.0
    jobs: 18
    fit_ratio:
      median: 0.613
      min: 0.275
      max: 1.519
  collect:
    runtime_s:
      '1': 0.0
      files: 0.05325
    mem_mb:
      '1': 179.3
      files: 0.23
    jobs: 2
    fit_ratio:
      median: 1.0
      min: 0.997
      max: 1.003
  fit:
    runtime_s:
      '1': 3.467
    mem_mb:
      '1': 201.3
    jobs: 14
    fit_ratio:
      median: 0.848
      min: 0.158
      max: 1.294
  figures:
    runtime_s:
      '1': 8.129
    mem_mb:
      '1': 263.9
    jobs: 2
    fit_ratio:
      median: 0.988
      min: 0.879
      max: 1.097
  table1:
    runtime_s:
      '1': 1.735
    mem_mb:
      '1': 210.3
    jobs: 2
    fit_ratio:
      median: 0.937
      min: 0.694
      max: 1.18
validation:
  fit smoke -> predict small:
    prepare:
      median: 1.559
      min: 0.507
      max: 3.208
      jobs: 80
      covered_x3: 80
    prepare:GG:
      median: 0.795
      min: 0.764
      max: 0.827
      jobs: 2
      covered_x3: 2
    prepare:RL:
      median: 1.664
      min: 0.723
      max: 3.208
      jobs: 39
      covered_x3: 39
    prepare:AV:
      median: 1.383
      min: 0.507
      max: 2.884
      jobs: 39
      covered_x3: 39
    respond:
      median: 2.391
      min: 0.936
      max: 3.918
      jobs: 32
      covered_x3: 32
    micro:
      median: 1.547
      min: 0.644
      max: 2.604
      jobs: 48
      covered_x3: 48
    outcomes:
      median: 0.795
      min: 0.795
      max: 0.795
      jobs: 1
      covered_x3: 1
    alpha_c:
      median: 1.488
      min: 0.845
      max: 2.13
      jobs: 2
      covered_x3: 2
    profiles:
      median: 4.346
      min: 1.956
      max: 5.23
      jobs: 8
      covered_x3: 8
    micro_aggregate:
      median: 2.452
      min: 0.671
      max: 3.71
      jobs: 12
      covered_x3: 12
    collect:
      median: 0.738
      min: 0.738
      max: 0.738
      jobs: 1
      covered_x3: 1
    fit:
      median: 4.948
      min: 3.344
      max: 5.815
      jobs: 8
      covered_x3: 8
    figures:
      median: 1.248
      min: 1.248
      max: 1.248
      jobs: 1
      covered_x3: 1
    table1:
      median: 1.701
      min: 1.701
      max: 1.701
      jobs: 1
      covered_x3: 1
  fit small -> predict smoke:
    prepare:
      median: 0.571
      min: 0.207
      max: 5.024
      jobs: 24
      covered_x3: 16
    prepare:GG:
      median: 3.631
      min: 1.812
      max: 5.024
      jobs: 8
      covered_x3: 8
    prepare:RL:
      median: 0.291
      min: 0.207
      max: 0.507
      jobs: 8
      covered_x3: 2
    prepare:AV:
      median: 0.571
      min: 0.323
      max: 0.656
      jobs: 8
      covered_x3: 6
    respond:
      median: 0.401
      min: 0.35
      max: 0.422
      jobs: 6
      covered_x3: 6
    micro:
      median: 0.406
      min: 0.25
      max: 0.797
      jobs: 6
      covered_x3: 3
    outcomes:
      median: 1.258
      min: 1.258
      max: 1.258
      jobs: 1
      covered_x3: 1
    alpha_c:
      median: 0.58
      min: 0.462
      max: 0.631
      jobs: 3
      covered_x3: 3
    profiles:
      median: 0.221
      min: 0.181
      max: 0.285
      jobs: 6
      covered_x3: 0
    micro_aggregate:
      median: 0.327
      min: 0.271
      max: 0.449
      jobs: 6
      covered_x3: 3
    collect:
      median: 1.355
      min: 1.355
      max: 1.355
      jobs: 1
      covered_x3: 1
    fit:
      median: 0.189
      min: 0.142
      max: 0.259
      jobs: 6
      covered_x3: 0
    figures:
      median: 0.801
      min: 0.801
      max: 0.801
      jobs: 1
      covered_x3: 1
    table1:
      median: 0.588
      min: 0.588
      max: 0.588
      jobs: 1
      covered_x3: 1
