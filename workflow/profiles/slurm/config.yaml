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

# Resources.  Every rule sets its own `threads`, `mem_mb` and `runtime` (minutes), per scale,
# in config.yaml (`scales.<scale>.resources.<rule>`; rules not listed get 1000 MB and 10 min);
# the executor turns them into --cpus-per-task (= threads), --mem and --time.  These defaults
# only cover a rule that would set none.  The account and the partition are the cluster's:
# give them on the command line as above (that replaces this whole mapping, which loses nothing
# since the rules carry their own), or in a site profile of yours (--profile) *without* this
# mapping here; with no partition the cluster's default partition is used.
default-resources:
  mem_mb: 1000
  runtime: 30

# The many short response jobs (one per layer and load batch: 13 500 at the paper's scale
# with load_batch: 1, 1350 with the default load_batch: null) go to SLURM in groups of 20: a
# group is one SLURM job that runs its 20 response jobs one after the other on one CPU
# (runtime summed, memory the largest), so that a paper-scale run submits hundreds of jobs.
# The layers (`prepare`, minutes to an hour each) are submitted one job each.
groups:
  respond: respond
group-components:
  respond: 20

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
