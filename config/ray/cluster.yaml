# A Ray cluster for run_scenarios --ray (docs/simulator.md, run_scenarios on a cluster), for the Ray cluster
# launcher: `ray up config/ray/cluster.yaml`, then on the head node
# `cd ~/safety_pipeline && source scripts/env.sh && python scripts/run_scenarios --ray auto ...`.
# On-premises machines reached over SSH (Debian 12, root or passwordless sudo); for a cloud
# provider replace `provider` and `auth` with that provider's section. Every node gets the
# repository at the same path and runs the README's `make setup`; Ray starts from inside the
# package's environment, so that its workers import the package and find roslaunch.
cluster_name: safety-pipeline
provider:
  type: local
  head_ip: HEAD_HOST            # the machine that runs the driver
  worker_ips: [WORKER_HOST_1, WORKER_HOST_2]
auth:
  ssh_user: root
  ssh_private_key: ~/.ssh/id_ed25519
min_workers: 2
max_workers: 2
file_mounts:
  ~/safety_pipeline: .           # this checkout (run `ray up` from the repository root)
  ~/shared/data: ../shared/data  # the authors' worlds the scenarios read (beside the checkout)
rsync_exclude: [".venv", ".ws", "artifacts", "**/__pycache__"]
setup_commands:
  - cd ~/safety_pipeline && make setup
# Two CPUs a mission by default (--cpus-per-mission): the detector and the renderer each want a core.
head_start_ray_commands:
  - cd ~/safety_pipeline && source scripts/env.sh && ray stop && ray start --head --port=6379 --ray-client-server-port=10001 --autoscaling-config=~/ray_bootstrap_config.yaml
worker_start_ray_commands:
  - cd ~/safety_pipeline && source scripts/env.sh && ray stop && ray start --address=$RAY_HEAD_IP:6379
