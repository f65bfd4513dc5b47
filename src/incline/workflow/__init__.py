"""Support of the Snakemake workflow (Snakefile, workflow/rules/), apart from the science
modules it drives:

- :mod:`.design`: the choices the rules make from the config and the layers' outcomes (the
  angles of each preparation, the load batches, which layers get profiles and a fit, which
  layer becomes figure 1 and figure 6d);
- :mod:`.settings`: the config as the workflow resolves it (values given with ``--config``
  read back, a scale merged with the top-level keys, options written as command-line flags);
- :mod:`.resources`: the rules' cost models, fitted to their benchmark files, and the
  cluster requests they give at a scale;
- :mod:`.cli`: the ``incline`` subcommands of the workflow's own steps (``outcomes``,
  ``respond-batch``, ``collect``, ``figures``, ``table``, ``resources``).
"""
