#!/usr/bin/env python3
"""Writes the bad-input corpus (tests/scenarios/bad_inputs/): broken variants of the shipped
case study, each with the command to run, the exit code expected and the prefix of the error
line expected (cases.tsv, read by run_bad_inputs.py as one CTest). Rerun after changing it:
    python3 tests/scenarios/bad_inputs/make_corpus.py
The expectations are written from the mutation (what was broken and where), not from tstsim's
output."""
import copy
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
DATA = "../../../scenarios/data/"
BASE = json.load(open(os.path.join(ROOT, "scenarios/data/case-study.json")))
BASE["description"] = "bad-input corpus base: the case study"
BASE["world"]["heightmap"] = DATA + "case-study-terrain.png"
FAULTS = json.load(open(os.path.join(ROOT, "scenarios/data/case-study-faults.json")))["faults"]

cases = []  # (file, command, args, exit code, message prefix)


def write(name, text, mode="w"):
    with open(os.path.join(HERE, name), mode) as f:
        f.write(text)


def scen(name, mutate, pointer, cmd="validate", args="", code=2, prefix=None):
    """A scenario: the base, mutated; the error expected at `pointer` (a JSON pointer)."""
    s = copy.deepcopy(BASE)
    mutate(s)
    fname = name + ".json"
    write(fname, json.dumps(s, indent=1) + "\n")
    cases.append((fname, cmd, args, code, prefix or "error: {file}#" + pointer))


def text(name, body, cmd="validate", args="", code=2, prefix="error: {file}", mode="w"):
    write(name, body, mode)
    cases.append((name, cmd, args, code, prefix))


def setter(path, value):
    def f(s):
        o = s
        for k in path[:-1]:
            o = o[k]
        o[path[-1]] = value
    return f


def deleter(path):
    def f(s):
        o = s
        for k in path[:-1]:
            o = o[k]
        del o[path[-1]]
    return f


def ptr(path):
    return "".join("/" + str(k) for k in path)


def bad_value(name, path, value, **kw):
    scen(name, setter(path, value), ptr(path), **kw)


base_text = json.dumps(BASE, indent=1) + "\n"

