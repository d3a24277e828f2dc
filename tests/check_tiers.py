# Every ctest test of the build directory BUILD carries exactly one tier label (unit, service,
# slow) and at least one label of its library or tool (tests/CMakeLists.txt).
#   python3 tests/check_tiers.py BUILD [CTEST]
import json, subprocess, sys
build = sys.argv[1]
ctest = sys.argv[2] if len(sys.argv) > 2 else "ctest"
listing = subprocess.run([ctest, "--test-dir", build, "--show-only=json-v1"], capture_output=True,
                         text=True, check=True).stdout
tiers = {"unit", "service", "slow"}
bad, count = [], {t: 0 for t in sorted(tiers)}
tests = json.loads(listing)["tests"]
for t in tests:
    labels = next((p["value"] for p in t.get("properties", []) if p["name"] == "LABELS"), [])
    mine = [l for l in labels if l in tiers]
    if len(mine) != 1 or not [l for l in labels if l not in tiers and l != "dds"]:
        bad.append(f"{t['name']}: labels {labels}")
    for l in mine:
        count[l] += 1
if len(tests) < 2:
    bad.append(f"only {len(tests)} tests listed in {build}")
print(f"{len(tests)} tests: " + ", ".join(f"{k} {v}" for k, v in count.items()))
if bad:
    print("tests without exactly one tier label (unit, service, slow) and a library label:")
    print("\n".join("  " + b for b in bad))
    sys.exit(1)
