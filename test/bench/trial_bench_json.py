"""Turns the summaries of the benchmark trials into build/bench/trial.json."""
import json
import sys

target, trial = (json.load(open(d + "/summary.json")) for d in sys.argv[1:3])
campaign = json.load(open(sys.argv[3] + "/campaign.json"))
print(json.dumps({
    "campaign_trials_per_minute": campaign["trials_per_min"],
    "target_trot_180s_wall_s": target["wall_s"],
    "target_trot_realtime_factor": target["realtime_factor"],
    "trial_180s_wall_s": trial["wall_s"],
    "trial_realtime_factor": trial["realtime_factor"],
}, indent=2))
