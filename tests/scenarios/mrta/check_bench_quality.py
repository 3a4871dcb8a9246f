#!/usr/bin/env python3
"""Runs a reduced `tstsim bench quality --json --instances 3` and checks its figures: every key
the issue names is there (placeholders may be null until wired), every family has its keys, and
no gap is below zero (a run's makespan is never better than the exhaustive optimum)."""
import json
import subprocess
import sys

tstsim = sys.argv[1]
out = subprocess.run([tstsim, "bench", "quality", "--json", "--instances", "3"],
                     check=True, capture_output=True, text=True).stdout
j = json.loads(out)
keys = ["auction_gap_mean_pct", "auction_within_5pct_share", "random_gap_mean_pct",
        "exhaustive_cpu_s_max", "marginal_gap_mean_pct", "improve_gap_mean_pct",
        "improve_messages_ratio", "auction_gap_min_pct", "random_gap_min_pct", "instances",
        "optimum_proven", "network_gap_mean_pct", "network_messages_mean",
        "marginal_messages_mean", "trial_gap_mean_pct", "trial_messages_mean",
        "improve_trial_gap_mean_pct", "improve_trial_messages_mean",
        "lower_bound_gap_mean_pct"]
families = ["mrta", "log5_2p", "log5_4p", "log17_2p", "log17_4p"]
for f in families:
    keys += [f + "_" + k for k in ["instances", "optimum_proven", "auction_gap_mean_pct",
                                   "auction_gap_min_pct", "random_gap_mean_pct",
                                   "auction_within_5pct_share", "exhaustive_cpu_s_max",
                                   "network_gap_mean_pct", "trial_gap_mean_pct",
                                   "lower_bound_gap_mean_pct"]]
missing = [k for k in keys if k not in j]
if missing:
    sys.exit("missing keys: " + ", ".join(missing))
if j["mrta_instances"] != 3 or j["mrta_optimum_proven"] != 3:
    sys.exit("expected 3 MRTA instances, all with a proven optimum: %s" % out)
if j["instances"] != 3 + 4:
    sys.exit("expected 3 MRTA instances and one seed per Table 1 family: %s" % out)
negative = [k for k, v in j.items()
            if "_gap_" in k and isinstance(v, (int, float)) and v < -1e-9]
if negative:
    sys.exit("a gap below the optimum: " + ", ".join("%s=%s" % (k, j[k]) for k in negative))
share = j["auction_within_5pct_share"]
if not 0.0 <= share <= 1.0:
    sys.exit("auction_within_5pct_share out of [0, 1]: %s" % share)
print("bench quality: %d keys checked, every gap >= 0" % len(keys))
