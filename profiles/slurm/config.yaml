# snakemake --profile profiles/slurm [target] [--configfile config/quick.yaml]
# Runs every job of the study as a SLURM job through snakemake-executor-plugin-slurm
# (pip install -e ".[slurm]"; docs/slurm.md). Change the partition and the account below
# (or on the command line: --default-resources slurm_partition=... slurm_account=...).
executor: slurm
jobs: 100                      # jobs queued or running at once
latency-wait: 60               # s to wait for a job's outputs on a shared file system
retries: 2                     # every rule: a job killed by the scheduler is submitted again
                               # (simulate and pack also say so in their rules; simulate resumes
                               # from results/runs/...h5.checkpoint, written every 300 s of wall time)
rerun-incomplete: true         # a run file of a killed job is never taken as finished
keep-going: true               # one failed run does not stop the others
printshellcmds: true
group-components:              # short jobs (a run or packing that asks for at most the config's
  - short_runs=20              # cluster.group_short_min, 10 min) go 20 at a time into one sbatch job
                               # (Snakemake's group "short_runs", jcfpm.studies.resources.job_group)
resources:                     # the most one sbatch job holds: a group runs as many of its jobs side by
  - cpus_per_task=16           # side as fit (16 cores, 60 GB; <-- a node of your partition), the rest
  - mem_mb=60000               # after them, and asks for the sum of the run times of the rounds
set-resource-scopes:           # per sbatch job, not for the whole workflow (mem_mb is per job already)
  - cpus_per_task=local
max-threads: 16                # a run asks for one thread per 20 000 spheres (jcfpm.studies.resources),
                               # at most a node's cores: the 0.5 mm cylinder 9, the 0.25 mm one 16
default-resources:             # jobs whose rule does not say (aggregation, tables, figures, reports)
  slurm_partition: "main"      # <-- your cluster's partition (sinfo -s)
  slurm_account: "myaccount"   # <-- your account (sacctmgr show assoc user=$USER); or drop the
                               #     line and run with --slurm-no-account where none is used
  runtime: 30                  # minutes
  mem_mb: 4000
  cpus_per_task: 1
# simulate and pack ask for runtime / mem_mb / cpus_per_task from jcfpm.studies.resources (their rules);
# override one rule here if your nodes are much slower, e.g.
# set-resources:
#   simulate:
#     runtime: 600
slurm-logdir: "logs/slurm"     # sbatch output of every job: logs/slurm/<rule>/<wildcards>/<jobid>.log
slurm-keep-successful-logs: true
slurm-init-seconds-before-status-checks: 20