# --- the text itself: truncated, not JSON, odd encodings, extreme literals ---
text("text-empty.json", "")
text("text-truncated-half.json", base_text[: len(base_text) // 2])
text("text-truncated-10.json", base_text[:10])
text("text-trailing-garbage.json", base_text + "}}\n")
text("text-not-json.json", "format: tstsim-scenario/1\n")
text("text-utf16.json", base_text.encode("utf-16").decode("latin-1"), mode="w")
write("text-latin1-name.json", "")
with open(os.path.join(HERE, "text-latin1-name.json"), "wb") as f:
    f.write(base_text.replace('"case-study"', '"caf\xe9"').encode("latin-1"))
cases.append(("text-latin1-name.json", "validate", "", 2, "error: {file}"))
with open(os.path.join(HERE, "text-nul-byte.json"), "wb") as f:
    f.write(base_text[:200].encode() + b"\0" + base_text[200:].encode())
cases.append(("text-nul-byte.json", "validate", "", 2, "error: {file}"))
text("text-huge-literal.json", base_text.replace('"voxel_m": 8.0', '"voxel_m": 1e400'),
     prefix="error: {file}:")
text("text-huge-integer.json", base_text.replace('"seed": 1', '"seed": 123456789012345678901234567890'),
     prefix="error: {file}")
text("text-array.json", "[" + base_text + "]", prefix="error: {file}#")
text("text-string.json", '"a scenario"\n', prefix="error: {file}#")
text("text-null.json", "null\n", prefix="error: {file}#")
text("text-deep-nesting.json", "[" * 5000 + "]" * 5000, prefix="error: {file}#")

# --- top level ---
scen("top-format-wrong", setter(["format"], "tstsim-scenario/2"), "/format")
bad_value("top-name-number", ["name"], 7)
bad_value("top-seed-negative", ["seed"], -1)
bad_value("top-seed-fraction", ["seed"], 1.5)
bad_value("top-seed-text", ["seed"], "one")
scen("top-unknown-key", setter(["fleeet"], []), "/fleeet")
scen("top-no-fleet", deleter(["fleet"]), "", prefix="error: {file}")
# One wording for every input format (common/json_fields.h), so these prefixes hold the message
# too; a member name with "/" or "~" is escaped in its pointer (RFC 6901: "~1", "~0").
scen("top-unknown-key-escaped", setter(["fle/et~"], []), "/fle~1et~0",
     prefix='error: {file}#/fle~1et~0: unknown key "fle/et~" (expected one of: format, name, ')
scen("top-name-type-wording", setter(["name"], 7), "/name",
     prefix="error: {file}#/name: expected a string, got a number")

# --- world ---
bad_value("world-heightmap-missing", ["world", "heightmap"], "no-such-terrain.png")
bad_value("world-heightmap-dot", ["world", "heightmap"], ".")
bad_value("world-heightmap-folder", ["world", "heightmap"], "../../../scenarios")
bad_value("world-heightmap-number", ["world", "heightmap"], 4)
bad_value("world-mpp-zero", ["world", "metres_per_pixel"], 0)
bad_value("world-mpp-negative", ["world", "metres_per_pixel"], -4)
bad_value("world-mpp-huge", ["world", "metres_per_pixel"], 1e308)
bad_value("world-mpp-text", ["world", "metres_per_pixel"], "4")
bad_value("world-height-scale-negative", ["world", "height_scale"], -1)
bad_value("world-height-scale-huge", ["world", "height_scale"], 1e308)
bad_value("world-voxel-tiny", ["world", "voxel_m"], 0.01)
bad_value("world-voxel-zero", ["world", "voxel_m"], 0)
bad_value("world-voxel-huge", ["world", "voxel_m"], 1e308)
bad_value("world-max-altitude-negative", ["world", "planner", "max_altitude_m"], -5)
bad_value("world-max-altitude-huge", ["world", "planner", "max_altitude_m"], 1e308)
bad_value("world-margin-huge", ["world", "planner", "margin_xy_m"], 1e12)
bad_value("world-planner-iterations-huge", ["world", "planner", "iterations"], 1e308)
bad_value("world-planner-unknown-key", ["world", "planner", "speed"], 3)
# Keys the schema once documented and the loader never read (the platform keys hold them).
bad_value("world-planner-clearance", ["world", "planner", "clearance_m"], 5)
bad_value("world-planner-min-altitude", ["world", "planner", "min_altitude_m"], 10)
bad_value("world-planner-simplify", ["world", "planner", "simplify_rounds"], 2)
bad_value("world-places-not-array", ["world", "places"], {})
scen("world-places-empty", setter(["world", "places"], []), "/fleet/0/start_place")
scen("world-place-no-name", deleter(["world", "places", 0, "name"]), "/world/places/0")
scen("world-place-duplicate",
     lambda s: s["world"]["places"].append(copy.deepcopy(s["world"]["places"][0])),
     "/world/places/" + str(len(BASE["world"]["places"])))
bad_value("world-place-at-one", ["world", "places", 0, "at"], [1])
bad_value("world-place-at-text", ["world", "places", 0, "at"], ["a", 2])
bad_value("world-place-at-huge", ["world", "places", 0, "at"], [1e308, 0])
bad_value("world-place-kind-unknown", ["world", "places", 0, "kind"], "volcano")
bad_value("world-place-name-number", ["world", "places", 0, "name"], 5,
          prefix="error: {file}#/world/places/0/name: expected a place name, got a number")
bad_value("world-origin-three", ["world", "origin"], [0, 0, 0])
bad_value("world-limits-unknown", ["world", "limits"], {"voxels": 3})

# --- platform types ---
T = ["platform_types", "rmax"]
bad_value("type-cruise-tiny", T + ["cruise_speed_mps"], 1e-9)
bad_value("type-cruise-zero", T + ["cruise_speed_mps"], 0)
bad_value("type-cruise-negative", T + ["cruise_speed_mps"], -1)
bad_value("type-cruise-huge", T + ["cruise_speed_mps"], 1e308)
bad_value("type-cruise-text", T + ["cruise_speed_mps"], "fast")
bad_value("type-takeoff-huge", T + ["takeoff_s"], 1e308)
bad_value("type-pickup-huge", T + ["box_pickup_s"], 1e12)
bad_value("type-climb-tiny", T + ["climb_speed_mps"], 1e-12)
bad_value("type-mass-negative", T + ["mass_kg"], -3)
bad_value("type-unknown-key", T + ["warp_factor"], 9)
bad_value("type-not-object", T, 5)


def rename_type(s):
    """The platform type renamed "r/max~" (its fleet entries follow), with a bad speed."""
    s["platform_types"]["r/max~"] = s["platform_types"].pop("rmax")
    s["platform_types"]["r/max~"]["cruise_speed_mps"] = 0
    for f in s["fleet"]:
        if f.get("type") == "rmax":
            f["type"] = "r/max~"


scen("type-name-escaped", rename_type, "/platform_types/r~1max~0/cruise_speed_mps")

# --- fleet ---
bad_value("fleet-empty", ["fleet"], [])
bad_value("fleet-not-array", ["fleet"], {})
bad_value("fleet-name-empty", ["fleet", 0, "name"], "")
bad_value("fleet-name-long", ["fleet", 0, "name"], "P" * 200)
scen("fleet-name-dash", lambda s: (setter(["fleet", 0, "name"], "P-1")(s),
                                  setter(["operators", 0, "platforms"], ["P-1", "P2"])(s)),
     "/fleet/0/name")
bad_value("fleet-name-duplicate", ["fleet", 1, "name"], "P1")
bad_value("fleet-type-unknown", ["fleet", 0, "type"], "rmaxx")
bad_value("fleet-capabilities-text", ["fleet", 0, "capabilities"], "fly")
bad_value("fleet-start-unknown", ["fleet", 0, "start_place"], "nowhere")
bad_value("fleet-available-text", ["fleet", 0, "available"], "no")
scen("fleet-name-missing", deleter(["fleet", 0, "name"]), "/fleet/0",
     prefix='error: {file}#/fleet/0: missing key "name"')

# --- operators ---
O = ["operators", 0]
bad_value("op-place-unknown", O + ["place"], "nowhere")
bad_value("op-platform-unknown", O + ["platforms"], ["P1", "P9"])
bad_value("op-platform-twice", ["operators", 1, "platforms"], ["P1", "P3", "P4"])
bad_value("op-script-unknown-do", O + ["script", 0, "do"], "dance")
bad_value("op-borrow-own", O + ["script", 1], {"do": "borrow", "platform": "P1", "from": "OP1"})
bad_value("op-borrow-wrong-holder", O + ["script", 1],
          {"do": "borrow", "platform": "P3", "from": "OP1"})
bad_value("op-borrow-unknown-platform", O + ["script", 1, "platform"], "P9")
bad_value("op-deadline-text", O + ["script", 0, "deadline"], "soon")
bad_value("op-deadline-negative", O + ["script", 0, "deadline"], "-5min")
bad_value("op-deadline-huge", O + ["script", 0, "deadline"], "1e30s")
bad_value("op-withdraw-unknown", O + ["script", 1], {"do": "withdraw", "platform": "P9"})
bad_value("op-mission-operator-unknown", ["mission_operator"], "OP9")
bad_value("op-not-array", ["operators"], "OP1")

# --- network ---
N = ["network"]
bad_value("net-latency-huge", N + ["base_latency"], "1e9s")
bad_value("net-latency-negative", N + ["base_latency"], "-1ms")
bad_value("net-latency-text", N + ["base_latency"], "fast")
bad_value("net-bandwidth-tiny", N + ["bandwidth_bytes_per_s"], 1)
bad_value("net-bandwidth-zero", N + ["bandwidth_bytes_per_s"], 0)
bad_value("net-bandwidth-negative", N + ["bandwidth_bytes_per_s"], -5)
bad_value("net-jitter-huge", N + ["jitter"], "1000h")
bad_value("net-loss-above-one", N + ["loss"], 1.5)
bad_value("net-loss-negative", N + ["loss"], -0.1)
bad_value("net-loss-text", N + ["loss"], "some")
bad_value("net-unknown-key", N + ["latency"], "20ms")

# --- cost model, allocation, execution ---
bad_value("cost-kind-unknown", ["cost_model", "kind"], "magic")
scen("cost-physics-no-heightmap", deleter(["world", "heightmap"]), "/cost_model/kind")
bad_value("alloc-strategy-unknown", ["allocation", "strategy"], "foo")
bad_value("alloc-backtracking-unknown", ["allocation", "backtracking"], "bar")
bad_value("alloc-max-iterations-huge", ["allocation", "max_iterations"], 1e308)
bad_value("exec-pose-rate-zero", ["execution", "pose_rate_hz"], 0)
bad_value("exec-pose-rate-huge", ["execution", "pose_rate_hz"], 1000)
bad_value("exec-step-tiny", ["execution", "physics_step_s"], 1e-9)
bad_value("exec-step-huge", ["execution", "physics_step_s"], 1)
bad_value("exec-wind-huge", ["execution", "wind_mps"], [1e308, 0, 0])
bad_value("exec-gust-huge", ["execution", "gust"], 1e308)
bad_value("exec-log-level-unknown", ["execution", "log_level"], "poses")

# --- the TST ---
NODES = ["tst", "nodes"]
bad_value("tst-nodes-empty", NODES, [])
scen("tst-node-no-kind", deleter(NODES + [3, "kind"]), ptr(NODES + [3]))
bad_value("tst-node-kind-unknown", NODES + [3, "kind"], "parallel")
bad_value("tst-child-unknown", NODES + [0, "children"], ["N1", "N99"])
bad_value("tst-node-name-empty", NODES + [13, "name"], "")
bad_value("tst-node-name-duplicate", NODES + [13, "name"], "N12")
bad_value("tst-node-id-duplicate", NODES + [13, "id"], 12)
scen("tst-cycle", setter(NODES + [1, "children"], ["N2", "N7", "N8", "N0"]), "/tst/nodes")
bad_value("tst-place-unknown", NODES + [13, "params", "to"], "S99")
bad_value("tst-box-number", NODES + [13, "params", "box"], 5)
bad_value("tst-box-loaded-twice", NODES + [4, "params", "box"], "B1")
bad_value("tst-box-never-loaded", NODES + [12, "params", "box"], "B9")
bad_value("tst-action-unknown", NODES + [13, "action"], "teleport-box")
bad_value("tst-constraint-unknown-node", ["tst", "constraints"],
          [{"kind": "before", "a": "N3", "b": "N99"}])
bad_value("tst-tst-file-folder", ["tst"], None)
cases[-1] = None
scen("tst-tst-file-folder", lambda s: (s.pop("tst"), s.__setitem__("tst_file", ".")), "/tst_file")
scen("tst-tst-file-missing", lambda s: (s.pop("tst"), s.__setitem__("tst_file", "nope.json")),
     "/tst_file")
cases = [c for c in cases if c is not None]
# Coalition requirements (docs/tst-format.md, "Coalition nodes").
scen("tst-coalition-covers-empty", setter(NODES + [13, "coalition"], {"covers": []}),
     ptr(NODES + [13, "coalition", "covers"]))
scen("tst-coalition-covers-number", setter(NODES + [13, "coalition"], {"covers": ["fly", 3]}),
     ptr(NODES + [13, "coalition", "covers", 1]))
scen("tst-coalition-covers-duplicate",
     setter(NODES + [13, "coalition"], {"covers": ["fly", "scan", "fly"]}),
     ptr(NODES + [13, "coalition", "covers", 2]))
scen("tst-coalition-min-zero",
     setter(NODES + [13, "coalition"], {"covers": ["scan"], "size": {"min": 0}}),
     ptr(NODES + [13, "coalition", "size", "min"]))
scen("tst-coalition-max-below-min",
     setter(NODES + [13, "coalition"], {"covers": ["scan"], "size": {"min": 2, "max": 1}}),
     ptr(NODES + [13, "coalition", "size", "max"]))
scen("tst-coalition-unknown-key",
     setter(NODES + [13, "coalition"], {"covers": ["scan"], "leader": "P1"}),
     ptr(NODES + [13, "coalition", "leader"]))
bad_value("tst-coalition-on-composite", NODES + [8, "coalition"], {"covers": ["scan"]})

# --- faults ---
F = ["faults"]
bad_value("fault-target-unknown", F, [{"time": "10s", "kind": "crash", "target": "P9"}])
bad_value("fault-radio-target-unknown", F,
          [{"time": "10s", "kind": "radio-loss", "target": "P9", "duration": "5s"}])
bad_value("fault-partition-target-unknown", F,
          [{"time": "10s", "kind": "partition", "target": "P1|P9", "duration": "5s"}])
bad_value("fault-time-negative", F, [{"time": "-5s", "kind": "crash", "target": "P1"}])
bad_value("fault-time-text", F, [{"time": "later", "kind": "crash", "target": "P1"}])
bad_value("fault-factor-above-one", F,
          [{"time": "0s", "kind": "message-loss", "target": "*", "factor": 1.5}])
bad_value("fault-factor-on-crash", F,
          [{"time": "0s", "kind": "crash", "target": "P1", "factor": 0.5}])
bad_value("fault-kind-unknown", F, [{"time": "0s", "kind": "meteor", "target": "P1"}])
bad_value("fault-duration-negative", F,
          [{"time": "10s", "kind": "radio-loss", "target": "P1", "duration": "-5s"}])
bad_value("fault-not-array", F, {"time": "0s"})

# --- heightmaps that are not images (the scenario refers to a file of the corpus) ---
write("pgm-huge-header.pgm", "P5\n" + "#" * 100000 + "\n4 4\n255\n")
write("pgm-width-2p32.pgm", "P5\n4294967297 2\n255\n" + "\0" * 16)
write("pgm-truncated.pgm", "P5\n64 64\n255\n" + "\0" * 10)
write("png-garbage.png", "\x89PNG\r\n\x1a\nnot really")
for n in ["pgm-huge-header", "pgm-width-2p32", "pgm-truncated", "png-garbage"]:
    ext = ".png" if n.startswith("png") else ".pgm"
    bad_value("world-heightmap-" + n, ["world", "heightmap"], n + ext)

# --- the wrong kind of file for the command ---
tst_only = {"format": "tstsim-tst/1", "nodes": BASE["tst"]["nodes"], "constraints": []}
text("kind-tst-to-allocate.json", json.dumps(tst_only), cmd="allocate",
     prefix="error: {file}")
text("kind-tst-to-validate-scenario.json", json.dumps(tst_only), cmd="run", args="--out {out}",
     prefix="error: {file}")
text("kind-scenario-to-render.json", base_text, cmd="render", args="--out {out}/v.mp4",
     prefix="error: {file}")
text("kind-scenario-to-replay.json", base_text, cmd="replay", prefix="error: {file}")
text("log-no-header.jsonl", '{"t_ns": 0, "type": "pose"}\n', cmd="replay",
     prefix="error: {file}")
text("log-truncated-line.jsonl", '{"t_ns": 0, "type": "header", "format": "tstsim-mission-log/1"}\n{"t_ns": 5, "ty',
     cmd="replay", prefix="error: {file}:2")

# --- commands and options: the base scenario with odd options ---
write("cli-base.json", base_text)
for name, cmd, args, prefix in [
    ("cli-seed-text", "allocate", "--seed abc", "error: --seed"),
    ("cli-seed-negative", "allocate", "--seed -1", "error: --seed"),
    ("cli-seed-2p64", "allocate", "--seed 18446744073709551616", "error: --seed"),
    ("cli-seed-exponent", "allocate", "--seed 1e23", "error: --seed"),
    ("cli-strategy-unknown", "allocate", "--strategy foo", "error: --strategy"),
    ("cli-log-level-unknown", "run", "--out {out} --log-level poses", "error: --log-level"),
    ("cli-video-needs-poses", "run", "--out {out} --log-level events --video {out}/v.mp4",
     "error: --video"),
    ("cli-unknown-option", "allocate", "--frobnicate", "error: "),
    ("cli-out-is-file", "run", "--out {file}", "error: --out"),
    ("cli-out-uncreatable", "run", "--out /proc/tstsim-no/x", "error: --out"),
    ("cli-video-uncreatable", "run", "--out {out} --video /proc/tstsim-no/v.mp4",
     "error: --video"),
    ("cli-mcap-uncreatable", "run", "--out {out} --mcap /proc/tstsim-no/m.mcap",
     "error: --mcap"),
    ("cli-mission-log-is-folder", "run", "--out {out} @mkdir:{out}/mission.jsonl",
     "error: --out"),
    ("cli-trace-is-folder", "allocate", "--out {out} @mkdir:{out}/trace.log", "error: --out"),
]:
    cases.append(("cli-base.json", cmd, args, 2, prefix, name))

with open(os.path.join(HERE, "cases.tsv"), "w") as f:
    f.write("# file\tcommand\targuments\texit code\tmessage prefix\tname (written by make_corpus.py)\n")
    for c in cases:
        name = c[5] if len(c) > 5 else c[0]
        f.write("\t".join([c[0], c[1], c[2], str(c[3]), c[4], name]) + "\n")
files = {c[0] for c in cases}
print(f"{len(cases)} cases over {len(files)} files", file=sys.stderr)
