"""Turns the benchmark trials and campaigns into build/bench/trial.json:
trial_bench_json.py TARGET_DIR TRIAL_DIR[,TRIAL_DIR...] CAMPAIGN_DIR [DASK.json].
The same default trial run several times, one after another: its one-core speed
is the run with the least CPU time (a shared machine only ever adds time); the
median and every run are kept beside it, and the time shares are the best run's."""
import json
import statistics
import sys

target = json.load(open(sys.argv[1] + "/summary.json"))
runs = [json.load(open(d + "/summary.json")) for d in sys.argv[2].split(",")]
trial = min(runs, key=lambda r: r["cpu_s"])
cpu = [r["cpu_s"] for r in runs]
campaign = json.load(open(sys.argv[3] + "/campaign.json"))
out = {
    "target_trot_180s_wall_s": target["wall_s"],
    "target_trot_realtime_factor": target["realtime_factor"],
    "target_trot_realtime_factor_cpu": target["realtime_factor_cpu"],
    "trial_180s_wall_s": trial["wall_s"],
    "trial_180s_cpu_s": trial["cpu_s"],
    "trial_realtime_factor": trial["realtime_factor"],
    # simulated seconds per CPU second of the trial's process: one core's speed, robust to load
    "trial_realtime_factor_cpu": trial["realtime_factor_cpu"],
    "trial_runs": len(runs),
    "trial_180s_cpu_s_runs": cpu,
    "trial_realtime_factor_cpu_median": round(trial["simulated_s"] / statistics.median(cpu), 1),
    "trial_physics_dt_s": trial["physics_dt"],
    "trial_quickstep_iters": trial["quickstep_iters"],
    # shares of the trial loop's wall time: HAL/physics, controller, logging, metrics, the rest
    "trial_time_shares": trial["time_shares"],
    "campaign_12_trials_wall_s": campaign["wall_s"],
    "campaign_12_trials_jobs": campaign["jobs"],
    "campaign_trials_per_minute": campaign["trials_per_min"],
}
if len(sys.argv) > 4:
    out.update(json.load(open(sys.argv[4])))
print(json.dumps(out, indent=2))
