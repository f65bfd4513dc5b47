# The study on a SLURM cluster, through Snakemake's SLURM executor
# (snakemake-executor-plugin-slurm, installed by `pip install -e ".[slurm]"`).  See docs/cluster.md.
#
#   snakemake --workflow-profile workflow/profiles/slurm --config scale=paper \
#             --default-resources slurm_account=<account> slurm_partition=<partition>
#
# Run it on the login node (in tmux/screen: Snakemake stays up to submit and watch the jobs);
# run the same command again to resume after an interruption: only missing or incomplete
# outputs are submitted again.

executor: slurm

# at most this many SLURM jobs queued or running at once
jobs: 200
# a shared file system can show a job's output on the login node late
latency-wait: 60
# an output left incomplete by a job killed at its time limit is recomputed on resume
rerun-incomplete: true
# one failed layer does not stop the others; the run still exits non-zero
keep-going: true
printshellcmds: true

# Resources.  Every rule sets its own `threads`, `mem_mb` and `runtime` (minutes), derived for
# the chosen scale from its cost model fitted to the benchmarks (workflow/resources.yaml;
# docs/cluster.md); `scales.<scale>.resources.<rule>` in config.yaml or --set-resources
# override them.  The executor turns them into --cpus-per-task (= threads), --mem and --time.
# These defaults only cover a rule that would set none.  The account and the partition are the cluster's:
# give them on the command line as above (that replaces this whole mapping, which loses nothing
# since the rules carry their own), or in a site profile of yours (--profile) *without* this
# mapping here; with no partition the cluster's default partition is used.
default-resources:
  mem_mb: 1000
  runtime: 30

# The many short jobs of a layer, its response (one job per layer and load batch: 330 at the
# paper's scale with the default load_batch: null, 4290 with load_batch: 1) and its micro
# analysis (330), seconds each, go to SLURM in groups of 20: a group is one SLURM job that runs
# its 20 jobs one after the other on one CPU (runtime summed: 20 x 2 min, memory the largest;
# see `cores` below), so that a paper-scale run submits hundreds of jobs, not thousands.  The layers
# (`prepare`, `prepare_scan`: minutes to an hour each) are submitted one job each.
groups:
  respond: per_layer
  micro: per_layer
group-components:
  per_layer: 20
# --cores bounds each group job: with 1, a group's jobs run one after the other on one CPU
# (without it a group of 20 would ask for 20 CPUs and 20 x mem_mb).  It also caps every rule's
# threads, so raise it with the largest `threads:` of a rule (all are 1 today).  It does not
# limit how many SLURM jobs run at once: `jobs` does.
cores: 1

# Job status through sacct (the plugin's default where sacct exists): it needs the cluster's
# accounting (slurmdbd), which every production cluster has.  On a cluster without it, use
#   slurm-status-command: squeue
# and make sure the cluster's MinJobAge is at least 120 s (below that the plugin silently goes
# back to sacct, which then never sees a job finish).
slurm-status-command: sacct
# keep the SLURM log of every job (.snakemake/slurm_logs/), not only of the failed ones
slurm-keep-successful-logs: false
# a CSV of the CPU and memory efficiency of every job at the end (needs sacct)
slurm-efficiency-report: false
