#!/usr/bin/env python3
"""The JSON Schemas and the loader agree (CTest scenarios_schema_agreement): every shipped
scenario and TST file, and every JSON file of the bad-input and fuzz corpora, is checked by
docs/scenario.schema.json or docs/tst.schema.json (by its "format") and by `tstsim validate`.
A file the loader accepts (exit 0 or 1) must be valid under the schema, and a shipped file must
be accepted by both. A file the loader refuses for its structure (an unknown key, a value of the
wrong JSON type) must be refused by the schema too: the schema documents no key the loader does
not read. (The schema cannot express cross-references, ranges of every field or the world's
size, so it may accept what the loader refuses for those.)
    schema_agreement.py TSTSIM SOURCE_DIR"""
import glob
import json
import os
import re
import subprocess
import sys

import jsonschema


# Loader errors about the document's shape, which the schema expresses too (the wording of
# common/json_fields.h: "unknown key \"k\"", "expected an object, got an array", "expected a
# string, got a number").
STRUCTURAL = re.compile(r"unknown (\w+ )?key|expected an? (object|array)\b|"
                        r"got (a string|a number|an array|an object|a boolean|null)$", re.M)


def main():
    tstsim, src = (os.path.abspath(a) for a in sys.argv[1:3])
    schemas = {
        "tstsim-scenario/1": json.load(open(os.path.join(src, "docs/scenario.schema.json"))),
        "tstsim-tst/1": json.load(open(os.path.join(src, "docs/tst.schema.json"))),
    }
    shipped = sorted(glob.glob(os.path.join(src, "scenarios/data/*.json")) +
                     glob.glob(os.path.join(src, "tests/scenarios/data/*.json")) +
                     glob.glob(os.path.join(src, "docs/examples/*.json")) +
                     glob.glob(os.path.join(src, "tests/fuzz/corpus/scenario/*.json")) +
                     glob.glob(os.path.join(src, "tests/fuzz/corpus/tst/*.json")))
    corpus = sorted(glob.glob(os.path.join(src, "tests/scenarios/bad_inputs/*.json")))
    # The scenario schema refers to the TST schema by a relative name ("tst.schema.json").
    scen_id, tst = schemas["tstsim-scenario/1"]["$id"], schemas["tstsim-tst/1"]
    uris = {tst["$id"], scen_id.rsplit("/", 1)[0] + "/tst.schema.json"}
    try:
        from referencing import Registry, Resource
        registry = Registry().with_resources((u, Resource.from_contents(tst)) for u in uris)
        validator = lambda sch: jsonschema.Draft202012Validator(sch, registry=registry)
    except ImportError:  # jsonschema before 4.18
        store = {u: tst for u in uris}
        validator = lambda sch: jsonschema.Draft202012Validator(
            sch, resolver=jsonschema.RefResolver.from_schema(sch, store=store))
    failures, checked = [], 0
    for path in shipped + corpus:
        try:
            doc = json.load(open(path, encoding="utf-8"))
        except (ValueError, UnicodeDecodeError, RecursionError):
            continue  # not JSON: the schema has nothing to say
        fmt = doc.get("format") if isinstance(doc, dict) else None
        if fmt not in schemas:
            continue
        checked += 1
        errors = sorted(validator(schemas[fmt]).iter_errors(doc),
                        key=lambda e: list(e.path))
        schema_ok = not errors
        r = subprocess.run([tstsim, "validate", path], capture_output=True, text=True,
                           cwd=os.path.dirname(path), timeout=300)
        loader_ok = r.returncode in (0, 1)
        rel = os.path.relpath(path, src)
        # The fuzz corpus holds scenarios without their terrain files: the schema side only.
        is_shipped = path in shipped and "/fuzz/corpus/" not in path
        if loader_ok and not schema_ok:
            e = errors[0]
            failures.append(f"{rel}: the loader accepts it, the schema does not: "
                            f"#/{'/'.join(map(str, e.path))}: {e.message[:200]}")
        elif not loader_ok and schema_ok and STRUCTURAL.search(r.stderr):
            failures.append(f"{rel}: the schema accepts it, the loader refuses its structure: "
                            f"{r.stderr.strip()[:300]}")
        elif is_shipped and not loader_ok:
            failures.append(f"{rel}: shipped, but the loader refuses it: {r.stderr.strip()[:300]}")
    for f in failures:
        print("FAIL " + f)
    print(f"schema agreement: {checked - len(failures)} passed, {len(failures)} failed")
    return 1 if failures or checked < 100 else 0


if __name__ == "__main__":
    sys.exit(main())
