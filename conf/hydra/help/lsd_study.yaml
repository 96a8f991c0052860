# @package hydra.help
# python run.py --help: what the tool does, the groups to choose from (listed from conf/ by
# pipeline/launch/cli.py, without the internal schema groups), the presets and examples.
app_name: lsd-study
header: |
  lsd-study: limited-slip differential studies in a front-wheel-drive racing car (open,
  locked, plate, viscous coupling, VCP, torque-sensing and active differentials; an 8-DOF car
  on Magic Formula tyres; the paper's corner and skid pan and the standard tests). Each run
  is stored once by its run id; a sweep writes one summary.parquet row per job.
footer: |
  More: README.md (Quick start, Running studies), docs/. Hydra's own options: --hydra-help.
template: |
  ${hydra.help.header}
  == Usage ==
    python run.py [group=option ...] [group.key=value ...]        one run
    python run.py -m [group=option,option ...] [key=v1,v2 ...]    a sweep (every combination)

  == Groups (group=option) ==
  ${lsd_groups:}

  == Presets (with -m) ==
  ${lsd_presets:}

  == Examples ==
    python run.py diff=vcp manoeuvre.speed_mps=15
    python run.py -m diff=open,locked,plate,vc,vcp manoeuvre=skidpan
    python run.py -m +experiment=table1 hydra.sweep.dir=outputs/paper/table1
  Any key can be set (diff.preload_n=2000, vehicle.mass_kg=1200, tyre=passenger); a value out
  of range is one line naming the key and the allowed range. python run.py diff=vcp --cfg job
  shows the composed configuration of one run.

  == Flags ==
  $FLAGS_HELP

  ${hydra.help.footer}
