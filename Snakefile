# The study as a workflow: a contents page. Run it with `make run` (the smoke scale) or
#   snakemake --cores 2 --config scale=small
# The stages, one file each, in the order the data flows (README.md, "The workflow"):
from snakemake.utils import min_version

min_version("8.0")


configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/prepare.smk"
include: "workflow/rules/response.smk"
include: "workflow/rules/fit.smk"
include: "workflow/rules/elastic_direct.smk"
include: "workflow/rules/micro.smk"
include: "workflow/rules/modes.smk"
include: "workflow/rules/alpha_c.smk"
include: "workflow/rules/alpha_c_study.smk"
include: "workflow/rules/summary.smk"


rule all:
    input:
        final_targets(),
    default_target: True
