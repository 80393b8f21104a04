# A run on this machine: snakemake -s workflow/Snakefile --profile workflow/profiles/local --config pairs=FILE
cores: 2                 # jobs run at once (each lsopa stage is one thread)
rerun-incomplete: true   # a run killed mid-way redoes only the jobs it had not finished
keep-going: true         # one bad pair does not stop the others
printshellcmds: true
