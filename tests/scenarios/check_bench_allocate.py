#!/usr/bin/env python3
"""Runs `tstsim bench allocate --quick --json` and checks its keys: the Table 1 cases, the
200 x 10 sweep, and the growth table (50 to 398 nodes on 20 platforms) whose rows must be
allocated, add up (messages by kind, checks from scratch and restored within all checks) and
grow in nodes. The quick run has no row above 400 nodes, so no scale_1000x20_* key. Every row
but the trial rows runs the paper's bid ("bid": "marginal"); the trial rows (--bid trial, 50 to
206 nodes in the quick run) carry their makespans beside marginal's on the same instance."""
import json
import subprocess
import sys

tstsim = sys.argv[1]
out = subprocess.run([tstsim, "bench", "allocate", "--quick", "--json"], check=True,
                     capture_output=True, text=True).stdout
j = json.loads(out)
checked = 0


def need(cond, what):
    global checked
    checked += 1
    if not cond:
        print("bench allocate: " + what)
        sys.exit(1)


need(j.get("quick") is True, "quick is not true")
need(j.get("bid") == "marginal", "bid is %s, not marginal" % j.get("bid"))
for case in ("log5_2p", "log5_4p", "log17_2p", "log17_4p"):
    for key in ("nodes", "cpu_ms", "messages_auction", "messages_delegation",
                "messages_constraint", "kB", "checks", "makespan_s", "allocated"):
        need(case + "_" + key in j, "missing " + case + "_" + key)
    need(j[case + "_allocated"] is True, case + " not allocated")
need(j.get("scale_200x10_nodes", 0) >= 200, "scale_200x10_nodes below 200")
need(j.get("scale_200x10_cpu_s", -1) >= 0, "scale_200x10_cpu_s missing")
need("scale_1000x20_cpu_s" not in j and "messages_per_node" not in j,
     "a quick run has a 1000-node row")
rows = j.get("growth", [])
need([r["nodes"] for r in rows] == [50, 98, 206, 398], "growth nodes: %s" % [r["nodes"] for r in rows])
for r in rows:
    for key in ("boxes", "nodes", "platforms", "cpu_s", "messages", "messages_auction",
                "messages_delegation", "messages_constraint", "messages_per_node", "kB", "checks",
                "checks_from_scratch", "checks_restored", "positions_prerefused",
                "anchor_proofs", "makespan_s", "allocated"):
        need(key in r, "growth row %d: missing %s" % (r.get("nodes", -1), key))
    need(r.get("bid") == "marginal", "growth row %d: bid %s" % (r["nodes"], r.get("bid")))
    need(r["allocated"] is True and r["platforms"] == 20, "growth row %d" % r["nodes"])
    need(r["messages"] == r["messages_auction"] + r["messages_delegation"] +
         r["messages_constraint"], "growth row %d: messages by kind" % r["nodes"])
    need(abs(r["messages_per_node"] - r["messages"] / r["nodes"]) < 1e-6,
         "growth row %d: messages_per_node" % r["nodes"])
    need(r["checks_from_scratch"] + r["checks_restored"] <= r["checks"],
         "growth row %d: checks" % r["nodes"])
trial = j.get("trial_rows", [])
need([r["nodes"] for r in trial] == [50, 98, 206],
     "trial rows nodes: %s" % [r["nodes"] for r in trial])
by_nodes = {r["nodes"]: r for r in rows}
for r in trial:
    n = r["nodes"]
    for key in ("bid", "boxes", "nodes", "platforms", "cpu_s", "messages", "messages_auction",
                "messages_delegation", "messages_constraint", "messages_per_node", "checks",
                "checks_restored", "positions_prerefused", "makespan_s", "marginal_makespan_s",
                "marginal_cpu_s", "marginal_messages", "allocated"):
        need(key in r, "trial row %d: missing %s" % (n, key))
    need(r["bid"] == "trial" and r["allocated"] is True and r["platforms"] == 20,
         "trial row %d" % n)
    need(r["messages"] == r["messages_auction"] + r["messages_delegation"] +
         r["messages_constraint"], "trial row %d: messages by kind" % n)
    m = by_nodes[n]
    need(r["marginal_makespan_s"] == m["makespan_s"] and r["marginal_messages"] == m["messages"],
         "trial row %d: marginal's figures are not the growth row's" % n)
    # The trial rule prices every capable bidder by a checked trial insertion: more messages.
    need(r["messages"] > m["messages"], "trial row %d: fewer messages than marginal" % n)
    for key in ("cpu_s", "messages", "makespan_s"):
        need("trial_scale_%dx20_%s" % (n, key) in j, "missing trial_scale_%dx20_%s" % (n, key))
print("bench allocate: %d keys checked, %d growth rows, %d trial rows" %
      (checked, len(rows), len(trial)))
