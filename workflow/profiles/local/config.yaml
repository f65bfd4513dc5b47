# A workstation profile:  snakemake --workflow-profile workflow/profiles/local [--config ...]
# (`make run` passes its options on the command line instead and needs no profile.)
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: true
show-failed-logs: true
resources:
  mem_mb: 8000
