#!/usr/bin/python3
"""toolchain/check-fp-contract must catch firmware code in an object built with
-ffp-contract=fast: a compile database listing the firmware library (which does
define arcpilot::fw functions) as such an object has to fail, naming a symbol.
Usage: fp_contract_check_test.py CHECKER FIRMWARE_LIBRARY"""
import json
import os
import subprocess
import sys
import tempfile

checker, library = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as build:
    entry = {"directory": build, "file": "observation.cpp",
             "arguments": ["c++", "-ffp-contract=off", "-ffp-contract=fast", "-c", "observation.cpp", "-o", library]}
    with open(os.path.join(build, "compile_commands.json"), "w") as f:
        json.dump([entry], f)
    r = subprocess.run([checker, build], capture_output=True, text=True)
if r.returncode != 1 or "defines arcpilot::fw::" not in r.stdout:
    sys.exit(f"expected exit 1 naming an arcpilot::fw function, got {r.returncode}:\n{r.stdout}{r.stderr}")
print("check-fp-contract caught:", r.stdout.splitlines()[0])
