# Prometheus for docker-compose.yml (profile "monitoring"): scrapes every
# planner replica's /metrics. Docker's embedded DNS answers the compose service
# name `planner` with one A record per replica, so scaling up or down is picked
# up at the next refresh without editing this file. (In swarm mode the name is
# `tasks.planner`.)
global:
  scrape_interval: 5s
  evaluation_interval: 15s

scrape_configs:
  - job_name: dpnav-planner
    metrics_path: /metrics
    dns_sd_configs:
      - names: ["planner"]
        type: A
        port: 9090
        refresh_interval: 10s
