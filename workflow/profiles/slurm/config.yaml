# A SLURM cluster with a shared file system (needs: pip install snakemake-executor-plugin-slurm).
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm --config pairs=FILE
# Untested here (no cluster); adjust the partition, account and limits to your site.
executor: slurm
jobs: 200                # SLURM jobs submitted at once (each one ingest, or one part of the pairs)
latency-wait: 60         # seconds to wait for outputs to appear on the shared file system
rerun-incomplete: true
keep-going: true
retries: 1
default-resources:
  slurm_partition: "normal"
  slurm_account: "your-account"
  runtime: 30            # minutes per ingest job; a part declares its own (30 + 1 a pair, in the Snakefile)
  mem_mb: 2000
  cpus_per_task: 1
