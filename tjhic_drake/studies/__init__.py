"""Studies at scale: a study file (study_config) expanded into points, run on a Dask
cluster (runner), one row per point in a results table (results_table), and figures
over the swept fields (figures). The command is scripts/study.py; docs/studies.md."""
